/*
 * radreg CAN driver: helpers shared by the sources of drivers/can (not installed).
 */
#ifndef RADREG_CAN_CODEC_INTERNAL_H
#define RADREG_CAN_CODEC_INTERNAL_H

/* C99 static assertion: a negative array size fails the build. */
#define RR_CAN_STATIC_ASSERT(cond, name) typedef char rr_can_static_assert_##name[(cond) ? 1 : -1]

#endif /* RADREG_CAN_CODEC_INTERNAL_H */
