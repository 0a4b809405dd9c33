/* startup.c: reset for the emulated board (qemu's mps2-an386, a Cortex-M4F, and
 * mps2-an500, a Cortex-M7): the vector table, the FPU switched on (the hard-float ABI
 * passes doubles in its registers even where the arithmetic is soft-float), then newlib's
 * semihosting start-up (rdimon's _start: stack, .bss, argv from the host, main, exit), and
 * the counter the cost measurement reads. */
#include <stdint.h>

extern void _start(void);
extern uint32_t __stack_top;

#define CPACR (*(volatile uint32_t *)0xE000ED88u)
#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)

/* The SysTick counter: 24 bits, counting down at the processor clock, free-running. Under
 * qemu's -icount the clock is virtual time, which advances by a fixed amount per executed
 * instruction: the firmware's cost measurement (docs/firmware.md). */
uint32_t board_ticks(void) { return SYST_CVR; }

/* Stack depth of a call: the words below the caller's stack pointer are painted before it
 * and the lowest one it overwrote found after (the cost table's stack column). */
#define PAINT 0xA5C3A5C3u
#define PAINTED_WORDS 4096u /* 16 KiB below the caller */

static uint32_t *paint_top;

void board_paint(void) {
  uint32_t *sp;
  __asm volatile("mov %0, sp" : "=r"(sp));
  paint_top = sp - 64; /* below this function's own frame */
  for (uint32_t *p = paint_top - PAINTED_WORDS; p < paint_top; p++) *p = PAINT;
}

/* Bytes of the painted stack the call used (PAINTED_WORDS * 4: all of it, or more). */
uint32_t board_stack_used(void) {
  uint32_t *p = paint_top - PAINTED_WORDS;
  while (p < paint_top && *p == PAINT) p++;
  return (uint32_t)((uint8_t *)paint_top - (uint8_t *)p) + 64u * 4u;
}

void reset_handler(void) {
  CPACR |= 0xFu << 20; /* full access to coprocessors 10 and 11 (the FPU) */
  __asm volatile("dsb\n\tisb");
  SYST_RVR = 0xFFFFFFu;
  SYST_CVR = 0;
  SYST_CSR = 5; /* enabled, processor clock, no interrupt */
  _start();
  for (;;) {
  }
}

/* Any fault ends the run: the host sees qemu stop without the program's exit status. */
void fault_handler(void) {
  for (;;) {
    __asm volatile("bkpt 0");
  }
}

__attribute__((section(".isr_vector"), used)) void (*const vectors[16])(void) = {
    (void (*)(void))&__stack_top, reset_handler, fault_handler, fault_handler,
    fault_handler, fault_handler, fault_handler, 0, 0, 0, 0, fault_handler, fault_handler,
    0, fault_handler, fault_handler,
};
