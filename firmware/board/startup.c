/* Minimal start-up for the MPS2 boards under QEMU (AN386: Cortex-M4F,
 * AN500: Cortex-M7): vector table, FPU enable, .data copy, .bss clear, newlib
 * semihosting (librdimon) set-up, then main() and exit() with its status.
 * A fault ends the run through semihosting with a failing status instead of
 * hanging the emulator. */
#include <stdint.h>
#include <stdlib.h>

#include "board.h"

extern uint32_t __stack_top, __stack_bottom;
extern uint32_t __data_load, __data_start, __data_end, __bss_start, __bss_end;

int main(int argc, char **argv);
void initialise_monitor_handles(void);
void __libc_init_array(void);
void rr_board_reset(void);
void rr_board_fault(void);
void _init(void);
void _fini(void);

/* newlib's __libc_init_array / exit call these (crti/crtn are not linked). */
void _init(void) {}
void _fini(void) {}

/* ---- Semihosting ------------------------------------------------------------ */
uint32_t rr_semihost(uint32_t op, void *arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

/* The command line QEMU passes (-semihosting-config ...,arg=...): SYS_GET_CMDLINE,
 * split at spaces (the wrapper cmake/qemu-mps2 refuses arguments with spaces). */
#define RR_BOARD_MAX_ARGS 16
static char rr_board_cmdline[512];
static char *rr_board_argv[RR_BOARD_MAX_ARGS + 1];

static int rr_board_args(void)
{
    struct {
        char *buf;
        uint32_t len;
    } block = {rr_board_cmdline, sizeof rr_board_cmdline - 1};
    int argc = 0;
    char *p = rr_board_cmdline;
    if (rr_semihost(0x15u /* SYS_GET_CMDLINE */, &block) != 0u) {
        rr_board_cmdline[0] = '\0';
    }
    rr_board_cmdline[block.len < sizeof rr_board_cmdline ? block.len : sizeof rr_board_cmdline - 1] = '\0';
    while (*p != '\0' && argc < RR_BOARD_MAX_ARGS) {
        while (*p == ' ') {
            *p++ = '\0';
        }
        if (*p == '\0') {
            break;
        }
        rr_board_argv[argc++] = p;
        while (*p != '\0' && *p != ' ') {
            ++p;
        }
    }
    rr_board_argv[argc] = NULL;
    return argc;
}

/* Stack painting: every word below the reset handler's frame holds the
 * pattern until used; rr_board_stack_used() finds the high-water mark. */
#define RR_BOARD_STACK_PAINT 0x5AC3A55Cu

uint32_t rr_board_stack_used(void)
{
    const uint32_t *p = &__stack_bottom;
    while (p < &__stack_top && *p == RR_BOARD_STACK_PAINT) {
        ++p;
    }
    return (uint32_t)((uintptr_t)&__stack_top - (uintptr_t)p);
}

void rr_board_reset(void)
{
    uint32_t *src = &__data_load;
    uint32_t *dst = &__data_start;
    uint32_t *sp;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    for (dst = &__stack_bottom; dst < sp - 16; ++dst) { /* 64 bytes below our frame */
        *dst = RR_BOARD_STACK_PAINT;
    }
    dst = &__data_start;
    /* CPACR: full access to CP10 and CP11 (the FPU) before any float code. */
    volatile uint32_t *const cpacr = (volatile uint32_t *)0xE000ED88u;
    *cpacr |= (0xFu << 20);
    __asm__ volatile("dsb\n\tisb" ::: "memory");
    if (src != dst) {
        while (dst < &__data_end) {
            *dst++ = *src++;
        }
    }
    for (dst = &__bss_start; dst < &__bss_end; ++dst) {
        *dst = 0u;
    }
    initialise_monitor_handles();
    __libc_init_array();
    {
        int argc = rr_board_args();
        exit(main(argc, rr_board_argv));
    }
}

/* No stdio here: the fault may have hit inside newlib. SYS_WRITE0 prints
 * the message, _Exit (librdimon: SYS_EXIT) ends QEMU with status 99. */
void rr_board_fault(void)
{
    static char msg[] = "board: fault or unexpected interrupt\n";
    (void)rr_semihost(0x04u /* SYS_WRITE0 */, msg);
    _Exit(99);
}

/* Cortex-M vector table: initial stack pointer, reset, then the system
 * exceptions (all faults) and 32 external interrupts, routed to the fault
 * handler except SysTick, which the timing code reads without interrupts. */
typedef void (*rr_vector)(void);
__attribute__((section(".vectors"), used)) static const rr_vector rr_vectors[16 + 32] = {
    (rr_vector)(uintptr_t)&__stack_top,
    rr_board_reset,
    rr_board_fault, rr_board_fault, rr_board_fault, rr_board_fault, rr_board_fault,
    0, 0, 0, 0,
    rr_board_fault, rr_board_fault, 0,
    rr_board_fault, rr_board_fault,
    rr_board_fault, rr_board_fault, rr_board_fault, rr_board_fault, rr_board_fault,
    rr_board_fault, rr_board_fault, rr_board_fault, rr_board_fault, rr_board_fault,
    rr_board_fault, rr_board_fault, rr_board_fault, rr_board_fault, rr_board_fault,
    rr_board_fault, rr_board_fault, rr_board_fault, rr_board_fault, rr_board_fault,
    rr_board_fault, rr_board_fault, rr_board_fault, rr_board_fault, rr_board_fault,
    rr_board_fault, rr_board_fault, rr_board_fault, rr_board_fault, rr_board_fault,
    rr_board_fault, rr_board_fault,
};
