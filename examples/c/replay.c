/* replay.c: the firmware side of a replay or a processor-in-the-loop run of one control law
 * (docs/firmware.md). The same source runs on the host and on the board (semihosting gives
 * it files there).
 *
 *   replay IN OUT [TICKS]
 *       IN: a header (law, parameters by FMU name, number of steps) and one record per
 *       step (t, h, q[3], dq[3]); writes tau[3], S[3] per step to OUT. IN and OUT may be
 *       FIFOs: every step's outputs are flushed before the next record is read, so a host
 *       can close the loop through them. TICKS (board builds, -DSMC_BOARD): per step the
 *       board counter's ticks over smc_step and the stack bytes it used, as uint32, after
 *       the ticks of an empty interval.
 *
 * Every number is a little-endian IEEE 754 double; the header is the bytes "SMCR", then
 * int32 law, int32 count, count x (char name[32], double value), int32 steps. Exit status
 * 0 on success, else 1 with the reason on stderr. */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "smc_laws.h"

static SmcController controller; /* static storage: no heap */

#ifdef SMC_BOARD
uint32_t board_ticks(void); /* firmware/startup.c: a 24-bit down-counter */
void board_paint(void);
uint32_t board_stack_used(void);
#define TICKS_BETWEEN(a, b) (((a) - (b)) & 0xFFFFFFu)
#endif

static int fail(const char *what, int32_t status) {
  fprintf(stderr, "replay: %s: %s\n", what, status ? smc_status_message(status) : "");
  return 1;
}

static int read_exact(FILE *f, void *buf, size_t n) { return fread(buf, 1, n, f) == n; }

static int read_params(FILE *in, SmcParams *p, int32_t *steps) {
  char magic[4];
  int32_t law, count;
  if (!read_exact(in, magic, 4) || memcmp(magic, "SMCR", 4) != 0) return fail("not a replay file", 0);
  if (!read_exact(in, &law, 4) || !read_exact(in, &count, 4)) return fail("short header", 0);
  int32_t status = smc_params_default(p, law);
  if (status != SMC_OK) return fail("law", status);
  for (int32_t i = 0; i < count; i++) {
    char name[33] = {0};
    double value;
    if (!read_exact(in, name, 32) || !read_exact(in, &value, 8)) return fail("short header", 0);
    status = smc_params_set(p, name, value);
    if (status != SMC_OK) return fail(name, status);
  }
  if (!read_exact(in, steps, 4)) return fail("short header", 0);
  return 0;
}

int main(int argc, char **argv) {
  if (argc != 3 && argc != 4) return fail("usage: replay IN OUT [TICKS]", 0);
  FILE *ticks = NULL;
  if (argc == 4) {
#ifdef SMC_BOARD
    ticks = fopen(argv[3], "wb");
    if (!ticks) return fail("cannot open TICKS", 0);
    uint32_t a = board_ticks(), b = board_ticks(), empty = TICKS_BETWEEN(a, b);
    fwrite(&empty, 4, 1, ticks);
#else
    return fail("TICKS needs a board build", 0);
#endif
  }
  FILE *in = fopen(argv[1], "rb");
  if (!in) return fail("cannot open IN", 0);
  SmcParams params;
  int32_t steps;
  if (read_params(in, &params, &steps)) return 1;
  int32_t status = smc_init(&controller, &params);
  if (status != SMC_OK) return fail("init", status);
  FILE *out = fopen(argv[2], "wb");
  if (!out) return fail("cannot open OUT", 0);
  for (int32_t k = 0; k < steps; k++) {
    double record[8];
    if (!read_exact(in, record, sizeof record)) return fail("short input", 0);
    SmcInputs x;
    memset(&x, 0, sizeof x);
    memcpy(x.q, record + 2, sizeof x.q);
    memcpy(x.dq, record + 5, sizeof x.dq);
    SmcOutputs y;
#ifdef SMC_BOARD
    if (ticks) board_paint();
    uint32_t a = board_ticks();
    status = smc_step(&controller, record[0], record[1], &x, &y);
    uint32_t b = board_ticks(), cost[2] = {TICKS_BETWEEN(a, b), 0};
    if (ticks) {
      cost[1] = board_stack_used();
      fwrite(cost, 4, 2, ticks);
    }
#else
    status = smc_step(&controller, record[0], record[1], &x, &y);
#endif
    if (status != SMC_OK) return fail("step", status);
    if (fwrite(y.tau, 8, 3, out) != 3 || fwrite(y.s, 8, 3, out) != 3 || fflush(out) != 0)
      return fail("cannot write OUT", 0);
  }
  if (ticks) fclose(ticks);
  fclose(out);
  fclose(in);
  return 0;
}
