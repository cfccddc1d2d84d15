/* Uses the installed codec (radreg::can / radreg-can) and candump writer
 * (radreg::canio / radreg-canio): packs a Bias frame, writes it as a candump
 * line, parses the line back and checks that nothing changed. */
#include <stdio.h>
#include <string.h>

#include <radreg/can_codec.h>
#include <radreg/candump.h>

int main(void)
{
    rr_can_bias b, back;
    rr_candump_rec rec, parsed;
    char line[RR_CANDUMP_LINE_MAX];
    int n;
    memset(&b, 0, sizeof b);
    b.radar = 1;
    b.bias_range_m = (rr_can_real)250.25;
    b.bias_azimuth_rad = (rr_can_real)0.0125;
    memset(&rec, 0, sizeof rec);
    rec.t_us = 1234567;
    memcpy(rec.ifname, "can0", 5);
    if (rr_can_bias_pack(&b, &rec.frame) != 8) {
        return 1;
    }
    n = rr_candump_format(&rec, line, sizeof line);
    if (n <= 0 || rr_candump_parse(line, (size_t)n, &parsed) != RR_CANDUMP_FRAME ||
        memcmp(parsed.frame.data, rec.frame.data, 8) != 0 ||
        rr_can_bias_unpack(&parsed.frame, &back) != 8 || back.radar != 1) {
        return 2;
    }
    if (rr_candump_write(stdout, &rec) < 0) {
        return 3;
    }
    printf("radreg codec: Bias_R1 %.2f m (rr_can_real is %s)\n", (double)back.bias_range_m,
           RR_CAN_REAL_IS_FLOAT ? "float" : "double");
    return 0;
}
