/* Links the installed SocketCAN driver (radreg::socketcan / radreg-socketcan,
 * with libsocketcan). Needs no CAN interface: an empty bus opens and closes,
 * and a controller query on an interface that was never opened is refused. */
#include <stdio.h>

#include <radreg/socketcan.h>

static rr_sc_bus bus;

int main(void)
{
    rr_sc_ctrl_state state;
    if (rr_sc_bus_init(&bus) != RR_SC_OK) {
        return 1;
    }
    if (rr_sc_get_ctrl_state(&bus, 0, &state) == RR_SC_OK) {
        return 2; /* no interface was opened */
    }
    rr_sc_bus_close(&bus);
    printf("radreg socketcan: bus opened and closed\n");
    return 0;
}
