/* Board support for the MPS2 images run under QEMU (firmware/board):
 * start-up (startup.c), memory map (mps2.ld), semihosting and the SysTick
 * timer the target benchmark reads. */
#ifndef RR_BOARD_H
#define RR_BOARD_H
#include <stdint.h>

/** Bytes of the stack region used so far (high-water mark of the painted
 *  stack: the start-up code fills it before main). O(stack size). */
uint32_t rr_board_stack_used(void);

/** One ARM semihosting call (operation number, argument block); returns r0. */
uint32_t rr_semihost(uint32_t op, void *arg);

#endif
