/* ---------------------------------------------------------------------------------------------------------
 * Radau IIA (order 5) integrator for the kernel BEAMGEN_PREFIX: the whole time loop in native code.
 *
 * A faithful C99 port of scipy.integrate._ivp.radau.Radau (scipy 1.17): same coefficients (C, E, T, TI,
 * MU_REAL, MU_COMPLEX, P), the same simplified Newton iteration on the transformed stage variables with one
 * real and one complex LU factorisation, the same embedded third-order error estimate (with the extra
 * evaluation after a rejection), the same step-size control (scipy's variant of the predictive Gustafsson
 * controller, including its use of the stored step size as "h_abs_old"), the same Jacobian-reuse rules and
 * the same cubic collocation polynomial for dense output and as Newton predictor.
 *
 * Deviations from scipy, all deliberate:
 *   - after an accepted step that follows another, the new step size comes from Soederlind's PI.4.2 controller
 *     (radau5_pi_factor) instead of scipy's predictive one. On the beam scenes the error estimate swings by a
 *     factor of 4 from step to step at a constant step size; the predictive controller grows h on each low value
 *     and is rejected on the next attempt, a limit cycle that rejected one attempt in six (at (10,10,10,10)
 *     and rtol 2e-5: 140 rejections in 794 attempts; with PI.4.2, 10 in 716), each rejection costing a Newton
 *     solve and two factorisations. The first step and every rejection keep scipy's rule. Define
 *     RADAU5_SCIPY_CONTROLLER to build scipy's controller throughout (docs/benchmarks.md compares the two);
 *   - a converged Newton solution that gives a non-finite y_new or error norm is treated like a Newton
 *     failure (h halved, LU recomputed) instead of being accepted (scipy accepts a NaN error norm);
 *   - first_step larger than the interval is clamped rather than rejected;
 *   - an exactly zero pivot is reported (code 4) instead of scipy's warning + inf/NaN.
 *
 * Included (through beamgen_integrators.h) by a kernel translation unit that defines BG(rhs) and BG(jac)
 * (docs/architecture.md).
 * No allocation inside the step loop: all work arrays come from one malloc per call.
 * ------------------------------------------------------------------------------------------------------- */
#ifndef BEAMGEN_RADAU5_H
#define BEAMGEN_RADAU5_H
#include "beamgen_loop.h"

/* S6 = sqrt(6); values below are the double-precision numbers scipy computes at import. */
#define RADAU5_S6 2.449489742783178098197284074705891391965947480656670128432692567
static const double radau5_C[3] = {
    (4.0 - RADAU5_S6) / 10.0, (4.0 + RADAU5_S6) / 10.0, 1.0};
static const double radau5_E[3] = {
    (-13.0 - 7.0 * RADAU5_S6) / 3.0, (-13.0 + 7.0 * RADAU5_S6) / 3.0, -1.0 / 3.0};
static const double radau5_T[3][3] = {
    {0.09443876248897524, -0.14125529502095421, 0.03002919410514742},
    {0.25021312296533332, 0.20412935229379994, -0.38294211275726192},
    {1.0, 1.0, 0.0}};
static const double radau5_TI[3][3] = {
    {4.17871859155190428, 0.32768282076106237, 0.52337644549944951},
    {-4.17871859155190428, -0.32768282076106237, 0.47662355450055044},
    {0.50287263494578682, -2.57192694985560522, 0.59603920482822492}};
static const double radau5_P[3][3] = {
    {13.0 / 3.0 + 7.0 * RADAU5_S6 / 3.0, -23.0 / 3.0 - 22.0 * RADAU5_S6 / 3.0, 10.0 / 3.0 + 5.0 * RADAU5_S6},
    {13.0 / 3.0 - 7.0 * RADAU5_S6 / 3.0, -23.0 / 3.0 + 22.0 * RADAU5_S6 / 3.0, 10.0 / 3.0 - 5.0 * RADAU5_S6},
    {1.0 / 3.0, -8.0 / 3.0, 10.0 / 3.0}};

/* MU_REAL = 3 + 3**(2/3) - 3**(1/3); MU_COMPLEX = 3 + (3**(1/3) - 3**(2/3))/2 - i (3**(5/6) + 3**(7/6))/2 */
BEAMGEN_INLINE double radau5_mu_real(void) { return 3.0 + pow(3.0, 2.0 / 3.0) - pow(3.0, 1.0 / 3.0); }
BEAMGEN_INLINE double complex radau5_mu_complex(void)
{
    return (3.0 + 0.5 * (pow(3.0, 1.0 / 3.0) - pow(3.0, 2.0 / 3.0)))
           - 0.5 * I * (pow(3.0, 5.0 / 6.0) + pow(3.0, 7.0 / 6.0));
}

BEAMGEN_INLINE double radau5_powi(double x, int k)
{
    double r = 1.0;
    for (int i = 0; i < k; ++i) r *= x;
    return r;
}

/* scipy predict_factor; h_abs_old <= 0 or error_norm_old < 0 stand for None. */
BEAMGEN_INLINE double radau5_predict_factor(double h_abs, double h_abs_old, double error_norm, double error_norm_old)
{
    double multiplier;
    if (error_norm_old < 0.0 || h_abs_old <= 0.0 || error_norm == 0.0)
        multiplier = 1.0;
    else
        multiplier = h_abs / h_abs_old * pow(error_norm_old / error_norm, 0.25);
    return (multiplier < 1.0 ? multiplier : 1.0) * pow(error_norm, -0.25); /* error_norm == 0 -> inf */
}

/* Soederlind's PI.4.2 step-size factor (G. Soederlind, Digital filters in adaptive time-stepping, ACM TOMS 29,
   2003) for an error estimate of order k = 4: (1/e_n)^(3/(5k)) e_{n-1}^(1/(5k)), where e_n and e_{n-1} are the
   error norms of this accepted step and the one before. The second factor damps the step-to-step swings of the
   estimate that an elementary or predictive controller turns into rejected attempts. The floor keeps a zero
   error norm (a state at rest) from making 0 * inf: the factor is then capped by RADAU5_MAX_FACTOR. */
BEAMGEN_INLINE double radau5_pi_factor(double error_norm, double error_norm_old)
{
    const double e = error_norm > 1e-300 ? error_norm : 1e-300, e_old = error_norm_old > 1e-300 ? error_norm_old : 1e-300;
    return pow(e, -3.0 / 20.0) * pow(e_old, 1.0 / 20.0);
}

/* Collocation polynomial of the last accepted step (scipy RadauDenseOutput):
   y(t) = y_old + Q [x, x^2, x^3]^T, x = (t - t_old)/h, Q[i*3+j] = sum_k Z[k][i] P[k][j]. */
BEAMGEN_INLINE void radau5_dense_eval(int n, double t, double t_old, double h, const double *y_old, const double *Q,
                              double *out)
{
    const double x = (t - t_old) / h;
    const double p0 = x, p1 = x * x, p2 = x * x * x;
    for (int i = 0; i < n; ++i)
        out[i] = (Q[3 * i] * p0 + Q[3 * i + 1] * p1 + Q[3 * i + 2] * p2) + y_old[i];
}

/* The Radau IIA step loop (scipy's Radau._step_impl and its dense output), with the contract, arguments, codes
   and statistics of beamgen_loop.h; stats[4] counts the real and the complex LU decompositions separately, as
   scipy's nlu. first_step <= 0 chooses with scipy's select_initial_step of order 3. BG(integrate) (below) runs
   this loop. */
BEAMGEN_INLINE int BG(radau5_run)(int n, int avx2_build, const double *y0, const double *t_out, int n_out,
                                           double rtol, double atol, double first_step, double max_step,
                                           long max_steps, const double *motion,
                                           const double *par, double *y_out, int *n_done, double *stats,
                                           beamgen_progress progress, beamgen_resume *resume)
{
    (void)avx2_build; /* 1 in the AVX2 build: vector stages and inverse solves */
    BEAMGEN_LOOP_BEGIN

    /* ---- one allocation for all work arrays ---- */
    const size_t n_dbl = 11 * (size_t)n      /* y, y_new, f, f_new, scale, tmp, err, ZE, y_old, fr, f_old */
                         + 6 * 3 * (size_t)n /* Z, Z0, W, dW, F, Q */
                         + 2 * nn;           /* J, LU_real */
    const int vector = RADAU5_USE_VECTOR_SOLVE(avx2_build, n); /* solve by inverses, not LU */
    const size_t n_inv = vector ? 7 * RADAU5_VECTOR_ROWS(n) : 0; /* X, AT, Xre, Xim; scratch W, Wre, Wim */
    const size_t n_work = BEAMGEN_STAGE_WORK(avx2_build); /* a split rhs's workspace */
    const size_t n_vec = n_inv + n_work;
    const size_t bytes = nn * sizeof(double complex) + (size_t)n * sizeof(double complex)
                         + n_dbl * sizeof(double) + 2 * (size_t)n * sizeof(int)
                         + (n_vec ? n_vec * sizeof(beamgen_v4d) + 32 : 0); /* + 32: room to align them */
    const int resuming = resume && resume->active && resume->n == n; /* go on from the call before */
    if (resume && resume->active && !resuming) beamgen_resume_clear(resume);
    void *block = resuming ? resume->block : malloc(bytes);
    if (!block) return RADAU5_NO_MEMORY;
    int kept = 0; /* the block kept in *resume for the next call */
    double complex *LUc = (double complex *)block; /* complex first: strictest alignment */
    double complex *fc = LUc + nn;
    double *d = (double *)(fc + n);
    double *y = d; d += n;
    double *y_new = d; d += n;
    double *f = d; d += n;
    double *f_new = d; d += n;
    double *scale = d; d += n;
    double *tmp = d; d += n;
    double *err = d; d += n;
    double *ZE = d; d += n;
    double *y_old = d; d += n;
    double *fr = d; d += n;
    double *f_old = d; d += n; /* f at the start of the last accepted step: a rollback's (beamgen_resume) */
    double *Z = d; d += 3 * n;
    double *Z0 = d; d += 3 * n;
    double *W = d; d += 3 * n;
    double *dW = d; d += 3 * n;
    double *F = d; d += 3 * n;
    double *Q = d; d += 3 * n;
    double *J = d; d += nn;
    double *LUr = d; d += nn;
    int *piv = (int *)d;
    beamgen_v4d *vectors = (beamgen_v4d *)(((uintptr_t)(piv + 2 * n) + 31) & ~(uintptr_t)31);
    radau5_factors fac;
    radau5_factors_init(&fac, nn, LUr, LUc, piv, piv + n, vectors, n_inv, RADAU5_VECTOR_ROWS(n), 1);
    if (resuming) fac = resume->fac; /* the same block: the same pointers, and the factors of the last call */
#ifdef BEAMGEN_HAVE_RHS_STAGES
    beamgen_v4d *stage_work = n_work ? vectors + n_inv : NULL;
#endif

    const double MU_REAL = radau5_mu_real();
    const double complex MU_COMPLEX = radau5_mu_complex();
    const double complex TI_COMPLEX[3] = {radau5_TI[1][0] + I * radau5_TI[2][0],
                                          radau5_TI[1][1] + I * radau5_TI[2][1],
                                          radau5_TI[1][2] + I * radau5_TI[2][2]};

    /* look-ahead (beamgen_resume): a call that starts inside the step kept by the call before goes on from it
       (ahead), or, with rollback, redoes it from its start to end on t_out[0] (redo); steps end on t_clip */
    const int ahead = resuming && resume->have_sol && resume->t > t0;
    const int redo = ahead && resume->rollback;
    const int lookahead = resume && resume->lookahead && !redo;
    const double t_clip = !lookahead ? t_bound : resume->bounded ? fmax(resume->t_stop, t_bound) : INFINITY;
    t = t0;
    if (ahead && !(redo ? t0 > resume->sol_t_old && n_out == 1 : t0 >= resume->sol_t_old)) { /* not in the step */
        code = RADAU5_BAD_INPUT;
        goto done;
    }
    if (ahead) {
        t = redo ? resume->sol_t_old : resume->t;
        if (redo) {
            memcpy(y, y_old, (size_t)n * sizeof(double));
            memcpy(f, f_old, (size_t)n * sizeof(double));
        }
        for (; k_out < n_out && t_out[k_out] <= t; ++k_out) { /* the rows inside the kept step: its polynomial */
            double *row = y_out + (size_t)k_out * n;
            if (t_out[k_out] == t)
                memcpy(row, y, (size_t)n * sizeof(double));
            else
                radau5_dense_eval(n, t_out[k_out], resume->sol_t_old, resume->sol_h, y_old, Q, row);
        }
    } else {
        if (!beamgen_loop_start(n, y0, t_out, n_out, y, y_out, &k_out, &code)) goto done;
        /* ---- scipy Radau.__init__ ---- */
        BG(fun)(t, y, &mo, par, f);
        ++nfev;
    }

    double h_abs = redo ? resume->h_abs_start : resuming ? resume->h_abs
                   : first_step > 0.0 ? (first_step < t_clip - t0 ? first_step : t_clip - t0) /* self.h_abs */
                                      : BG(initial_step)(n, 3, t0, t_clip, y, f, rtol, atol, max_step, &mo, par, scale, tmp, f_new, &nfev);
    double h_abs_old_s = redo ? resume->h_abs_old_start : resuming ? resume->h_abs_old : -1.0; /* self.h_abs_old (None) */
    double error_norm_old_s = redo ? resume->error_norm_old_start /* self.error_norm_old (None) */
                              : resuming ? resume->error_norm_old : -1.0;
    /* the step control at the start of the last accepted step, kept for a rollback (set with each step) */
    double h_abs_start = 0.0, h_abs_old_start = 0.0, error_norm_old_start = 0.0;
    const double newton_tol = fmax(10.0 * RADAU5_EPS / rtol, fmin(0.03, sqrt(rtol)));

    int current_jac = 1;
    int lu_valid = 0;  /* LU_real / LU_complex not None */
    int have_sol = 0;  /* self.sol not None */
    double sol_t_old = t0, sol_h = 1.0;
    int lu_of_jac = 0;      /* resumed runs: the factors are of the current Jacobian (with fac.cr, of which step) */
    double h_wanted = 0.0;  /* resumed runs: the last accepted step before it was clipped to end on t_clip */
    int clipped = 0;        /* ... and whether it was */
    if (resuming) { /* the Jacobian, its factors and the last step's polynomial of the call before */
        current_jac = resume->current_jac;
        lu_valid = resume->lu_valid;
        have_sol = resume->have_sol;
        sol_t_old = resume->sol_t_old;
        sol_h = resume->sol_h;
        lu_of_jac = resume->lu_of_jac;
        if (redo) current_jac = lu_valid = 0; /* J and the factors are the kept step's: not of its start */
    } else {
        BG(jacobian)(t, y, &mo, par, J);
        fac.reduced = radau5_second_order(n, J); /* checked once per Jacobian, not per LU */
        ++njev;
    }

    /* ---- step loop (scipy Radau._step_impl) ---- */
    while (t < t_bound) {
        if (max_steps > 0 && n_acc >= max_steps) { code = RADAU5_TOO_MANY_STEPS; goto done; }

        const double min_step = 10.0 * fabs(nextafter(t, INFINITY) - t);
        double h_abs_s, h_abs_old, error_norm_old;
        h_abs_s = h_abs;
        if (h_abs > max_step) {
            h_abs_s = max_step; h_abs_old = -1.0; error_norm_old = -1.0;
        } else if (h_abs < min_step) {
            h_abs_s = min_step; h_abs_old = -1.0; error_norm_old = -1.0;
        } else {
            h_abs_old = h_abs_old_s; error_norm_old = error_norm_old_s;
        }
        double hs = h_abs_s; /* local h_abs */

        int rejected = 0, step_accepted = 0, nonfinite_seen = 0;
        int n_iter = 0;
        double rate = -1.0, error_norm = 0.0, safety = 1.0, t_new = t, h = hs;
        while (!step_accepted) {
            if (hs < min_step) {
                code = nonfinite_seen ? RADAU5_NONFINITE : RADAU5_TOO_SMALL_STEP;
                goto done;
            }
            h = hs;
            t_new = t + h;
            clipped = t_new - t_clip > 0.0;
            if (clipped) t_new = t_clip;
            h_wanted = h;
            h = t_new - t;
            hs = fabs(h);

            if (!have_sol) {
                for (int i = 0; i < 3 * n; ++i) Z0[i] = 0.0;
            } else {
                for (int s = 0; s < 3; ++s) {
                    radau5_dense_eval(n, t + h * radau5_C[s], sol_t_old, sol_h, y_old, Q, Z0 + s * n);
                    for (int i = 0; i < n; ++i) Z0[s * n + i] -= y[i];
                }
            }
            for (int i = 0; i < n; ++i) scale[i] = atol + fabs(y[i]) * rtol;

            int converged = 0;
            int newton_nonfinite = 0;
            while (!converged) {
                /* resumed runs: a step clipped to end on a communication point changes the step size and so
                   invalidates the factors, yet the next step is often clipped to the same size: factors of the
                   current Jacobian for this h are still the ones to use */
                if (!lu_valid && resume && lu_of_jac && fac.cr == MU_REAL / h) lu_valid = 1;
                if (!lu_valid) {
                    fac.cr = MU_REAL / h;
                    fac.cc = MU_COMPLEX / h;
                    int rc = radau5_factor_real(n, J, &fac, vector);
                    ++nlu;
                    if (rc == 0) { rc = radau5_factor_complex(n, J, &fac, vector); ++nlu; }
                    if (rc != 0) { code = rc < 0 ? RADAU5_NONFINITE : RADAU5_SINGULAR; goto done; }
                    lu_valid = 1;
                    lu_of_jac = 1;
                }

                /* ---- solve_collocation_system ---- */
                {
                    const double M_real = MU_REAL / h;
                    const double complex M_complex = MU_COMPLEX / h;
                    for (int s = 0; s < 3; ++s)
                        for (int i = 0; i < n; ++i)
                            W[s * n + i] = radau5_TI[s][0] * Z0[i] + radau5_TI[s][1] * Z0[n + i]
                                           + radau5_TI[s][2] * Z0[2 * n + i];
                    memcpy(Z, Z0, 3 * (size_t)n * sizeof(double));
                    double dW_norm_old = -1.0;
                    rate = -1.0;
                    converged = 0;
                    newton_nonfinite = 0;
                    int k;
                    /* the inputs at the stage times, once per Newton solve */
                    double u_stage[3][BEAMGEN_INPUTS];
                    for (int s = 0; s < 3; ++s)
                        beamgen_motion_at(&mo, t + h * radau5_C[s], u_stage[s], NULL);
#ifdef BEAMGEN_HAVE_RHS_STAGES
                    if (BEAMGEN_USE_STAGES(avx2_build))
                        for (int j = 0; j < BEAMGEN_INPUTS; ++j)
                            u_lanes[j] = (beamgen_v4d){u_stage[0][j], u_stage[1][j], u_stage[2][j], u_stage[2][j]};
#endif
                    for (k = 0; k < RADAU5_NEWTON_MAXITER; ++k) {
#ifdef BEAMGEN_HAVE_RHS_STAGES
                        /* the three stages in one call, lane s = stage s (lane 3 repeats 2) */
                        if (BEAMGEN_USE_STAGES(avx2_build)) {
                            for (int i = 0; i < n; ++i) {
                                const double z2 = y[i] + Z[2 * n + i];
                                y_lanes[i] = (beamgen_v4d){y[i] + Z[i], y[i] + Z[n + i], z2, z2};
                            }
                            BEAMGEN_RHS_STAGES(y_lanes, u_lanes, par, f_lanes, stage_work);
                            for (int i = 0; i < n; ++i) {
                                F[i] = f_lanes[i][0];
                                F[n + i] = f_lanes[i][1];
                                F[2 * n + i] = f_lanes[i][2];
                            }
                            nfev += 3;
                        } else
#endif
                        for (int s = 0; s < 3; ++s) {
                            for (int i = 0; i < n; ++i) tmp[i] = y[i] + Z[s * n + i];
                            BG(rhs)(tmp, u_stage[s], par, F + s * n);
                            ++nfev;
                        }
                        if (!radau5_all_finite(F, 3 * n)) { newton_nonfinite = 1; break; }

                        for (int i = 0; i < n; ++i) {
                            const double F0 = F[i], F1 = F[n + i], F2 = F[2 * n + i];
                            fr[i] = (F0 * radau5_TI[0][0] + F1 * radau5_TI[0][1] + F2 * radau5_TI[0][2])
                                    - M_real * W[i];
                            fc[i] = (F0 * TI_COMPLEX[0] + F1 * TI_COMPLEX[1] + F2 * TI_COMPLEX[2])
                                    - M_complex * (W[n + i] + I * W[2 * n + i]);
                        }
                        radau5_solve_real(n, &fac, fr, vector);
                        radau5_solve_complex(n, &fac, fc, vector);
                        for (int i = 0; i < n; ++i) {
                            dW[i] = fr[i];
                            dW[n + i] = creal(fc[i]);
                            dW[2 * n + i] = cimag(fc[i]);
                        }
                        const double dW_norm = radau5_rms_scaled(dW, scale, 3 * n, n);
                        if (dW_norm_old >= 0.0) rate = dW_norm / dW_norm_old;

                        if (rate >= 0.0
                            && (rate >= 1.0
                                || radau5_powi(rate, RADAU5_NEWTON_MAXITER - k) / (1.0 - rate) * dW_norm > newton_tol))
                            break;

                        for (int i = 0; i < 3 * n; ++i) W[i] += dW[i];
                        for (int s = 0; s < 3; ++s)
                            for (int i = 0; i < n; ++i)
                                Z[s * n + i] = radau5_T[s][0] * W[i] + radau5_T[s][1] * W[n + i]
                                               + radau5_T[s][2] * W[2 * n + i];

                        if (dW_norm == 0.0 || (rate >= 0.0 && rate / (1.0 - rate) * dW_norm < newton_tol)) {
                            converged = 1;
                            break;
                        }
                        dW_norm_old = dW_norm;
                    }
                    n_iter = k + 1;
                    if (k == RADAU5_NEWTON_MAXITER) n_iter = k; /* python's loop variable stops at MAXITER-1 */
                }

                if (!converged) {
                    if (newton_nonfinite) nonfinite_seen = 1;
                    if (current_jac) break;
                    BG(jacobian)(t, y, &mo, par, J);
                    lu_of_jac = 0;
                    fac.reduced = radau5_second_order(n, J); /* checked once per Jacobian, not per LU */
                    ++njev;
                    current_jac = 1;
                    lu_valid = 0;
                }
            }

            if (!converged) {
                hs *= 0.5;
                lu_valid = 0;
                ++n_rej;
                continue;
            }

            for (int i = 0; i < n; ++i) {
                y_new[i] = y[i] + Z[2 * n + i];
                ZE[i] = (Z[i] * radau5_E[0] + Z[n + i] * radau5_E[1] + Z[2 * n + i] * radau5_E[2]) / h;
                err[i] = f[i] + ZE[i];
            }
            radau5_solve_real(n, &fac, err, vector);
            for (int i = 0; i < n; ++i) {
                const double ay = fabs(y[i]), ayn = fabs(y_new[i]);
                scale[i] = atol + (ay > ayn ? ay : ayn) * rtol;
            }
            error_norm = radau5_rms_scaled(err, scale, n, n);
            safety = 0.9 * (2 * RADAU5_NEWTON_MAXITER + 1) / (2 * RADAU5_NEWTON_MAXITER + n_iter);

            if (rejected && error_norm > 1.0) {
                for (int i = 0; i < n; ++i) tmp[i] = y[i] + err[i];
                BG(fun)(t, tmp, &mo, par, f_new);
                ++nfev;
                for (int i = 0; i < n; ++i) err[i] = f_new[i] + ZE[i];
                radau5_solve_real(n, &fac, err, vector);
                error_norm = radau5_rms_scaled(err, scale, n, n);
            }

            if (!isfinite(error_norm) || !radau5_all_finite(y_new, n)) {
                /* not in scipy: a non-finite solution is a failed step, handled like a Newton failure */
                nonfinite_seen = 1;
                hs *= 0.5;
                lu_valid = 0;
                ++n_rej;
                continue;
            }

            if (error_norm > 1.0) {
                const double factor = radau5_predict_factor(hs, h_abs_old, error_norm, error_norm_old);
                const double m = safety * factor;
                hs *= (m > RADAU5_MIN_FACTOR ? m : RADAU5_MIN_FACTOR);
                lu_valid = 0;
                rejected = 1;
                ++n_rej;
            } else {
                step_accepted = 1;
            }
        }

        /* ---- accepted: scipy's tail of _step_impl ---- */
        const int recompute_jac = n_iter > 2 && rate > 1e-3;
#ifdef RADAU5_SCIPY_CONTROLLER
        double factor = radau5_predict_factor(hs, h_abs_old, error_norm, error_norm_old);
#else
        double factor = error_norm_old < 0.0 ? radau5_predict_factor(hs, h_abs_old, error_norm, error_norm_old)
                                             : radau5_pi_factor(error_norm, error_norm_old);
#endif
        factor = safety * factor;
        if (factor > RADAU5_MAX_FACTOR) factor = RADAU5_MAX_FACTOR;
        if (!recompute_jac && factor < 1.2)
            factor = 1.0;
        else
            lu_valid = 0;

        BG(fun)(t_new, y_new, &mo, par, f_new);
        ++nfev;
        if (recompute_jac) {
            BG(jacobian)(t_new, y_new, &mo, par, J);
            lu_of_jac = 0;
            fac.reduced = radau5_second_order(n, J); /* checked once per Jacobian, not per LU */
            ++njev;
            current_jac = 1;
        } else {
            current_jac = 0;
        }

        h_abs_start = h_abs, h_abs_old_start = h_abs_old_s, error_norm_old_start = error_norm_old_s;
        h_abs_old_s = h_abs; /* scipy: self.h_abs_old = self.h_abs (value stored before this step) */
        error_norm_old_s = error_norm;
        h_abs = hs * factor;

        memcpy(y_old, y, (size_t)n * sizeof(double));
        memcpy(y, y_new, (size_t)n * sizeof(double));
        if (resume) memcpy(f_old, f, (size_t)n * sizeof(double));
        memcpy(f, f_new, (size_t)n * sizeof(double));
        const double t_old = t;
        t = t_new;
        ++n_acc;

        /* dense output of this step: Q = Z^T P */
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < 3; ++j)
                Q[3 * i + j] = Z[i] * radau5_P[0][j] + Z[n + i] * radau5_P[1][j] + Z[2 * n + i] * radau5_P[2][j];
        sol_t_old = t_old;
        sol_h = t - t_old;
        have_sol = 1;

        BEAMGEN_WRITE_ROWS(t, tk, row, radau5_dense_eval(n, tk, sol_t_old, sol_h, y_old, Q, row))
        BEAMGEN_REPORT_PROGRESS
    }

    if (resume && n_acc > 0) { /* kept for the next call */
        resume->active = 1;
        resume->n = n;
        resume->block = block;
        resume->fac = fac;
        /* a last step clipped to end on t_clip says nothing against the step it was to be: the next call
           starts from that (else every communication point would shrink the step sequence) */
        resume->h_abs = clipped && h_wanted > h_abs ? h_wanted : h_abs;
        resume->t = t;
        resume->h_abs_start = h_abs_start;
        resume->h_abs_old_start = h_abs_old_start;
        resume->error_norm_old_start = error_norm_old_start;
        resume->h_abs_old = h_abs_old_s;
        resume->error_norm_old = error_norm_old_s;
        resume->current_jac = current_jac;
        resume->lu_valid = lu_valid;
        resume->have_sol = have_sol;
        resume->sol_t_old = sol_t_old;
        resume->sol_h = sol_h;
        resume->lu_of_jac = lu_of_jac;
        kept = 1;
    }

done:
    beamgen_loop_finish(stats, n_acc, n_rej, nfev, njev, nlu, t, k_out, n_done);
    if (!resume) {
        free(block);
    } else if (!kept && !(resuming && code == RADAU5_OK)) { /* a failed call: the next starts afresh */
        if (!resuming) free(block);
        beamgen_resume_clear(resume); /* frees the kept block */
    } /* a resumed call that took no step (t_out[0] == t_out[n_out-1]) keeps the state as it was */
    return code;
}

/* <prefix>_integrate: the loop built for the baseline ISA and for AVX2, with n fixed where the kernel fixes it;
   <prefix>_integrate_resume: the same, going on from the call before (beamgen_resume, beamgen_loop.h) */
BEAMGEN_DEFINE_ENTRY(radau5_run, integrate)
#ifndef BEAMGEN_LOOPS_OBJECT
BEAMGEN_RESUME_ENTRY(radau5_run, integrate_resume)
#endif

#endif /* BEAMGEN_RADAU5_H */
