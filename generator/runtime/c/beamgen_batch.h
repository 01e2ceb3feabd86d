/* ---- beamgen: many runs in one call, each reduced to the numbers of a sweep's row ----
 *
 *   int BG(batch)(int n, int loop, int n_points, double rtol, double atol, long max_steps,
 *                 const double *const *motion, const double *const *par, const double *const *t_out,
 *                 const int *n_out, const double *bound, const double *const *slopes, int n_nodes, int mu1,
 *                 int mu2, double slope_limit, double *summary)
 *
 * runs point p = 0..n_points-1 from rest with the loop `loop` (0: BG(integrate), Radau IIA; 1:
 * BG(rodas_integrate), Rodas5P) under its motion program motion[p] and parameters par[p], on its output grid
 * t_out[p] (n_out[p] times), and writes BEAMGEN_SUMMARY numbers to summary + p * BEAMGEN_SUMMARY. They are what
 * generator/runtime/simulate.py's run() makes of the same run, decision for decision, so a sweep's row is the
 * same bit for bit either way (generator/runtime/batch.py turns them into a row):
 *
 *   1. the loop; the run is ok if it returned 0 with finite rows (else verdict 1, t_failed = the time reached);
 *   2. u1, u2 at every row (BG(sample)); an ok run with a non-finite output is verdict 2 at that row's time;
 *   3. the first row where max(|u1|, |u2|) > bound[p] (NaN compares false, as numpy's max propagates it):
 *      verdict 3 there, the rows from there dropped;
 *   4. where slopes[p] is not NULL (nodes x mu2, row-major: phi2,x of the mode mu1+i at node g, for a model with a
 *      slope limit), the slope |u2,x| at every node, summed over i in order as simulate.first_steep does; the
 *      first row whose largest slope is not <= slope_limit, or, for a run already failed, a largest slope
 *      above 0.9: verdict 4 there, the rows from there dropped;
 *   5. on the rows kept: u2 at the first maximum of |u2| (the first NaN, as numpy's argmax), signed (its absolute
 *      value is the peak |u2|), its time, u2 at the last row, max |u1| (NaN if any).
 *
 * Returns 0, 5 for invalid arguments, 6 where the work rows cannot be allocated. The points run in order on the
 * calling thread; the call holds no Python lock (ctypes releases the GIL), so two threads run two batches at once.
 */
#ifndef BEAMGEN_BATCH_H
#define BEAMGEN_BATCH_H
#include <time.h>
#include "beamgen_loop.h" /* included by beamgen_integrators.h after the entries and BG(sample), which it calls */

/* summary fields of a point (generator/runtime/batch.py reads them by these offsets) */
#define BEAMGEN_SUMMARY 18
enum {
    BEAMGEN_S_VERDICT,   /* 0 ok, 1 the loop failed, 2 non-finite output, 3 diverged, 4 the slope limit */
    BEAMGEN_S_CODE,      /* the loop's return code */
    BEAMGEN_S_T_FAILED,  /* where it stopped (NaN for an ok run) */
    BEAMGEN_S_ROWS,      /* rows kept */
    BEAMGEN_S_PEAK,      /* u2 where |u2| is largest over the rows kept, signed (NaN without rows) */
    BEAMGEN_S_T_PEAK,    /* its time */
    BEAMGEN_S_U2_END,    /* u2 at the last row kept */
    BEAMGEN_S_MAX_U1,    /* max |u1| */
    BEAMGEN_S_SLOPE,     /* the largest finite-or-infinite slope over the rows checked (0 without a table) */
    BEAMGEN_S_STEEP,     /* 1 if a row passed the slope limit */
    BEAMGEN_S_STATS,     /* 6 numbers: the loop's stats (beamgen_loop.h) */
    BEAMGEN_S_LOOP_S = BEAMGEN_S_STATS + 6, /* the loop's wall time (s) */
    BEAMGEN_S_POINT_S    /* the point's wall time in this call: the loop and steps 2-5 (s) */
};

/* A monotonic clock in seconds. Under -std=c99 glibc's <time.h> hides POSIX's clock_gettime, and a kernel includes
   <math.h> before this header, too late to ask for POSIX: on Linux it is declared here with the kernel ABI's
   layout of struct timespec (CLOCK_MONOTONIC = 1). Elsewhere without it: clock(). */
#if defined(CLOCK_MONOTONIC)
BEAMGEN_INLINE double beamgen_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
#elif defined(__linux__)
struct beamgen_timespec { long tv_sec; long tv_nsec; };
extern int clock_gettime(int clock_id, struct beamgen_timespec *ts);
BEAMGEN_INLINE double beamgen_now(void)
{
    struct beamgen_timespec ts;
    clock_gettime(1, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
#else
BEAMGEN_INLINE double beamgen_now(void) { return (double)clock() / CLOCKS_PER_SEC; }
#endif

/* max |x[k * stride]| over k < m as numpy's max: NaN as soon as one is NaN */
BEAMGEN_INLINE double beamgen_max_abs(const double *x, int stride, int m)
{
    double best = fabs(x[0]);
    for (int k = 1; k < m && !isnan(best); ++k) {
        const double v = fabs(x[(size_t)k * stride]);
        if (isnan(v) || v > best) best = v;
    }
    return best;
}

/* numpy's argmax of |x[k * stride]|, k < m: the first NaN, else the first maximum */
BEAMGEN_INLINE int beamgen_argmax_abs(const double *x, int stride, int m)
{
    int at = 0;
    double best = fabs(x[0]);
    for (int k = 1; k < m && !isnan(best); ++k) {
        const double v = fabs(x[(size_t)k * stride]);
        if (isnan(v) || v > best) { best = v; at = k; }
    }
    return at;
}

/* Steps 2-5 of the contract above for one run's n_done rows y (t at tt); s is the point's summary. uv: BEAMGEN_OUTPUTS n_done. */
BEAMGEN_NOINLINE void BG(summarise)(int n, int code, int n_done, const double *tt, const double *y,
                                    const double *motion, const double *par, double bound, const double *D,
                                    int n_nodes, int mu1, int mu2, double slope_limit, double *uv, double *s)
{
    int ok = code == RADAU5_OK && radau5_all_finite(y, n_done * n);
    int verdict = ok ? 0 : 1, m = n_done;
    double t_failed = ok ? NAN : s[BEAMGEN_S_STATS + 5];
    if (m > 0) BG(sample)(n, m, tt, y, motion, par, uv, (double *)0);
    for (int k = 0; ok && k < m; ++k)
        if (!isfinite(uv[BEAMGEN_OUTPUTS * k]) || !isfinite(uv[BEAMGEN_OUTPUTS * k + 1])) { ok = 0; verdict = 2; t_failed = tt[k]; }
    for (int k = 0; k < m; ++k) {
        const double a = fabs(uv[BEAMGEN_OUTPUTS * k]), b = fabs(uv[BEAMGEN_OUTPUTS * k + 1]);
        if (!isnan(a) && !isnan(b) && (a > bound || b > bound)) {
            ok = 0; verdict = 3; t_failed = tt[k]; m = k;
            break;
        }
    }
    double slope = 0.0;
    int steep = -1;
    if (D) {
        int any_finite = 0;
        double largest = -INFINITY;
        for (int r = 0; r < m; ++r) {
            const double *b = y + (size_t)r * n + mu1;
            double sr = 0.0;
            for (int g = 0; g < n_nodes; ++g) {
                const double *dg = D + (size_t)g * mu2;
                double v = b[0] * dg[0];
                for (int i = 1; i < mu2; ++i) v = v + b[i] * dg[i];
                v = fabs(v);
                if (g == 0 || isnan(v) || v > sr) sr = v;
                if (isnan(sr)) break;
            }
            if (steep < 0 && !(sr <= slope_limit)) steep = r;
            if (isfinite(sr)) any_finite = 1;
            if (sr > largest) largest = sr;
        }
        slope = any_finite ? largest : 0.0;
        if (steep >= 0 || (!ok && slope > 0.9)) {
            const int k = steep >= 0 ? steep : m;
            if (k < m) t_failed = tt[k];
            ok = 0; verdict = 4; m = k;
        }
    }
    s[BEAMGEN_S_VERDICT] = verdict;
    s[BEAMGEN_S_CODE] = code;
    s[BEAMGEN_S_T_FAILED] = t_failed;
    s[BEAMGEN_S_ROWS] = m;
    s[BEAMGEN_S_SLOPE] = slope;
    s[BEAMGEN_S_STEEP] = steep >= 0;
    if (m > 0) {
        const int k = beamgen_argmax_abs(uv + 1, BEAMGEN_OUTPUTS, m);
        s[BEAMGEN_S_PEAK] = uv[BEAMGEN_OUTPUTS * k + 1];
        s[BEAMGEN_S_T_PEAK] = tt[k];
        s[BEAMGEN_S_U2_END] = uv[BEAMGEN_OUTPUTS * (m - 1) + 1];
        s[BEAMGEN_S_MAX_U1] = beamgen_max_abs(uv, BEAMGEN_OUTPUTS, m);
    } else {
        s[BEAMGEN_S_PEAK] = s[BEAMGEN_S_T_PEAK] = s[BEAMGEN_S_U2_END] = s[BEAMGEN_S_MAX_U1] = NAN;
    }
}

int BG(batch)(int n, int loop, int n_points, double rtol, double atol, long max_steps, const double *const *motion,
              const double *const *par, const double *const *t_out, const int *n_out, const double *bound,
              const double *const *slopes, int n_nodes, int mu1, int mu2, double slope_limit, double *summary)
{
    if (n <= 0 || n_points < 0 || (loop != 0 && loop != 1) || !summary || (n_points && (!motion || !par || !t_out
        || !n_out || !bound)))
        return RADAU5_BAD_INPUT;
    int rows = 1;
    for (int p = 0; p < n_points; ++p) {
        if (n_out[p] < 1 || !t_out[p]) return RADAU5_BAD_INPUT;
        if (n_out[p] > rows) rows = n_out[p];
    }
    if (slopes && (n_nodes < 1 || mu2 < 1 || mu1 < 0 || mu1 + mu2 > n)) return RADAU5_BAD_INPUT;
    /* one block for every point: y0 = 0, the rows and their outputs */
    double *block = malloc(((size_t)n + (size_t)rows * n + BEAMGEN_OUTPUTS * (size_t)rows) * sizeof(double));
    if (!block) return RADAU5_NO_MEMORY;
    double *y0 = block, *y = block + n, *uv = y + (size_t)rows * n;
    for (int i = 0; i < n; ++i) y0[i] = 0.0;
    for (int p = 0; p < n_points; ++p) {
        double *s = summary + (size_t)p * BEAMGEN_SUMMARY;
        double *stats = s + BEAMGEN_S_STATS;
        for (int i = 0; i < 6; ++i) stats[i] = 0.0; /* a state-count mismatch returns before the loop sets them */
        int n_done = 0;
        const double start = beamgen_now();
        const int code = loop == 1
            ? BG(rodas_integrate)(n, y0, t_out[p], n_out[p], rtol, atol, 0.0, 0.0, max_steps, motion[p], par[p], y,
                                  &n_done, stats, (beamgen_progress)0)
            : BG(integrate)(n, y0, t_out[p], n_out[p], rtol, atol, 0.0, 0.0, max_steps, motion[p], par[p], y,
                            &n_done, stats, (beamgen_progress)0);
        const double looped = beamgen_now();
        BG(summarise)(n, code, n_done, t_out[p], y, motion[p], par[p], bound[p], slopes ? slopes[p] : (double *)0,
                      n_nodes, mu1, mu2, slope_limit, uv, s);
        s[BEAMGEN_S_LOOP_S] = looped - start;
        s[BEAMGEN_S_POINT_S] = beamgen_now() - start;
    }
    free(block);
    return 0;
}

#endif /* BEAMGEN_BATCH_H */
