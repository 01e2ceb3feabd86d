/* ---- beamgen: the linear algebra of the compiled time loops (Radau IIA and Rodas5P share it) ----
 *
 * Return codes of both loops, error norms, real and complex LU with partial pivoting (ports of scipy's LAPACK
 * calls), the half-size Schur-complement solve for Jacobians of the form [[0, I], [A, B]], and, in the AVX2
 * build, explicit inverses of the reduced systems in rows of four-lane vectors (Gauss-Jordan with partial
 * pivoting; docs/architecture.md measures both).
 */
#ifndef BEAMGEN_SOLVE_H
#define BEAMGEN_SOLVE_H
#include <complex.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "beamgen_support.h"

#define RADAU5_OK 0
#define RADAU5_TOO_SMALL_STEP 1
#define RADAU5_NONFINITE 2
#define RADAU5_TOO_MANY_STEPS 3
#define RADAU5_SINGULAR 4
#define RADAU5_BAD_INPUT 5
#define RADAU5_NO_MEMORY 6
#define RADAU5_INTERRUPTED 7 /* the progress callback asked to stop (beamgen_loop.h) */

#define RADAU5_NEWTON_MAXITER 6
#define RADAU5_MIN_FACTOR 0.2
#define RADAU5_MAX_FACTOR 10.0
#define RADAU5_EPS 2.220446049250313080847263336181640625e-16 /* DBL_EPSILON */

BEAMGEN_INLINE int radau5_all_finite(const double *x, int m)
{
    for (int i = 0; i < m; ++i)
        if (!isfinite(x[i])) return 0;
    return 1;
}

/* RMS norm of x / scale over m entries (m a multiple of n; scale is indexed modulo n). */
BEAMGEN_INLINE double radau5_rms_scaled(const double *x, const double *scale, int m, int n)
{
    double s = 0.0;
    for (int b = 0; b < m; b += n) /* block by block (m is a multiple of n): no index modulo in the loop */
        for (int i = 0; i < n; ++i) {
            double v = x[b + i] / scale[i];
            s += v * v;
        }
    return sqrt(s / (double)m);
}

/* 1 / z without the C99 library division (__divdc3, which dominated the complex solves): Smith's scaling
   keeps it safe from overflow; the factors and right-hand sides here are finite. */
BEAMGEN_INLINE double complex radau5_cinv(double complex z)
{
    const double a = creal(z), b = cimag(z);
    if (fabs(a) >= fabs(b)) {
        const double r = b / a, d = 1.0 / (a + b * r);
        return d - I * (r * d);
    }
    const double r = a / b, d = 1.0 / (a * r + b);
    return r * d - I * d;
}

/* Dense LU with partial pivoting (row interchanges, as LAPACK dgetrf), in place, row-major a[i*n+j].
   Returns 0 on success, 1 if a pivot is exactly zero, -1 if the matrix holds a non-finite entry. */
BEAMGEN_INLINE int radau5_lu_real(int n, double *a, int *piv)
{
    if (!radau5_all_finite(a, n * n)) return -1;
    for (int k = 0; k < n; ++k) {
        int p = k;
        double amax = fabs(a[k * n + k]);
        for (int i = k + 1; i < n; ++i) {
            double v = fabs(a[i * n + k]);
            if (v > amax) { amax = v; p = i; }
        }
        piv[k] = p;
        if (amax == 0.0) return 1;
        if (p != k) {
            double *rk = a + (size_t)k * n, *rp = a + (size_t)p * n;
            for (int j = 0; j < n; ++j) { double t = rk[j]; rk[j] = rp[j]; rp[j] = t; }
        }
        const double inv = 1.0 / a[k * n + k];
        a[k * n + k] = inv; /* reciprocal pivots on the diagonal, as in the complex factors */
        for (int i = k + 1; i < n; ++i) {
            double *ri = a + (size_t)i * n;
            const double *rk = a + (size_t)k * n;
            const double l = ri[k] * inv;
            ri[k] = l;
            if (l != 0.0)
                for (int j = k + 1; j < n; ++j) ri[j] -= l * rk[j];
        }
    }
    return 0;
}

/* Solve A x = b in place with the factors of radau5_lu_real. */
BEAMGEN_INLINE void radau5_lu_solve_real(int n, const double *lu, const int *piv, double *b)
{
    for (int k = 0; k < n; ++k) {
        int p = piv[k];
        if (p != k) { double t = b[k]; b[k] = b[p]; b[p] = t; }
    }
    for (int i = 1; i < n; ++i) {
        const double *ri = lu + (size_t)i * n;
        double s = b[i];
        for (int j = 0; j < i; ++j) s -= ri[j] * b[j];
        b[i] = s;
    }
    for (int i = n - 1; i >= 0; --i) {
        const double *ri = lu + (size_t)i * n;
        double s = b[i];
        for (int j = i + 1; j < n; ++j) s -= ri[j] * b[j];
        b[i] = s * ri[i];
    }
}

/* y[j] -= l x[j] (j < m) on the real and imaginary parts. The same operations in the same order as C99's complex
   product, whose check for a NaN result (a compare and a branch per entry, and no vectors) took a fifth of a
   Radau run's samples at 20 coordinates; the entries here are finite (checked before the factorisation). C99
   lays a complex number out as two doubles (6.2.5), so the arrays are read as such. */
BEAMGEN_INLINE void radau5_caxpy_neg(int m, double complex l, const double complex *x, double complex *y)
{
    const double lr = creal(l), li = cimag(l);
    const double *xs = (const double *)x;
    double *ys = (double *)y;
    for (int j = 0; j < m; ++j) {
        const double xr = xs[2 * j], xi = xs[2 * j + 1];
        ys[2 * j] -= lr * xr - li * xi;
        ys[2 * j + 1] -= lr * xi + li * xr;
    }
}

/* x y with the operations of C99's product, without its NaN check (radau5_caxpy_neg) */
BEAMGEN_INLINE double complex radau5_cmul(double complex x, double complex y)
{
    const double xr = creal(x), xi = cimag(x), yr = creal(y), yi = cimag(y);
    return (xr * yr - xi * yi) + I * (xr * yi + xi * yr);
}

/* sum_j x[j] y[j] over j < m, subtracted from s, with the operations of C99's product (radau5_caxpy_neg) */
BEAMGEN_INLINE double complex radau5_cdot_sub(int m, double complex s, const double complex *x, const double complex *y)
{
    double sr = creal(s), si = cimag(s);
    const double *xs = (const double *)x, *ys = (const double *)y;
    for (int j = 0; j < m; ++j) {
        const double xr = xs[2 * j], xi = xs[2 * j + 1], yr = ys[2 * j], yi = ys[2 * j + 1];
        sr -= xr * yr - xi * yi;
        si -= xr * yi + xi * yr;
    }
    return sr + I * si;
}

/* |re| + |im|, the pivot measure of LAPACK zgetrf (izamax / dcabs1). */
BEAMGEN_INLINE double radau5_cabs1(double complex z) { return fabs(creal(z)) + fabs(cimag(z)); }

BEAMGEN_INLINE int radau5_lu_complex(int n, double complex *a, int *piv)
{
    for (int i = 0; i < n * n; ++i)
        if (!isfinite(creal(a[i])) || !isfinite(cimag(a[i]))) return -1;
    for (int k = 0; k < n; ++k) {
        int p = k;
        double amax = radau5_cabs1(a[k * n + k]);
        for (int i = k + 1; i < n; ++i) {
            double v = radau5_cabs1(a[i * n + k]);
            if (v > amax) { amax = v; p = i; }
        }
        piv[k] = p;
        if (amax == 0.0) return 1;
        if (p != k) {
            double complex *rk = a + (size_t)k * n, *rp = a + (size_t)p * n;
            for (int j = 0; j < n; ++j) { double complex t = rk[j]; rk[j] = rp[j]; rp[j] = t; }
        }
        const double complex inv = radau5_cinv(a[k * n + k]);
        a[k * n + k] = inv; /* the diagonal holds reciprocal pivots: the solves multiply */
        for (int i = k + 1; i < n; ++i) {
            double complex *ri = a + (size_t)i * n;
            const double complex *rk = a + (size_t)k * n;
            const double complex l = radau5_cmul(ri[k], inv);
            ri[k] = l;
            if (l != 0.0) radau5_caxpy_neg(n - k - 1, l, rk + k + 1, ri + k + 1);
        }
    }
    return 0;
}

BEAMGEN_INLINE void radau5_lu_solve_complex(int n, const double complex *lu, const int *piv, double complex *b)
{
    for (int k = 0; k < n; ++k) {
        int p = piv[k];
        if (p != k) { double complex t = b[k]; b[k] = b[p]; b[p] = t; }
    }
    for (int i = 1; i < n; ++i) {
        const double complex *ri = lu + (size_t)i * n;
        b[i] = radau5_cdot_sub(i, b[i], ri, b);
    }
    for (int i = n - 1; i >= 0; --i) {
        const double complex *ri = lu + (size_t)i * n;
        const double complex s = radau5_cdot_sub(n - i - 1, b[i], ri + i + 1, b + i + 1);
        b[i] = radau5_cmul(s, ri[i]); /* ri[i] = 1 / pivot */
    }
}

/* Second-order structure. The kernels' Jacobian is J = [[0, I], [A, B]] (y = (q, qd)), so
   (c I - J) z = r reduces to the half-size Schur complement S = c I - B - A / c:
       S z2 = r2 + A r1 / c,   z1 = (r1 + z2) / c.
   The factorisation costs 1/8 and each solve about 1/4 of the full one. A copy of A is kept with the
   factors (radau5_factors) so a later Jacobian update cannot mix with an older factorisation. Define
   RADAU5_FULL_LU to factor the full matrix instead (used to measure what the reduction buys). */
BEAMGEN_INLINE int radau5_second_order(int n, const double *J)
{
#ifdef RADAU5_FULL_LU
    (void)n; (void)J;
    return 0;
#else
    if (n % 2) return 0;
    const int m = n / 2;
    /* Bit for bit, with no branch per entry (a compare and two branches per entry took 4 % of the samples of a
       Rodas5P run, which checks every Jacobian):
       -0.0 or a NaN fails the test, and then the full matrix is factored, which is always correct. */
    const uint64_t one = 0x3FF0000000000000u; /* 1.0 */
    uint64_t bits = 0;
    for (int i = 0; i < m; ++i) {
        const double *row = J + (size_t)i * n;
        for (int j = 0; j < n; ++j) {
            uint64_t b;
            memcpy(&b, row + j, sizeof b);
            bits |= b ^ (j == m + i ? one : 0u);
        }
    }
    return bits == 0;
#endif
}

/* The factorisations for one step size: the real Newton matrix MU_REAL/h I - J and the complex one
   MU_COMPLEX/h I - J (Hairer & Wanner IV.8), reduced to m = n/2 when J has the second-order structure.
   Reduced, the AVX2 build keeps them (m <= RADAU5_VECTOR_MAX_M) as explicit inverses in four-lane vectors: each
   Newton iteration then costs a few short matrix-vector products with no chain of dependent operations,
   where triangular solves are bound by latency at these sizes. Otherwise, and in the baseline build (where
   four-lane vectors are emulated and slower than LU), LU factors with partial pivoting. */
#if defined(BEAMGEN_AVX2) && !defined(RADAU5_NO_VECTOR_SOLVE)
#define RADAU5_VECTOR_SOLVE 1
#endif
/* Largest m for the inverses (MAX_NV vectors per row). At m = 20 they made a Radau run 0.82x the time of LU
   (docs/architecture.md; `bench --loop-variants` measures it). */
#ifndef RADAU5_VECTOR_MAX_M
#define RADAU5_VECTOR_MAX_M 24
#endif
#define RADAU5_VECTOR_MAX_NV ((RADAU5_VECTOR_MAX_M + 3) / 4)
typedef struct {
    int reduced;
    double cr;         /* MU_REAL / h of the factors */
    double complex cc; /* MU_COMPLEX / h */
    /* LU path */
    double *lu_r, *A;  /* A: copy of the J block of the reduced solve's right-hand side */
    double complex *lu_c;
    int *piv_r, *piv_c;
    /* inverse path, rows of nv = ceil(m/4) vectors, zero-padded: row j of X is column j of S^-1; AT = A^T */
    beamgen_v4d *X, *AT, *Xre, *Xim, *W, *Wre, *Wim;
} radau5_factors;

#define RADAU5_EL(M, nv, i, j) ((M)[(size_t)(i) * (nv) + (size_t)(j) / 4][(j) % 4])

/* The vectors one m x m inverse takes (m = n/2 rows of nv = ceil(m/4) vectors), and whether a loop over n states
   solves by inverses (the AVX2 build, m <= RADAU5_VECTOR_MAX_M) rather than by LU. */
#define RADAU5_VECTOR_ROWS(n) ((size_t)((n) / 2) * (size_t)(((n) / 2 + 3) / 4))
#ifdef RADAU5_VECTOR_SOLVE
#define RADAU5_USE_VECTOR_SOLVE(avx2_build, n) ((avx2_build) && (n) / 2 <= RADAU5_VECTOR_MAX_M)
#else
#define RADAU5_USE_VECTOR_SOLVE(avx2_build, n) 0
#endif

/* The factors of a loop over n states, in its work block: the real LU in lu_r (nn doubles; with the reduction the
   factors use m*m = nn/4 of it, and A's copy goes behind), the complex LU and pivots where the loop has them, the
   inverses' vectors (n_inv of them, in vectors) in the AVX2 build. `complex_too`: X, AT, Xre, Xim, W, Wre, Wim;
   else X, AT, W only. */
BEAMGEN_INLINE void radau5_factors_init(radau5_factors *F, size_t nn, double *lu_r, double complex *lu_c,
                                        int *piv_r, int *piv_c, beamgen_v4d *vectors, size_t n_inv, size_t mv,
                                        int complex_too)
{
    F->reduced = 0;
    F->cr = 0.0;
    F->cc = 0.0;
    F->lu_r = lu_r;
    F->A = lu_r + nn / 4;
    F->lu_c = lu_c;
    F->piv_r = piv_r;
    F->piv_c = piv_c;
    F->X = F->AT = F->Xre = F->Xim = F->W = F->Wre = F->Wim = NULL;
    if (n_inv) {
        F->X = vectors;
        F->AT = vectors + mv;
        if (complex_too) {
            F->Xre = vectors + 2 * mv; F->Xim = vectors + 3 * mv;
            F->W = vectors + 4 * mv; F->Wre = vectors + 5 * mv; F->Wim = vectors + 6 * mv;
        } else {
            F->W = vectors + 2 * mv;
        }
    }
}

#ifdef RADAU5_VECTOR_SOLVE
/* Rows i = 4v..4v+3 of column j of A and of B (J = [[0, I], [A, B]]), zero past m, gathered in registers:
   the set-up of the inverses stores whole vectors. Built from scalar stores, every vector that Gauss-Jordan
   then loaded waited for four stores to drain (store-to-load forwarding fails across them): 5 % of a Rodas5P
   run. */
BEAMGEN_INLINE void radau5_gather_ab(int n, int m, const double *J, int j, int v, beamgen_v4d *a, beamgen_v4d *b)
{
    double av[4], bv[4];
    for (int l = 0; l < 4; ++l) {
        const int i = 4 * v + l;
        av[l] = i < m ? J[(size_t)(m + i) * n + j] : 0.0;
        bv[l] = i < m ? J[(size_t)(m + i) * n + m + j] : 0.0;
    }
    *a = (beamgen_v4d){av[0], av[1], av[2], av[3]};
    *b = (beamgen_v4d){bv[0], bv[1], bv[2], bv[3]};
}

/* *out = x in lane l, +0.0 in the others (through a pointer: a vector return value would need AVX in the
   baseline build too) */
BEAMGEN_INLINE void radau5_lane(int l, double x, beamgen_v4d *out)
{
    *out = (beamgen_v4d){l == 0 ? x : 0.0, l == 1 ? x : 0.0, l == 2 ? x : 0.0, l == 3 ? x : 0.0};
}

/* Gauss-Jordan with partial pivoting: X <- W^-1 (X starts as I; W is destroyed). 1: singular. */
BEAMGEN_INLINE int radau5_gauss_jordan_real(int m, int nv, beamgen_v4d *W, beamgen_v4d *X)
{
    for (int k = 0; k < m; ++k) {
        int p = k;
        double amax = fabs(RADAU5_EL(W, nv, k, k));
        for (int i = k + 1; i < m; ++i) {
            const double v = fabs(RADAU5_EL(W, nv, i, k));
            if (v > amax) { amax = v; p = i; }
        }
        if (amax == 0.0) return 1;
        beamgen_v4d *wk = W + (size_t)k * nv, *xk = X + (size_t)k * nv;
        if (p != k) {
            beamgen_v4d *wp = W + (size_t)p * nv, *xp = X + (size_t)p * nv;
            for (int v = 0; v < nv; ++v) {
                const beamgen_v4d tw = wk[v], tx = xk[v];
                wk[v] = wp[v]; wp[v] = tw;
                xk[v] = xp[v]; xp[v] = tx;
            }
        }
        const double inv = 1.0 / RADAU5_EL(W, nv, k, k);
        const int v0 = k / 4; /* columns left of k are finished in W: skip their vectors */
        for (int v = v0; v < nv; ++v) wk[v] *= inv;
        for (int v = 0; v < nv; ++v) xk[v] *= inv;
        for (int i = 0; i < m; ++i) {
            const double f = RADAU5_EL(W, nv, i, k);
            if (i == k || f == 0.0) continue;
            beamgen_v4d *wi = W + (size_t)i * nv, *xi = X + (size_t)i * nv;
            for (int v = v0; v < nv; ++v) wi[v] -= f * wk[v];
            for (int v = 0; v < nv; ++v) xi[v] -= f * xk[v];
        }
    }
    return 0;
}

/* The same for a complex matrix held as real and imaginary planes. */
BEAMGEN_INLINE int radau5_gauss_jordan_complex(int m, int nv, beamgen_v4d *Wr, beamgen_v4d *Wi,
                                               beamgen_v4d *Xr, beamgen_v4d *Xi)
{
    for (int k = 0; k < m; ++k) {
        int p = k;
        double amax = fabs(RADAU5_EL(Wr, nv, k, k)) + fabs(RADAU5_EL(Wi, nv, k, k));
        for (int i = k + 1; i < m; ++i) {
            const double v = fabs(RADAU5_EL(Wr, nv, i, k)) + fabs(RADAU5_EL(Wi, nv, i, k));
            if (v > amax) { amax = v; p = i; }
        }
        if (amax == 0.0) return 1;
        const size_t rk = (size_t)k * nv;
        if (p != k) {
            const size_t rp = (size_t)p * nv;
            for (int v = 0; v < nv; ++v) {
                beamgen_v4d t;
                t = Wr[rk + v]; Wr[rk + v] = Wr[rp + v]; Wr[rp + v] = t;
                t = Wi[rk + v]; Wi[rk + v] = Wi[rp + v]; Wi[rp + v] = t;
                t = Xr[rk + v]; Xr[rk + v] = Xr[rp + v]; Xr[rp + v] = t;
                t = Xi[rk + v]; Xi[rk + v] = Xi[rp + v]; Xi[rp + v] = t;
            }
        }
        const double complex inv = radau5_cinv(RADAU5_EL(Wr, nv, k, k) + I * RADAU5_EL(Wi, nv, k, k));
        const double ir = creal(inv), ii = cimag(inv);
        const int v0 = k / 4; /* columns left of k are finished in W: skip their vectors */
        for (int v = v0; v < nv; ++v) {
            const beamgen_v4d wr = Wr[rk + v], wi = Wi[rk + v];
            Wr[rk + v] = wr * ir - wi * ii; Wi[rk + v] = wr * ii + wi * ir;
        }
        for (int v = 0; v < nv; ++v) {
            const beamgen_v4d xr = Xr[rk + v], xi = Xi[rk + v];
            Xr[rk + v] = xr * ir - xi * ii; Xi[rk + v] = xr * ii + xi * ir;
        }
        for (int i = 0; i < m; ++i) {
            const double fr = RADAU5_EL(Wr, nv, i, k), fi = RADAU5_EL(Wi, nv, i, k);
            if (i == k || (fr == 0.0 && fi == 0.0)) continue;
            const size_t ri = (size_t)i * nv;
            for (int v = v0; v < nv; ++v) {
                const beamgen_v4d wr = Wr[rk + v], wi = Wi[rk + v];
                Wr[ri + v] -= fr * wr - fi * wi;
                Wi[ri + v] -= fr * wi + fi * wr;
            }
            for (int v = 0; v < nv; ++v) {
                const beamgen_v4d xr = Xr[rk + v], xi = Xi[rk + v];
                Xr[ri + v] -= fr * xr - fi * xi;
                Xi[ri + v] -= fr * xi + fi * xr;
            }
        }
    }
    return 0;
}
#endif

/* Factor MU_REAL/h I - J (F->cr). Reduced: the Schur complement S = c I - B - A/c, with A kept beside it.
   0 ok, 1 singular, -1 non-finite entries. */
BEAMGEN_INLINE int radau5_factor_real(int n, const double *J, radau5_factors *F, int vector)
{
    (void)vector; /* 1: the inverse path (AVX2 build) */
    const double c = F->cr;
    if (!F->reduced) {
        for (size_t ij = 0; ij < (size_t)n * n; ++ij) F->lu_r[ij] = -J[ij];
        for (int i = 0; i < n; ++i) F->lu_r[(size_t)i * n + i] += c;
        return radau5_lu_real(n, F->lu_r, F->piv_r);
    }
    const int m = n / 2;
#ifdef RADAU5_VECTOR_SOLVE
    if (vector) {
        const int nv = (m + 3) / 4;
        const beamgen_v4d zero = {0.0, 0.0, 0.0, 0.0};
        beamgen_v4d nonfinite = zero; /* becomes NaN if any entry is Inf or NaN */
        for (int j = 0; j < m; ++j) /* W = S^T, so X = (S^T)^-1 has the columns of S^-1 as rows */
            for (int v = 0; v < nv; ++v) {
                const size_t k = (size_t)j * nv + v;
                beamgen_v4d a, b, d = zero, e = zero; /* d: c on the diagonal; e: I */
                radau5_gather_ab(n, m, J, j, v, &a, &b);
                if (v == j / 4) { radau5_lane(j % 4, c, &d); radau5_lane(j % 4, 1.0, &e); }
                const beamgen_v4d s = -b - a / c + d;
                nonfinite += s * 0.0;
                F->AT[k] = a;
                F->W[k] = s;
                F->X[k] = e;
            }
        if (nonfinite[0] + nonfinite[1] + nonfinite[2] + nonfinite[3] != 0.0) return -1;
        return radau5_gauss_jordan_real(m, nv, F->W, F->X);
    }
#endif
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) {
            const double a = J[(size_t)(m + i) * n + j];
            F->A[(size_t)i * m + j] = a;
            F->lu_r[(size_t)i * m + j] = -J[(size_t)(m + i) * n + m + j] - a / c + (i == j ? c : 0.0);
        }
    return radau5_lu_real(m, F->lu_r, F->piv_r);
}

/* Factor MU_COMPLEX/h I - J (F->cc); reduced, it uses the A that radau5_factor_real stored. */
BEAMGEN_INLINE int radau5_factor_complex(int n, const double *J, radau5_factors *F, int vector)
{
    (void)vector; /* 1: the inverse path (AVX2 build) */
    const double complex c = F->cc;
    if (!F->reduced) {
        for (size_t ij = 0; ij < (size_t)n * n; ++ij) F->lu_c[ij] = -J[ij];
        for (int i = 0; i < n; ++i) F->lu_c[(size_t)i * n + i] += c;
        return radau5_lu_complex(n, F->lu_c, F->piv_c);
    }
    const int m = n / 2;
    const double complex cinv = radau5_cinv(c);
#ifdef RADAU5_VECTOR_SOLVE
    if (vector) {
        const int nv = (m + 3) / 4;
        const beamgen_v4d zero = {0.0, 0.0, 0.0, 0.0};
        const double kr = creal(cinv), ki = cimag(cinv);
        beamgen_v4d nonfinite = zero; /* becomes NaN if any entry is Inf or NaN */
        for (int j = 0; j < m; ++j) /* W = S^T, as in radau5_factor_real */
            for (int v = 0; v < nv; ++v) {
                const size_t k = (size_t)j * nv + v;
                beamgen_v4d a, b, dr = zero, di = zero, e = zero; /* c on the diagonal; e: I */
                radau5_gather_ab(n, m, J, j, v, &a, &b);
                if (v == j / 4) {
                    radau5_lane(j % 4, creal(c), &dr);
                    radau5_lane(j % 4, cimag(c), &di);
                    radau5_lane(j % 4, 1.0, &e);
                }
                const beamgen_v4d sr = -b - a * kr + dr;
                const beamgen_v4d si = -(a * ki) + di;
                nonfinite += (sr + si) * 0.0;
                F->Wre[k] = sr;
                F->Wim[k] = si;
                F->Xre[k] = e;
                F->Xim[k] = zero;
            }
        if (nonfinite[0] + nonfinite[1] + nonfinite[2] + nonfinite[3] != 0.0) return -1;
        return radau5_gauss_jordan_complex(m, nv, F->Wre, F->Wim, F->Xre, F->Xim);
    }
#endif
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j)
            F->lu_c[(size_t)i * m + j] = -J[(size_t)(m + i) * n + m + j] - J[(size_t)(m + i) * n + j] * cinv
                                         + (i == j ? c : 0.0);
    return radau5_lu_complex(m, F->lu_c, F->piv_c);
}

/* Solve (MU_REAL/h I - J) x = b in place. Reduced (y = (q, qd), J = [[0, I], [A, B]]):
       S z2 = b2 + A b1 / c,   z1 = (b1 + z2) / c. */
BEAMGEN_INLINE void radau5_solve_real(int n, const radau5_factors *F, double *b, int vector)
{
    (void)vector; /* 1: the inverse path (AVX2 build) */
    if (!F->reduced) { radau5_lu_solve_real(n, F->lu_r, F->piv_r, b); return; }
    const int m = n / 2;
    const double cinv = 1.0 / F->cr;
#ifdef RADAU5_VECTOR_SOLVE
    if (vector) {
        /* The sums are arrays of nv vectors: with n fixed at compile time (BEAMGEN_FIXED_STATES) the loops over v
           unroll and the sums stay in registers; accumulated through memory, they were bound by store-to-load
           latency. The order of the sums is that of j. */
        const int nv = (m + 3) / 4;
        const beamgen_v4d zero = {0.0, 0.0, 0.0, 0.0};
        beamgen_v4d r[RADAU5_VECTOR_MAX_NV], z[RADAU5_VECTOR_MAX_NV];
        for (int v = 0; v < nv; ++v) r[v] = z[v] = zero;
        for (int j = 0; j < m; ++j) { /* r = A b1 */
            const double bj = b[j];
            const beamgen_v4d *col = F->AT + (size_t)j * nv;
            for (int v = 0; v < nv; ++v) r[v] += col[v] * bj;
        }
        for (int i = 0; i < m; ++i) RADAU5_EL(r, nv, 0, i) = b[m + i] + RADAU5_EL(r, nv, 0, i) * cinv;
        for (int j = 0; j < m; ++j) { /* z = S^-1 r */
            const double rj = RADAU5_EL(r, nv, 0, j);
            const beamgen_v4d *col = F->X + (size_t)j * nv;
            for (int v = 0; v < nv; ++v) z[v] += col[v] * rj;
        }
        for (int i = 0; i < m; ++i) {
            const double zi = RADAU5_EL(z, nv, 0, i);
            b[m + i] = zi;
            b[i] = (b[i] + zi) * cinv;
        }
        return;
    }
#endif
    for (int i = 0; i < m; ++i) {
        double s = 0.0;
        for (int j = 0; j < m; ++j) s += F->A[(size_t)i * m + j] * b[j];
        b[m + i] += s * cinv;
    }
    radau5_lu_solve_real(m, F->lu_r, F->piv_r, b + m);
    for (int i = 0; i < m; ++i) b[i] = (b[i] + b[m + i]) * cinv;
}

/* Solve (MU_COMPLEX/h I - J) x = b in place (reduced as radau5_solve_real). */
BEAMGEN_INLINE void radau5_solve_complex(int n, const radau5_factors *F, double complex *b, int vector)
{
    (void)vector; /* 1: the inverse path (AVX2 build) */
    if (!F->reduced) { radau5_lu_solve_complex(n, F->lu_c, F->piv_c, b); return; }
    const int m = n / 2;
    const double complex cinv = radau5_cinv(F->cc);
#ifdef RADAU5_VECTOR_SOLVE
    if (vector) {
        const int nv = (m + 3) / 4;
        const double cr = creal(cinv), ci = cimag(cinv);
        const beamgen_v4d zero = {0.0, 0.0, 0.0, 0.0}; /* sums in registers, as radau5_solve_real */
        beamgen_v4d tr[RADAU5_VECTOR_MAX_NV], ti[RADAU5_VECTOR_MAX_NV], zr[RADAU5_VECTOR_MAX_NV], zi[RADAU5_VECTOR_MAX_NV];
        for (int v = 0; v < nv; ++v) tr[v] = ti[v] = zr[v] = zi[v] = zero;
        for (int j = 0; j < m; ++j) { /* t = A b1 */
            const double br = creal(b[j]), bi = cimag(b[j]);
            const beamgen_v4d *col = F->AT + (size_t)j * nv;
            for (int v = 0; v < nv; ++v) { tr[v] += col[v] * br; ti[v] += col[v] * bi; }
        }
        for (int i = 0; i < m; ++i) { /* r = b2 + t / c, into t */
            const double a = RADAU5_EL(tr, nv, 0, i), e = RADAU5_EL(ti, nv, 0, i);
            RADAU5_EL(tr, nv, 0, i) = creal(b[m + i]) + (a * cr - e * ci);
            RADAU5_EL(ti, nv, 0, i) = cimag(b[m + i]) + (a * ci + e * cr);
        }
        for (int j = 0; j < m; ++j) { /* z = S^-1 r */
            const double rr = RADAU5_EL(tr, nv, 0, j), ri = RADAU5_EL(ti, nv, 0, j);
            const beamgen_v4d *cr_ = F->Xre + (size_t)j * nv, *ci_ = F->Xim + (size_t)j * nv;
            for (int v = 0; v < nv; ++v) {
                zr[v] += cr_[v] * rr - ci_[v] * ri;
                zi[v] += cr_[v] * ri + ci_[v] * rr;
            }
        }
        for (int i = 0; i < m; ++i) {
            const double complex z2 = RADAU5_EL(zr, nv, 0, i) + I * RADAU5_EL(zi, nv, 0, i);
            b[m + i] = z2;
            b[i] = radau5_cmul(b[i] + z2, cinv);
        }
        return;
    }
#endif
    for (int i = 0; i < m; ++i) {
        double complex s = 0.0;
        for (int j = 0; j < m; ++j) s += F->A[(size_t)i * m + j] * b[j];
        b[m + i] += radau5_cmul(s, cinv);
    }
    radau5_lu_solve_complex(m, F->lu_c, F->piv_c, b + m);
    for (int i = 0; i < m; ++i) b[i] = radau5_cmul(b[i] + b[m + i], cinv);
}

#endif /* BEAMGEN_SOLVE_H */
