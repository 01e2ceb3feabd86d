/* ---- beamgen: what the two compiled time loops share: arguments, the first step, start and end ----
 *
 * Both loops (beamgen_radau5.h, beamgen_rodas5p.h) integrate y' = rhs(y, u(t), par) for the kernel BG(rhs),
 * BG(jac) of this translation unit, with u(t) from a motion program (beamgen_motion.h), and take the same
 * arguments (BEAMGEN_LOOP_ARGS), return the same codes and fill the same statistics:
 *
 *   Integrate from t_out[0] (y0 given there) and write y at every t_out[k] (k = 0..n_out-1, non-decreasing)
 *   into y_out[k*n + i] using the loop's dense output. The output grid does not influence the step sequence.
 *   Returns 0 on success; on failure a nonzero code
 *     1: step size too small, 2: non-finite state, 3: too many steps (accepted steps >= max_steps),
 *     4: singular matrix (exactly zero pivot), 5: invalid arguments, 6: allocation failure,
 *     7: interrupted (the progress callback returned nonzero)
 *   and sets stats[5] to the time reached; y_out rows for t_out[k] <= that time are filled and
 *   *n_done = number of rows filled.
 *   stats[0] = accepted steps, stats[1] = rejected step attempts, stats[2] = rhs evaluations,
 *   stats[3] = jacobian evaluations, stats[4] = factorisations, stats[5] = last time reached.
 *   first_step <= 0 means choose automatically (scipy's select_initial_step), max_step <= 0 and
 *   max_steps <= 0 mean unlimited.
 *   progress, where not NULL, is called as progress(t, accepted steps) after every BEAMGEN_PROGRESS_EVERY-th
 *   accepted step, once that step's rows are written; a nonzero return stops the loop there (code 7). It sees
 *   nothing of the state, so a run with a callback gives the same bits as one without.
 */
#ifndef BEAMGEN_LOOP_H
#define BEAMGEN_LOOP_H
#include "beamgen_motion.h"
#include "beamgen_solve.h"

/* The progress callback of both loops (NULL: none), and how often it is called: a power of two, so the test is a
   mask; at the paper's counts 256 steps take about a millisecond, against a few microseconds for a call into
   Python. */
typedef int (*beamgen_progress)(double t, long steps);
#define BEAMGEN_PROGRESS_EVERY 256

/* The checks both loops make before they start: 0 if the arguments are valid, else RADAU5_BAD_INPUT. Sets
   *n_done = 0 and the stats to zero (stats[5] to t_out[0]) either way. */
BEAMGEN_INLINE int beamgen_check_arguments(int n, const double *y0, const double *t_out, int n_out, double rtol,
                                           double atol, const double *motion, const double *y_out, int *n_done,
                                           double *stats)
{
    if (n_done) *n_done = 0;
    if (stats) {
        for (int i = 0; i < 6; ++i) stats[i] = 0.0;
        if (t_out && n_out > 0) stats[5] = t_out[0];
    }
    if (n <= 0 || !y0 || !t_out || n_out < 1 || !y_out || !n_done || !stats)
        return RADAU5_BAD_INPUT;
    if (!(rtol > 0.0) || !(atol >= 0.0) || !isfinite(rtol) || !isfinite(atol))
        return RADAU5_BAD_INPUT;
    if (!beamgen_motion_valid(motion)) return RADAU5_BAD_INPUT;
    for (int k = 0; k < n_out; ++k) {
        if (!isfinite(t_out[k])) return RADAU5_BAD_INPUT;
        if (k > 0 && t_out[k] < t_out[k - 1]) return RADAU5_BAD_INPUT;
    }
    return 0;
}

/* The opening both loops share: the statistics' counters, the output row count, the return code and the time; the
   argument check; the motion program with the segment in use of each channel; no step bound where max_step <= 0,
   and scipy's floor on rtol (validate_tol); the vector lanes of a kernel with a vector stage function (n is the
   kernel's state count there: small); the output range. Declares n_acc, n_rej, nfev, njev, nlu, k_out, code, t,
   mo, t0, t_bound and nn = n^2. */
#ifdef BEAMGEN_HAVE_RHS_STAGES
#define BEAMGEN_STAGE_LANES beamgen_v4d y_lanes[n], f_lanes[n], u_lanes[BEAMGEN_INPUTS];
#else
#define BEAMGEN_STAGE_LANES
#endif
#define BEAMGEN_LOOP_BEGIN                                                                                     \
    long n_acc = 0, n_rej = 0, nfev = 0, njev = 0, nlu = 0;                                                    \
    int k_out = 0;                                                                                             \
    int code = RADAU5_OK;                                                                                      \
    double t;                                                                                                  \
    if (beamgen_check_arguments(n, y0, t_out, n_out, rtol, atol, motion, y_out, n_done, stats))                \
        return RADAU5_BAD_INPUT;                                                                               \
    beamgen_motion mo;                                                                                         \
    beamgen_motion_init(&mo, motion);                                                                          \
    if (!(max_step > 0.0)) max_step = INFINITY;                                                                \
    if (rtol < 100.0 * RADAU5_EPS) rtol = 100.0 * RADAU5_EPS;                                                  \
    BEAMGEN_STAGE_LANES                                                                                        \
    const double t0 = t_out[0];                                                                                \
    const double t_bound = t_out[n_out - 1];                                                                   \
    const size_t nn = (size_t)n * (size_t)n;

/* The close both loops share, at their label `done`: the statistics and the rows written, the work block freed,
   the return code. */
#define BEAMGEN_LOOP_END                                                                                       \
done:                                                                                                          \
    beamgen_loop_finish(stats, n_acc, n_rej, nfev, njev, nlu, t, k_out, n_done);                               \
    free(block);                                                                                               \
    return code;

/* The start both loops share, after their allocation: y = y0 and the rows at t_out[0]. Returns 1 to go on, else
   0 with *code set: RADAU5_NONFINITE for a non-finite y0, RADAU5_OK when there is nothing to integrate
   (t_out[0] == t_out[n_out-1]). */
BEAMGEN_INLINE int beamgen_loop_start(int n, const double *y0, const double *t_out, int n_out, double *y,
                                      double *y_out, int *k_out, int *code)
{
    memcpy(y, y0, (size_t)n * sizeof(double));
    while (*k_out < n_out && t_out[*k_out] <= t_out[0]) {
        memcpy(y_out + (size_t)*k_out * n, y, (size_t)n * sizeof(double));
        ++*k_out;
    }
    *code = radau5_all_finite(y, n) ? RADAU5_OK : RADAU5_NONFINITE;
    return *code == RADAU5_OK && t_out[0] != t_out[n_out - 1];
}

/* The kernel's vector stage function as the AVX2 build of a loop calls it (BEAMGEN_RHS_STAGES(y, u, par, f, work)),
   whether it does (BEAMGEN_USE_STAGES) and the vectors of workspace a split one needs (BEAMGEN_STAGE_WORK; none
   without the function). In a kernel's own translation unit that is BG(rhs_stages) and BEAMGEN_RHS_STAGES_WORK; a
   loop object (beamgen_loops.h) serves every kernel of its state count, so there they are what the kernel it is
   linked into names in BG(stages) (beamgen_integrators.h): a null function for a kernel without one. */
typedef struct {
    void (*rhs)(const beamgen_v4d *restrict y, const beamgen_v4d *restrict u, const double *restrict par,
                beamgen_v4d *restrict out, beamgen_v4d *restrict w);
    long work;
} beamgen_stages;
#if defined(BEAMGEN_LOOPS_OBJECT) && defined(BEAMGEN_HAVE_RHS_STAGES)
#define BEAMGEN_USE_STAGES(avx2_build) ((avx2_build) && BG(stages).rhs)
#define BEAMGEN_RHS_STAGES BG(stages).rhs
#define BEAMGEN_STAGE_WORK(avx2_build) (BEAMGEN_USE_STAGES(avx2_build) ? (size_t)BG(stages).work : 0)
#elif defined(BEAMGEN_HAVE_RHS_STAGES)
#define BEAMGEN_USE_STAGES(avx2_build) (avx2_build)
#define BEAMGEN_RHS_STAGES BG(rhs_stages)
#define BEAMGEN_STAGE_WORK(avx2_build) ((avx2_build) ? (size_t)BEAMGEN_RHS_STAGES_WORK : 0)
#else
#define BEAMGEN_STAGE_WORK(avx2_build) ((size_t)0)
#endif

/* What the Radau loop keeps between the calls of a run that goes on (BG(integrate_resume)): its work arrays (the
   state, the Jacobian and its factors, the last step's collocation polynomial) and the step control's numbers, so
   that the next call continues the step sequence instead of starting afresh: no new first step, Jacobian or
   factorisation, and the Newton iteration starts from the last step's polynomial. A co-simulation step is one such
   call (generator/fmu). `active` is 0 before the first call (and after a failed one, or beamgen_resume_clear): the
   call then starts as BG(integrate) does. The caller owns the struct and frees it with beamgen_resume_clear.

   Look-ahead (the caller sets lookahead, bounded, t_stop and rollback before each call). With lookahead, the steps
   do not end on t_out[n_out-1]: the loop keeps its own step sizes, writes the rows from the collocation polynomial
   of the step that holds them (as for any output time), and keeps the step that passes the last one: the loop is
   then "ahead", t > t_out[n_out-1]. A call that starts inside the kept step (t_out[0] < t) goes on from it without
   a new rhs or Jacobian, and must pass the same motion program: the caller asserts the inputs did not change. Where
   they did, the caller first makes a call with rollback and the old program, t_out = {tc} (n_out = 1): it redoes,
   from the start of the kept step (its state, rhs and step control as they were there), steps that end exactly on
   tc, so that the state there is an end-point value; the next call then starts at tc with the new program. With
   bounded, no step passes t_stop. */
typedef struct {
    int active, n;
    void *block;
    radau5_factors fac;
    double h_abs, h_abs_old, error_norm_old, sol_t_old, sol_h;
    int current_jac, lu_valid, have_sol, lu_of_jac;
    double t;                                       /* the end of the last accepted step */
    double h_abs_start, h_abs_old_start, error_norm_old_start; /* the step control at the start of that step */
    int lookahead, bounded, rollback;               /* set by the caller, per call */
    double t_stop;
} beamgen_resume;

BEAMGEN_INLINE void beamgen_resume_clear(beamgen_resume *r)
{
    free(r->block);
    memset(r, 0, sizeof *r);
}

/* The end both loops share: the statistics and the rows written */
BEAMGEN_INLINE void beamgen_loop_finish(double *stats, long n_acc, long n_rej, long nfev, long njev, long nlu,
                                        double t, int k_out, int *n_done)
{
    stats[0] = (double)n_acc;
    stats[1] = (double)n_rej;
    stats[2] = (double)nfev;
    stats[3] = (double)njev;
    stats[4] = (double)nlu;
    stats[5] = t;
    *n_done = k_out;
}

/* The rows of y_out at the output times up to t_now, after an accepted step: y itself at t_now, else the loop's
   dense output INTERPOLATE (a statement writing the state at time tk into row) */
#define BEAMGEN_WRITE_ROWS(t_now, tk, row, INTERPOLATE)                                                         \
    while (k_out < n_out && t_out[k_out] <= (t_now)) {                                                         \
        double *row = y_out + (size_t)k_out * n;                                                               \
        const double tk = t_out[k_out];                                                                        \
        if (tk == (t_now))                                                                                     \
            memcpy(row, y, (size_t)n * sizeof(double));                                                        \
        else                                                                                                   \
            INTERPOLATE;                                                                                       \
        ++k_out;                                                                                               \
    }

/* After an accepted step whose rows are written: the progress callback, every BEAMGEN_PROGRESS_EVERY-th step;
   its nonzero return ends the loop as interrupted (t, the rows written and the stats stay as they are). */
#define BEAMGEN_REPORT_PROGRESS                                                                                \
    if (progress && (n_acc & (BEAMGEN_PROGRESS_EVERY - 1)) == 0 && progress(t, n_acc)) {                       \
        code = RADAU5_INTERRUPTED;                                                                             \
        goto done;                                                                                             \
    }

/* The arguments of both loops' entry points, and the call that passes them on */
#define BEAMGEN_LOOP_ARGS                                                                                      \
    const double *y0, const double *t_out, int n_out, double rtol, double atol, double first_step,             \
        double max_step, long max_steps, const double *motion, const double *par, double *y_out, int *n_done,   \
        double *stats, beamgen_progress progress
#define BEAMGEN_LOOP_CALL                                                                                      \
    y0, t_out, n_out, rtol, atol, first_step, max_step, max_steps, motion, par, y_out, n_done, stats, progress

/* The entry point `BG(entry)(int n, BEAMGEN_LOOP_ARGS)` of a loop `BG(loop_run)`: the loop built for the baseline
   ISA, BL(loop_run_base), and, where BEAMGEN_AVX2 is defined, for AVX2, BL(loop_run_avx2) (with n fixed where the
   kernel fixes BEAMGEN_FIXED_STATES, so every loop has a known trip count); the entry checks n and picks the AVX2
   build when the CPU has it, or runs it alone with BEAMGEN_AVX2_ONLY. BEAMGEN_DEFINE_ENTRY(loop, entry) defines the
   builds (static) and the entry in a kernel's own translation unit; in a loop object (BEAMGEN_LOOPS_OBJECT) it
   defines the one build that BEAMGEN_LOOP_AVX2 selects, hidden, for the kernels it is linked into; a kernel linked
   with the loop objects (BEAMGEN_LOOPS_EXTERN) declares the builds and defines the entry with
   BEAMGEN_EXTERN_ENTRY(loop, entry). */
#ifdef BEAMGEN_FIXED_STATES
#define BEAMGEN_N_OF_BUILD BEAMGEN_FIXED_STATES
#define BEAMGEN_BUILD_N
#define BEAMGEN_PASS_N
#define BEAMGEN_CHECK_N                                                                                        \
    if (n != BEAMGEN_FIXED_STATES) { /* this kernel's state count only */                                     \
        if (n_done) *n_done = 0;                                                                               \
        return RADAU5_BAD_INPUT;                                                                               \
    }
#else
#define BEAMGEN_N_OF_BUILD n
#define BEAMGEN_BUILD_N int n,
#define BEAMGEN_PASS_N n,
#define BEAMGEN_CHECK_N
#endif
#define BEAMGEN_BUILD(attributes, linkage, loop, isa, avx2_build)                                              \
    attributes linkage int BL(loop##_##isa)(BEAMGEN_BUILD_N BEAMGEN_LOOP_ARGS, beamgen_resume *resume)         \
    {                                                                                                          \
        return BG(loop)(BEAMGEN_N_OF_BUILD, avx2_build, BEAMGEN_LOOP_CALL, resume);                            \
    }
#define BEAMGEN_DECLARE_BUILD(loop, isa)                                                                       \
    BEAMGEN_HIDDEN int BL(loop##_##isa)(BEAMGEN_BUILD_N BEAMGEN_LOOP_ARGS, beamgen_resume *resume);
#define BEAMGEN_RUN_BUILD(loop, isa) return BL(loop##_##isa)(BEAMGEN_PASS_N BEAMGEN_LOOP_CALL, resume);
#if defined(BEAMGEN_AVX2) && defined(BEAMGEN_AVX2_ONLY) /* a library for CPUs with AVX2 alone */
#define BEAMGEN_BUILDS(linkage, loop) BEAMGEN_BUILD(BEAMGEN_AVX2 BEAMGEN_LOOP_OPT, linkage, loop, avx2, 1)
#define BEAMGEN_DECLARE_BUILDS(loop) BEAMGEN_DECLARE_BUILD(loop, avx2)
#define BEAMGEN_PICK_BUILD(loop) BEAMGEN_RUN_BUILD(loop, avx2)
#elif defined(BEAMGEN_AVX2)
#define BEAMGEN_BUILDS(linkage, loop)                                                                          \
    BEAMGEN_BUILD(, linkage, loop, base, 0)                                                                    \
    BEAMGEN_BUILD(BEAMGEN_AVX2 BEAMGEN_LOOP_OPT, linkage, loop, avx2, 1)
#define BEAMGEN_DECLARE_BUILDS(loop) BEAMGEN_DECLARE_BUILD(loop, base) BEAMGEN_DECLARE_BUILD(loop, avx2)
#define BEAMGEN_PICK_BUILD(loop)                                                                               \
    __builtin_cpu_init();                                                                                      \
    if (__builtin_cpu_supports("avx2")) BEAMGEN_RUN_BUILD(loop, avx2)                                          \
    BEAMGEN_RUN_BUILD(loop, base)
#else
#define BEAMGEN_BUILDS(linkage, loop) BEAMGEN_BUILD(, linkage, loop, base, 0)
#define BEAMGEN_DECLARE_BUILDS(loop) BEAMGEN_DECLARE_BUILD(loop, base)
#define BEAMGEN_PICK_BUILD(loop) BEAMGEN_RUN_BUILD(loop, base)
#endif
#define BEAMGEN_ENTRY(loop, entry)                                                                             \
    int BG(entry)(int n, BEAMGEN_LOOP_ARGS)                                                                    \
    {                                                                                                          \
        beamgen_resume *const resume = 0; /* a run of its own */                                               \
        BEAMGEN_CHECK_N                                                                                        \
        BEAMGEN_PICK_BUILD(loop)                                                                               \
    }
/* `BG(entry)(int n, BEAMGEN_LOOP_ARGS, beamgen_resume *resume)`: the same loop, going on from the call before
   with the same resume state (the Radau loop's BG(integrate_resume)) */
#define BEAMGEN_RESUME_ENTRY(loop, entry)                                                                      \
    int BG(entry)(int n, BEAMGEN_LOOP_ARGS, beamgen_resume *resume)                                            \
    {                                                                                                          \
        BEAMGEN_CHECK_N                                                                                        \
        BEAMGEN_PICK_BUILD(loop)                                                                               \
    }
#if defined(BEAMGEN_LOOPS_OBJECT) && defined(BEAMGEN_LOOP_AVX2)
#define BEAMGEN_DEFINE_ENTRY(loop, entry) BEAMGEN_BUILD(BEAMGEN_AVX2 BEAMGEN_LOOP_OPT, BEAMGEN_HIDDEN, loop, avx2, 1)
#elif defined(BEAMGEN_LOOPS_OBJECT)
#define BEAMGEN_DEFINE_ENTRY(loop, entry) BEAMGEN_BUILD(, BEAMGEN_HIDDEN, loop, base, 0)
#else
#define BEAMGEN_DEFINE_ENTRY(loop, entry) BEAMGEN_BUILDS(static, loop) BEAMGEN_ENTRY(loop, entry)
#endif
#define BEAMGEN_EXTERN_ENTRY(loop, entry) BEAMGEN_DECLARE_BUILDS(loop) BEAMGEN_ENTRY(loop, entry)

/* f = rhs(t, y) and J = jac(t, y) with the inputs u = motion(t) (the loop's motion, with its segment cache) */
BEAMGEN_INLINE void BG(fun)(double t, const double *y, beamgen_motion *mo, const double *par, double *f)
{
    double u[BEAMGEN_INPUTS];
    beamgen_motion_at(mo, t, u, NULL);
    BG(rhs)(y, u, par, f);
}

BEAMGEN_INLINE void BG(jacobian)(double t, const double *y, beamgen_motion *mo, const double *par, double *J)
{
    double u[BEAMGEN_INPUTS];
    beamgen_motion_at(mo, t, u, NULL);
    BG(jac)(y, u, par, J);
}

/* scipy's select_initial_step for an error estimate of the given order, from (t0, y) with f = f(t0, y); one rhs
   call (counted in *nfev). scale, tmp and f_new are work arrays of n. */
BEAMGEN_INLINE double BG(initial_step)(int n, int order, double t0, double t_bound, const double *y,
                                                const double *f, double rtol, double atol, double max_step,
                                                beamgen_motion *mo, const double *par,
                                                double *scale, double *tmp, double *f_new, long *nfev)
{
    const double interval_length = t_bound - t0;
    double d0 = 0.0, d1 = 0.0, d2 = 0.0;
    for (int i = 0; i < n; ++i) {
        scale[i] = atol + fabs(y[i]) * rtol;
        d0 += (y[i] / scale[i]) * (y[i] / scale[i]);
        d1 += (f[i] / scale[i]) * (f[i] / scale[i]);
    }
    d0 = sqrt(d0 / n);
    d1 = sqrt(d1 / n);
    double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    if (h0 > interval_length) h0 = interval_length;
    for (int i = 0; i < n; ++i) tmp[i] = y[i] + h0 * f[i];
    BG(fun)(t0 + h0, tmp, mo, par, f_new);
    ++*nfev;
    for (int i = 0; i < n; ++i) {
        double v = (f_new[i] - f[i]) / scale[i];
        d2 += v * v;
    }
    d2 = sqrt(d2 / n) / h0;
    double h1;
    if (d1 <= 1e-15 && d2 <= 1e-15)
        h1 = (1e-6 > h0 * 1e-3) ? 1e-6 : h0 * 1e-3;
    else
        h1 = pow(0.01 / (d1 > d2 ? d1 : d2), 1.0 / (order + 1));
    double h_abs = 100.0 * h0;
    if (h1 < h_abs) h_abs = h1;
    if (interval_length < h_abs) h_abs = interval_length;
    if (max_step < h_abs) h_abs = max_step;
    if (!(h_abs > 0.0)) h_abs = 1e-6; /* non-finite f0: let the step loop handle it */
    return h_abs;
}

#endif /* BEAMGEN_LOOP_H */
