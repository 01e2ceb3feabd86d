/* ---------------------------------------------------------------------------------------------------------
 * Rodas5P (Steinebach 2023), a Rosenbrock method of order 5(4), for the kernel BEAMGEN_PREFIX: the whole time
 * loop in native code, beside the Radau IIA loop above (whose helpers, factorisations and codes it shares).
 *
 * A Rosenbrock step solves eight linear systems with one matrix, W = I/(h gamma) - J, instead of a Newton
 * iteration, so it has no convergence failures. Per step: one Jacobian, f(t, y), and two more rhs calls for
 * df/dt while the frame moves; per attempt: one factorisation of W and seven rhs calls. The method is
 * stiffly accurate and L-stable; it needs the exact Jacobian (J is evaluated at the start of every step) and
 * df/dt, here by a central difference along du/dt of the prescribed motion (exact for an rhs quadratic in u,
 * as Lagrange's equations with prescribed frame motion are).
 * Coefficients: beamgen_rodas5p_tableau.h (the W-transformed form, as OrdinaryDiffEq.jl's Rodas5PTableau).
 * Step control: the embedded error k_7 (stages 0-7, the last increment) in the RMS norm of the Radau loop
 * (atol + rtol max(|y|, |y_new|)),
 * h_new = h min(6, max(0.2, 0.9 err^(-1/5))), and no growth directly after a rejection (Hairer's rule).
 * Dense output: the method's fourth-order interpolant.
 * ------------------------------------------------------------------------------------------------------- */
#ifndef BEAMGEN_RODAS5P_H
#define BEAMGEN_RODAS5P_H
#include "beamgen_loop.h"
#include "beamgen_rodas5p_tableau.h"
#define RODAS5P_SAFETY 0.9
#define RODAS5P_MIN_FACTOR 0.2
#define RODAS5P_MAX_FACTOR 6.0

/* y(t_old + theta h) from the interpolant of the last accepted step; g holds g_0, g_1, g_2 (n each). Four
   states at a time with the vector extension (the same operations in the same order as the scalar tail). */
BEAMGEN_INLINE void rodas5p_dense_eval(int n, double theta, const double *restrict y_old, const double *restrict y,
                                       const double *restrict g, double *restrict out)
{
    const double th1 = 1.0 - theta;
    int i = 0;
#ifdef BEAMGEN_HAVE_V4D
    for (; i + 4 <= n; i += 4) {
        beamgen_v4d yo, y1, g0, g1, g2;
        memcpy(&yo, y_old + i, sizeof yo);
        memcpy(&y1, y + i, sizeof y1);
        memcpy(&g0, g + i, sizeof g0);
        memcpy(&g1, g + n + i, sizeof g1);
        memcpy(&g2, g + 2 * n + i, sizeof g2);
        const beamgen_v4d v = th1 * yo + theta * (y1 + th1 * (g0 + theta * (g1 + theta * g2)));
        memcpy(out + i, &v, sizeof v);
    }
#endif
    for (; i < n; ++i)
        out[i] = th1 * y_old[i] + theta * (y[i] + th1 * (g[i] + theta * (g[n + i] + theta * g[2 * n + i])));
}

/* out = base + sum_{j<s} coef[j] x_j, x_j = x + j*n, summed in the order of j. With the vector extension, four
   states at a time with the sum in a register (plain loops would not vectorise at -O2, or would store and
   reload out[] for every term). */
BEAMGEN_INLINE void rodas5p_combine(int n, int s, const double *restrict base, const double *restrict coef,
                                    const double *restrict x, double *restrict out)
{
    int i = 0;
#ifdef BEAMGEN_HAVE_V4D
    for (; i + 4 <= n; i += 4) {
        beamgen_v4d acc, xj;
        memcpy(&acc, base + i, sizeof acc);
        for (int j = 0; j < s; ++j) {
            memcpy(&xj, x + (size_t)j * n + i, sizeof xj);
            acc += coef[j] * xj;
        }
        memcpy(out + i, &acc, sizeof acc);
    }
#endif
    for (; i < n; ++i) {
        double v = base[i];
        for (int j = 0; j < s; ++j) v += coef[j] * x[(size_t)j * n + i];
        out[i] = v;
    }
}

/* Same contract, arguments, codes and stats as the Radau loop (BG(radau5_run)); stats[4] counts the
   factorisations of W. BG(rodas_integrate) (below) runs this loop. */
BEAMGEN_INLINE int BG(rodas5p_run)(int n, int avx2_build, const double *y0, const double *t_out, int n_out,
                                            double rtol, double atol, double first_step, double max_step,
                                            long max_steps, const double *motion,
                                            const double *par, double *y_out, int *n_done, double *stats,
                                            beamgen_progress progress, beamgen_resume *resume)
{
    (void)resume; /* the Radau loop's alone */
    (void)avx2_build; /* 1 in the AVX2 build: the three evaluations at t in one vector call, inverse solves */
    BEAMGEN_LOOP_BEGIN

    /* ---- one allocation for all work arrays ---- */
    const size_t n_dbl = 10 * (size_t)n /* y, y_new, y_old, u, f0, ft, fi, scale, tmp, zero */
                         + 8 * (size_t)n /* K */
                         + 3 * (size_t)n /* g (dense output) */
                         + 2 * nn;       /* J, LU */
    const int vector = RADAU5_USE_VECTOR_SOLVE(avx2_build, n); /* solve by inverses, not LU */
    const size_t n_inv = vector ? 3 * RADAU5_VECTOR_ROWS(n) : 0; /* X, AT; scratch W */
    const size_t n_work = BEAMGEN_STAGE_WORK(avx2_build); /* a split rhs's workspace */
    const size_t n_vec = n_inv + n_work;
    const size_t bytes = n_dbl * sizeof(double) + (size_t)n * sizeof(int)
                         + (n_vec ? n_vec * sizeof(beamgen_v4d) + 32 : 0);
    void *block = malloc(bytes);
    if (!block) return RADAU5_NO_MEMORY;
    double *d = (double *)block;
    double *y = d; d += n;
    double *y_new = d; d += n;
    double *y_old = d; d += n;
    double *u = d; d += n;
    double *f0 = d; d += n;
    double *ft = d; d += n;
    double *fi = d; d += n;
    double *scale = d; d += n;
    double *tmp = d; d += n;
    double *zero = d; d += n;
    double *K = d; d += 8 * (size_t)n;
    double *g = d; d += 3 * (size_t)n;
    double *J = d; d += nn;
    double *LUr = d; d += nn;
    int *piv = (int *)d;
    beamgen_v4d *vectors = (beamgen_v4d *)(((uintptr_t)(piv + n) + 31) & ~(uintptr_t)31);
    radau5_factors fac;
    radau5_factors_init(&fac, nn, LUr, NULL, piv, NULL, vectors, n_inv, RADAU5_VECTOR_ROWS(n), 0);
#ifdef BEAMGEN_HAVE_RHS_STAGES
    beamgen_v4d *stage_work = n_work ? vectors + n_inv : NULL;
#endif

    for (int i = 0; i < n; ++i) zero[i] = 0.0;
    t = t0;
    if (!beamgen_loop_start(n, y0, t_out, n_out, y, y_out, &k_out, &code)) goto done;

    BG(fun)(t, y, &mo, par, f0);
    ++nfev;
    double h_abs = first_step > 0.0
                       ? fmin(first_step, t_bound - t0)
                       : BG(initial_step)(n, RODAS5P_EMBEDDED_ORDER, t0, t_bound, y, f0, rtol, atol, max_step, &mo,
                                                   par, scale, tmp, fi, &nfev);
    int have_f0 = 1; /* f0 = f(t, y) is current */

    /* ---- step loop ---- */
    while (t < t_bound) {
        if (max_steps > 0 && n_acc >= max_steps) { code = RADAU5_TOO_MANY_STEPS; goto done; }
        const double min_step = 10.0 * fabs(nextafter(t, INFINITY) - t);

        /* J, f and df/dt at (t, y): once per step, for every attempt */
        double u0[BEAMGEN_INPUTS], udot[BEAMGEN_INPUTS];
        beamgen_motion_at(&mo, t, u0, udot);
        BG(jac)(y, u0, par, J);
        fac.reduced = radau5_second_order(n, J); /* checked per Jacobian, as in the Radau loop */
        ++njev;
        int moving = 0;
        for (int j = 0; j < BEAMGEN_INPUTS; ++j) moving |= udot[j] != 0.0;
        if (moving) {
            /* central difference along du/dt: exact (to rounding) where the rhs is at most quadratic in u */
            const double delta = 6.0554544523933395e-06 * fmax(1.0, fabs(t)); /* cbrt(DBL_EPSILON) */
            double up[BEAMGEN_INPUTS], um[BEAMGEN_INPUTS];
            for (int j = 0; j < BEAMGEN_INPUTS; ++j) { up[j] = u0[j] + delta * udot[j]; um[j] = u0[j] - delta * udot[j]; }
#ifdef BEAMGEN_HAVE_RHS_STAGES
            /* f(u0), f(u+), f(u-) in one call; lane s is bitwise the scalar call */
            if (BEAMGEN_USE_STAGES(avx2_build)) {
                for (int i = 0; i < n; ++i) y_lanes[i] = (beamgen_v4d){y[i], y[i], y[i], y[i]};
                for (int j = 0; j < BEAMGEN_INPUTS; ++j) u_lanes[j] = (beamgen_v4d){u0[j], up[j], um[j], um[j]};
                BEAMGEN_RHS_STAGES(y_lanes, u_lanes, par, f_lanes, stage_work);
                for (int i = 0; i < n; ++i) {
                    f0[i] = f_lanes[i][0];
                    ft[i] = (f_lanes[i][1] - f_lanes[i][2]) / (2.0 * delta);
                }
                if (!have_f0) ++nfev;
                nfev += 2;
            } else
#endif
            {
                if (!have_f0) { BG(rhs)(y, u0, par, f0); ++nfev; }
                BG(rhs)(y, up, par, fi);
                BG(rhs)(y, um, par, tmp);
                nfev += 2;
                for (int i = 0; i < n; ++i) ft[i] = (fi[i] - tmp[i]) / (2.0 * delta);
            }
        } else {
            if (!have_f0) { BG(rhs)(y, u0, par, f0); ++nfev; }
            for (int i = 0; i < n; ++i) ft[i] = 0.0;
        }
        have_f0 = 1;

        int rejected = 0, nonfinite_seen = 0;
        double hs = h_abs < max_step ? h_abs : max_step;
        if (hs < min_step) hs = min_step;
        double h = hs, t_new = t, err_norm = 0.0;
        for (;;) { /* attempts */
            if (hs < min_step) {
                code = nonfinite_seen ? RADAU5_NONFINITE : RADAU5_TOO_SMALL_STEP;
                goto done;
            }
            t_new = t + hs;
            if (t_new - t_bound > 0.0) t_new = t_bound;
            h = t_new - t;
            hs = fabs(h);

            fac.cr = 1.0 / (h * RODAS5P_GAMMA);
            int rc = radau5_factor_real(n, J, &fac, vector);
            ++nlu;
            if (rc != 0) { code = rc < 0 ? RADAU5_NONFINITE : RADAU5_SINGULAR; goto done; }

            /* the inputs at the stage times (the last three stages share t + h) */
            double us[6][BEAMGEN_INPUTS];
            for (int s = 1; s < 6; ++s) beamgen_motion_at(&mo, t + rodas5p_c[s] * h, us[s], NULL);
            const double hinv = 1.0 / h;
            for (int s = 0; s < 8; ++s) {
                double *ks = K + (size_t)s * n;
                if (s == 0) {
                    for (int i = 0; i < n; ++i) ks[i] = f0[i] + h * rodas5p_d[0] * ft[i];
                } else {
                    if (s < 6) {
                        rodas5p_combine(n, s, y, rodas5p_a[s], K, u);
                    } else {
                        const double *kp = K + (size_t)(s - 1) * n;
                        for (int i = 0; i < n; ++i) u[i] += kp[i];
                    }
                    BG(rhs)(u, us[s < 6 ? s : 5], par, fi);
                    ++nfev;
                    const double ds = h * rodas5p_d[s];
                    for (int i = 0; i < n; ++i) fi[i] += ds * ft[i];
                    double hC[8];
                    for (int j = 0; j < s; ++j) hC[j] = rodas5p_C[s][j] * hinv;
                    rodas5p_combine(n, s, fi, hC, K, ks);
                }
                radau5_solve_real(n, &fac, ks, vector);
            }
            const double *k7 = K + 7 * (size_t)n;
            for (int i = 0; i < n; ++i) {
                y_new[i] = u[i] + k7[i];
                const double ay = fabs(y[i]), ayn = fabs(y_new[i]);
                scale[i] = atol + (ay > ayn ? ay : ayn) * rtol;
            }
            err_norm = radau5_rms_scaled(k7, scale, n, n);
            /* A non-finite stage reaches k_7 and y_new (every C[7][j] and a[5][j] is nonzero): then the attempt has
               failed, and the step is halved. */
            if (!isfinite(err_norm) || !radau5_all_finite(y_new, n)) {
                nonfinite_seen = 1;
                hs *= 0.5;
                ++n_rej;
                rejected = 1;
                continue;
            }
            const double factor = err_norm > 0.0 ? RODAS5P_SAFETY * pow(err_norm, -1.0 / (RODAS5P_EMBEDDED_ORDER + 1.0))
                                                 : RODAS5P_MAX_FACTOR;
            if (err_norm <= 1.0) {
                double grow = factor > RODAS5P_MAX_FACTOR ? RODAS5P_MAX_FACTOR
                              : factor < RODAS5P_MIN_FACTOR ? RODAS5P_MIN_FACTOR : factor;
                if (rejected && grow > 1.0) grow = 1.0;
                h_abs = hs * grow;
                break;
            }
            hs *= factor > RODAS5P_MIN_FACTOR ? factor : RODAS5P_MIN_FACTOR;
            ++n_rej;
            rejected = 1;
        }

        /* ---- accepted ---- */
        rodas5p_combine(n, 8, zero, rodas5p_H[0], K, g);
        rodas5p_combine(n, 8, zero, rodas5p_H[1], K, g + n);
        rodas5p_combine(n, 8, zero, rodas5p_H[2], K, g + 2 * (size_t)n);
        memcpy(y_old, y, (size_t)n * sizeof(double));
        memcpy(y, y_new, (size_t)n * sizeof(double));
        const double t_old = t;
        t = t_new;
        have_f0 = 0;
        ++n_acc;
        BEAMGEN_WRITE_ROWS(t, tk, row, rodas5p_dense_eval(n, (tk - t_old) / h, y_old, y, g, row))
        BEAMGEN_REPORT_PROGRESS
    }

    BEAMGEN_LOOP_END
}

/* <prefix>_rodas_integrate: the loop built for the baseline ISA and for AVX2, with n fixed where the kernel fixes it */
BEAMGEN_DEFINE_ENTRY(rodas5p_run, rodas_integrate)

#endif /* BEAMGEN_RODAS5P_H */
