/* The two compiled kernels of the study's Python side, loaded through cffi (ABI mode):

   smc_loop: an FMI 2.0 Co-Simulation FMU (the container of a closed loop) stepped n times
   at a fixed step from t = 0, the named outputs read after every step into a row of a
   buffer: the sweep's per-step loop without a Python call per step. It does no arithmetic
   but t_k = k * step, which is what the Python loop it replaces computed.

   smc_exact_sum: the exact sum of an array, in integer arithmetic (the caller rounds it
   once): math.fsum's result, the same bits on every CPU, whatever order a vectorised sum
   would take. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

typedef int (*do_step_fn)(void *, double, double, int);
typedef int (*get_real_fn)(void *, const unsigned int *, size_t, double *);

#define FMI2_WARNING 1 /* fmi2OK = 0, fmi2Warning = 1: anything above ends the run */

/* Rows 0..n of `out` (nvr values each): row 0 read before any step, row k after the step
   from t_{k-1}. Returns the rows filled; *status is 0 when all n steps and reads passed,
   else the FMI status of the call that failed, and *failed_at its step k (the row it
   would have filled) and *which 0 for the read at t = 0, 1 for a doStep, 2 for a read. */
long smc_loop(void *do_step, void *get_real, void *component, long n, double step,
              const unsigned int *vr, size_t nvr, double *out, int *status, int *which)
{
    do_step_fn step_fn = (do_step_fn)do_step;
    get_real_fn get_fn = (get_real_fn)get_real;
    int s = get_fn(component, vr, nvr, out);
    if (s > FMI2_WARNING) {
        *status = s;
        *which = 0;
        return 0;
    }
    for (long k = 1; k <= n; k++) {
        double t = (double)(k - 1) * step;
        s = step_fn(component, t, step, 1);
        if (s > FMI2_WARNING) {
            *status = s;
            *which = 1;
            return k;
        }
        s = get_fn(component, vr, nvr, out + (size_t)k * nvr);
        if (s > FMI2_WARNING) {
            *status = s;
            *which = 2;
            return k;
        }
    }
    *status = 0;
    *which = 0;
    return n + 1;
}

/* The exact sum of x[0..n-1] as an integer times 2^-1074, in base 2^32: digits[0..CHUNKS-1]
   (least significant first) plus *top times 2^(32 CHUNKS), *top 0 or -1 (a negative sum in
   two's complement). Each finite double is m 2^e with a 53-bit integer m and e >= -1074.
   The signed m of each value is added to an int64 bin of its exponent (one add per value:
   the values of a signal share few exponents); a bin that passes 2^62 in magnitude, and
   every bin at the end, is shifted to bit e + 1074 and added in three 32-bit pieces to
   int64 accumulators (each gets fewer than 2^31 pieces: exact), whose carries are then
   propagated. The caller rounds the integer to the nearest double once (Python's int
   division rounds correctly, ties to even), so the result is math.fsum's. Returns 0, or 1
   if x holds a non-finite value, a magnitude of 2^991 or more (math.fsum may meet an
   intermediate overflow there and raise) or n >= 2^31. */
#define CHUNKS 68
#define EXPONENTS 2048
#define BIN_LIMIT (INT64_C(1) << 62)

/* acc += v 2^(exp - 1) in units of 2^-1074 (|v| < 2^63, exp >= 1 the biased exponent). */
static void spill(long long *acc, unsigned exp, int64_t v)
{
    unsigned pos = exp - 1;
    uint64_t mag = v < 0 ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
    unsigned __int128 w = (unsigned __int128)mag << (pos & 31);
    size_t c = pos >> 5;
    long long lo = (long long)(uint64_t)(w & 0xffffffffu);
    long long mid = (long long)(uint64_t)((w >> 32) & 0xffffffffu);
    long long hi = (long long)(uint64_t)(w >> 64);
    if (v < 0) {
        acc[c] -= lo;
        acc[c + 1] -= mid;
        acc[c + 2] -= hi;
    } else {
        acc[c] += lo;
        acc[c + 1] += mid;
        acc[c + 2] += hi;
    }
}

int smc_exact_sum(const double *x, size_t n, unsigned int *digits, int *top)
{
    long long acc[CHUNKS] = {0};
    int64_t bin[EXPONENTS] = {0};
    if (n >= (size_t)1 << 31)
        return 1;
    for (size_t i = 0; i < n; i++) {
        uint64_t bits;
        memcpy(&bits, &x[i], sizeof bits);
        unsigned exp = (unsigned)(bits >> 52) & 0x7ff;
        int64_t m = (int64_t)(bits & ((UINT64_C(1) << 52) - 1));
        if (exp >= 991 + 1023)
            return 1;
        if (exp != 0)
            m |= INT64_C(1) << 52; /* normal: the implicit bit; e = exp - 1075 */
        else
            exp = 1;               /* subnormal: e = -1074, as exponent 1's */
        int64_t b = bin[exp] + ((bits >> 63) ? -m : m); /* |b| < 2^62 + 2^53 */
        if (b > BIN_LIMIT || b < -BIN_LIMIT) {
            spill(acc, exp, b);
            b = 0;
        }
        bin[exp] = b;
    }
    for (unsigned e = 1; e < EXPONENTS; e++)
        if (bin[e] != 0)
            spill(acc, e, bin[e]);
    long long carry = 0;
    for (size_t i = 0; i < CHUNKS; i++) {
        long long v = acc[i] + carry; /* |acc| < 2^63 - 2^32 and |carry| <= 2^31: no overflow */
        long long low = v & 0xffffffffLL;
        digits[i] = (unsigned int)low;
        carry = (v - low) / 4294967296LL; /* exact: floor(v / 2^32) */
    }
    *top = (int)carry;
    return 0;
}
