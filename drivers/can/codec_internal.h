/*
 * radreg CAN driver: helpers shared by the sources of drivers/can (not installed).
 */
#ifndef RADREG_CAN_CODEC_INTERNAL_H
#define RADREG_CAN_CODEC_INTERNAL_H

#include "radreg/can_codec.h"
#include "radreg/static_assert.h"

/*
 * Unpack a plot frame whose kind and radar the caller already has from
 * rr_can_classify (the assembler: a frame is classified once). Checks the
 * frame format (flags, length) and the signals as the public unpack
 * functions do. kind PLOT_A / CORR_PLOT_A fill *a, PLOT_B / CORR_PLOT_B *b,
 * PLOT_FD / CORR_PLOT_FD *p. Returns the length, or an RR_CAN_E_* error.
 */
int rr_can_plot_unpack_classified(const rr_can_frame *f, int kind, uint8_t radar,
                                  rr_can_plot_a *a, rr_can_plot_b *b, rr_can_plot *p);

#endif /* RADREG_CAN_CODEC_INTERNAL_H */
