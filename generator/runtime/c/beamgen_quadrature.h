/* ---- beamgen: the vector helpers of quadrature-form kernels (templates/c/kernel/quadrature.c.j2) ----
 *
 * A quadrature kernel keeps its node tables field-major (row i holds member i at every node), so that its
 * contractions are dot products and scaled sums over the nodes: long, contiguous loops. Each helper works on
 * four-lane vectors (GNU C vector extension) with a fixed order of operations, so that the baseline and the AVX2
 * build of a kernel give the same bits (no FMA in either: -ffp-contract=off and target "avx2").
 */
#ifndef BEAMGEN_QUADRATURE_H
#define BEAMGEN_QUADRATURE_H
#include <stddef.h>
#include <string.h>
#include "beamgen_support.h"

/* sum_g x[g] y[g], in four lanes (lane l sums g = l mod 4), then (l0 + l1) + (l2 + l3), then the tail */
BEAMGEN_INLINE double beamgen_dot(const double *restrict x, const double *restrict y, int n)
{
    int g = 0;
    double r = 0.0;
#ifdef BEAMGEN_HAVE_V4D
    beamgen_v4d s = {0.0, 0.0, 0.0, 0.0};
    for (; g + 4 <= n; g += 4) {
        beamgen_v4d a, b;
        memcpy(&a, x + g, sizeof a);
        memcpy(&b, y + g, sizeof b);
        s += a * b;
    }
    r = (s[0] + s[1]) + (s[2] + s[3]);
#endif
    for (; g < n; ++g) r += x[g] * y[g];
    return r;
}

/* y[g] += a x[g] */
BEAMGEN_INLINE void beamgen_axpy(double a, const double *restrict x, double *restrict y, int n)
{
    int g = 0;
#ifdef BEAMGEN_HAVE_V4D
    const beamgen_v4d av = {a, a, a, a};
    for (; g + 4 <= n; g += 4) {
        beamgen_v4d xv, yv;
        memcpy(&xv, x + g, sizeof xv);
        memcpy(&yv, y + g, sizeof yv);
        yv += av * xv;
        memcpy(y + g, &yv, sizeof yv);
    }
#endif
    for (; g < n; ++g) y[g] += a * x[g];
}

/* z[g] = x[g] y[g] */
BEAMGEN_INLINE void beamgen_mul(const double *restrict x, const double *restrict y, double *restrict z, int n)
{
    int g = 0;
#ifdef BEAMGEN_HAVE_V4D
    for (; g + 4 <= n; g += 4) {
        beamgen_v4d xv, yv;
        memcpy(&xv, x + g, sizeof xv);
        memcpy(&yv, y + g, sizeof yv);
        xv *= yv;
        memcpy(z + g, &xv, sizeof xv);
    }
#endif
    for (; g < n; ++g) z[g] = x[g] * y[g];
}

/* v = the four doubles at p; the sum of v's lanes as beamgen_dot adds them (macros: a vector-valued inline function
   would change the ABI of the baseline build) */
#define BEAMGEN_LOAD(v, p) memcpy(&(v), (p), sizeof(v))
#define BEAMGEN_LANES(s) (((s)[0] + (s)[1]) + ((s)[2] + (s)[3]))

/* r[a rs + b] = beamgen_dot(x + a n, y + b n, n) for a < 4, b < 2 (the same sums: lane l sums g = l mod 4, then
   (l0 + l1) + (l2 + l3), then the tail), eight at once, so that the loads are shared and the additions interleave */
BEAMGEN_INLINE void beamgen_dots_4x2(const double *restrict x, const double *restrict y, int n, double *restrict r, int rs)
{
    const double *x0 = x, *x1 = x + n, *x2 = x + 2 * n, *x3 = x + 3 * n, *y0 = y, *y1 = y + n;
    double t00 = 0.0, t01 = 0.0, t10 = 0.0, t11 = 0.0, t20 = 0.0, t21 = 0.0, t30 = 0.0, t31 = 0.0;
    int g = 0;
#ifdef BEAMGEN_HAVE_V4D
    beamgen_v4d s00 = {0.0, 0.0, 0.0, 0.0}, s01 = s00, s10 = s00, s11 = s00, s20 = s00, s21 = s00, s30 = s00, s31 = s00;
    for (; g + 4 <= n; g += 4) {
        beamgen_v4d a, b0, b1;
        BEAMGEN_LOAD(b0, y0 + g); BEAMGEN_LOAD(b1, y1 + g);
        BEAMGEN_LOAD(a, x0 + g);
        s00 += a * b0; s01 += a * b1;
        BEAMGEN_LOAD(a, x1 + g);
        s10 += a * b0; s11 += a * b1;
        BEAMGEN_LOAD(a, x2 + g);
        s20 += a * b0; s21 += a * b1;
        BEAMGEN_LOAD(a, x3 + g);
        s30 += a * b0; s31 += a * b1;
    }
    t00 = BEAMGEN_LANES(s00); t01 = BEAMGEN_LANES(s01); t10 = BEAMGEN_LANES(s10); t11 = BEAMGEN_LANES(s11);
    t20 = BEAMGEN_LANES(s20); t21 = BEAMGEN_LANES(s21); t30 = BEAMGEN_LANES(s30); t31 = BEAMGEN_LANES(s31);
#endif
    for (; g < n; ++g) {
        t00 += x0[g] * y0[g]; t01 += x0[g] * y1[g]; t10 += x1[g] * y0[g]; t11 += x1[g] * y1[g];
        t20 += x2[g] * y0[g]; t21 += x2[g] * y1[g]; t30 += x3[g] * y0[g]; t31 += x3[g] * y1[g];
    }
    r[0] = t00; r[1] = t01; r[rs] = t10; r[rs + 1] = t11; r[2 * rs] = t20; r[2 * rs + 1] = t21; r[3 * rs] = t30;
    r[3 * rs + 1] = t31;
}

/* r[a rs] = beamgen_dot(x + a n, y, n) for a < 4 */
BEAMGEN_INLINE void beamgen_dots_4x1(const double *restrict x, const double *restrict y, int n, double *restrict r, int rs)
{
    const double *x0 = x, *x1 = x + n, *x2 = x + 2 * n, *x3 = x + 3 * n;
    double t0 = 0.0, t1 = 0.0, t2 = 0.0, t3 = 0.0;
    int g = 0;
#ifdef BEAMGEN_HAVE_V4D
    beamgen_v4d s0 = {0.0, 0.0, 0.0, 0.0}, s1 = s0, s2 = s0, s3 = s0;
    for (; g + 4 <= n; g += 4) {
        beamgen_v4d b, a0, a1, a2, a3;
        BEAMGEN_LOAD(b, y + g); BEAMGEN_LOAD(a0, x0 + g); BEAMGEN_LOAD(a1, x1 + g); BEAMGEN_LOAD(a2, x2 + g);
        BEAMGEN_LOAD(a3, x3 + g);
        s0 += a0 * b; s1 += a1 * b; s2 += a2 * b; s3 += a3 * b;
    }
    t0 = BEAMGEN_LANES(s0); t1 = BEAMGEN_LANES(s1); t2 = BEAMGEN_LANES(s2); t3 = BEAMGEN_LANES(s3);
#endif
    for (; g < n; ++g) { t0 += x0[g] * y[g]; t1 += x1[g] * y[g]; t2 += x2[g] * y[g]; t3 += x3[g] * y[g]; }
    r[0] = t0; r[rs] = t1; r[2 * rs] = t2; r[3 * rs] = t3;
}

/* R[i nb + k] = beamgen_dot(A + i n, B + k n, n) for i < m, k < nb, by tiles of four rows (beamgen_dots_4x2); with
   upper, only k >= i is needed (the tiles wholly below the diagonal are skipped) */
BEAMGEN_INLINE void beamgen_dots(const double *restrict A, int m, const double *restrict B, int nb, int n, int upper,
                                 double *restrict R)
{
    int i = 0;
    for (; i + 4 <= m; i += 4) {
        int k = upper ? i : 0;
        for (; k + 2 <= nb; k += 2) beamgen_dots_4x2(A + i * n, B + k * n, n, R + i * nb + k, nb);
        for (; k < nb; ++k) beamgen_dots_4x1(A + i * n, B + k * n, n, R + i * nb + k, nb);
    }
    for (; i < m; ++i)
        for (int k = upper ? i : 0; k < nb; ++k) R[(size_t)i * nb + k] = beamgen_dot(A + (size_t)i * n, B + (size_t)k * n, n);
}

/* C[i ldc + k] (sub ? -= : =) sum_j A[i ai + j aj] B[j ldb + k] for i < m, k < nc, j < K, summed in the order of j
   as the plain loop would, four rows by eight columns at once; the terms whose four A are all zero are skipped
   (adding them would change nothing): a block-diagonal A costs its blocks only */
BEAMGEN_INLINE void beamgen_gemm(int m, int nc, int K, const double *restrict A, int ai, int aj,
                                 const double *restrict B, int ldb, double *restrict C, int ldc, int sub)
{
    int i = 0;
    for (; i + 4 <= m; i += 4) {
        const double *a0 = A + i * ai, *a1 = a0 + ai, *a2 = a1 + ai, *a3 = a2 + ai;
        int js[K > 0 ? K : 1], nj = 0;
        for (int j = 0; j < K; ++j)
            if (a0[j * aj] != 0.0 || a1[j * aj] != 0.0 || a2[j * aj] != 0.0 || a3[j * aj] != 0.0) js[nj++] = j;
        double *c0 = C + i * ldc, *c1 = c0 + ldc, *c2 = c1 + ldc, *c3 = c2 + ldc;
        int k = 0;
#ifdef BEAMGEN_HAVE_V4D
        for (; k + 8 <= nc; k += 8) {
            beamgen_v4d s00, s01, s10, s11, s20, s21, s30, s31;
            if (sub) {
                BEAMGEN_LOAD(s00, c0 + k); BEAMGEN_LOAD(s01, c0 + k + 4); BEAMGEN_LOAD(s10, c1 + k);
                BEAMGEN_LOAD(s11, c1 + k + 4); BEAMGEN_LOAD(s20, c2 + k); BEAMGEN_LOAD(s21, c2 + k + 4);
                BEAMGEN_LOAD(s30, c3 + k); BEAMGEN_LOAD(s31, c3 + k + 4);
            } else {
                s00 = (beamgen_v4d){0.0, 0.0, 0.0, 0.0};
                s01 = s00; s10 = s00; s11 = s00; s20 = s00; s21 = s00; s30 = s00; s31 = s00;
            }
            for (int q = 0; q < nj; ++q) {
                const int j = js[q];
                beamgen_v4d b0, b1;
                BEAMGEN_LOAD(b0, B + j * ldb + k); BEAMGEN_LOAD(b1, B + j * ldb + k + 4);
                const double x0 = a0[j * aj], x1 = a1[j * aj], x2 = a2[j * aj], x3 = a3[j * aj];
                const beamgen_v4d v0 = {x0, x0, x0, x0}, v1 = {x1, x1, x1, x1}, v2 = {x2, x2, x2, x2}, v3 = {x3, x3, x3, x3};
                if (sub) {
                    s00 -= v0 * b0; s01 -= v0 * b1; s10 -= v1 * b0; s11 -= v1 * b1;
                    s20 -= v2 * b0; s21 -= v2 * b1; s30 -= v3 * b0; s31 -= v3 * b1;
                } else {
                    s00 += v0 * b0; s01 += v0 * b1; s10 += v1 * b0; s11 += v1 * b1;
                    s20 += v2 * b0; s21 += v2 * b1; s30 += v3 * b0; s31 += v3 * b1;
                }
            }
            memcpy(c0 + k, &s00, sizeof s00); memcpy(c0 + k + 4, &s01, sizeof s01);
            memcpy(c1 + k, &s10, sizeof s10); memcpy(c1 + k + 4, &s11, sizeof s11);
            memcpy(c2 + k, &s20, sizeof s20); memcpy(c2 + k + 4, &s21, sizeof s21);
            memcpy(c3 + k, &s30, sizeof s30); memcpy(c3 + k + 4, &s31, sizeof s31);
        }
#endif
        for (; k < nc; ++k) {
            double s0 = sub ? c0[k] : 0.0, s1 = sub ? c1[k] : 0.0, s2 = sub ? c2[k] : 0.0, s3 = sub ? c3[k] : 0.0;
            for (int q = 0; q < nj; ++q) {
                const int j = js[q];
                const double b = B[j * ldb + k];
                if (sub) { s0 -= a0[j * aj] * b; s1 -= a1[j * aj] * b; s2 -= a2[j * aj] * b; s3 -= a3[j * aj] * b; }
                else { s0 += a0[j * aj] * b; s1 += a1[j * aj] * b; s2 += a2[j * aj] * b; s3 += a3[j * aj] * b; }
            }
            c0[k] = s0; c1[k] = s1; c2[k] = s2; c3[k] = s3;
        }
    }
    for (; i < m; ++i) {
        const double *a = A + (ptrdiff_t)i * ai;
        double *c = C + (ptrdiff_t)i * ldc;
        for (int k = 0; k < nc; ++k) {
            double s = sub ? c[k] : 0.0;
            for (int j = 0; j < K; ++j) {
                const double x = a[(ptrdiff_t)j * aj];
                if (x == 0.0) continue;
                if (sub) s -= x * B[(ptrdiff_t)j * ldb + k];
                else s += x * B[(ptrdiff_t)j * ldb + k];
            }
            c[k] = s;
        }
    }
}

/* x[g] = sum_i q[i] D[i n + g] for g < n, summed in the order of i (as beamgen_axpy into zeros would), sixteen
   nodes at once */
BEAMGEN_INLINE void beamgen_combine(const double *restrict q, int m, const double *restrict D, int n, double *restrict x)
{
    int g = 0;
#ifdef BEAMGEN_HAVE_V4D
    for (; g + 16 <= n; g += 16) {
        beamgen_v4d s0 = {0.0, 0.0, 0.0, 0.0}, s1 = s0, s2 = s0, s3 = s0;
        for (int i = 0; i < m; ++i) {
            const beamgen_v4d a = {q[i], q[i], q[i], q[i]};
            const double *d = D + i * n + g;
            beamgen_v4d d0, d1, d2, d3;
            BEAMGEN_LOAD(d0, d); BEAMGEN_LOAD(d1, d + 4); BEAMGEN_LOAD(d2, d + 8); BEAMGEN_LOAD(d3, d + 12);
            s0 += a * d0; s1 += a * d1; s2 += a * d2; s3 += a * d3;
        }
        memcpy(x + g, &s0, sizeof s0); memcpy(x + g + 4, &s1, sizeof s1);
        memcpy(x + g + 8, &s2, sizeof s2); memcpy(x + g + 12, &s3, sizeof s3);
    }
    for (; g + 4 <= n; g += 4) {
        beamgen_v4d s = {0.0, 0.0, 0.0, 0.0};
        for (int i = 0; i < m; ++i) {
            const beamgen_v4d a = {q[i], q[i], q[i], q[i]};
            beamgen_v4d d;
            BEAMGEN_LOAD(d, D + i * n + g);
            s += a * d;
        }
        memcpy(x + g, &s, sizeof s);
    }
#endif
    for (; g < n; ++g) {
        double s = 0.0;
        for (int i = 0; i < m; ++i) s += q[i] * D[i * n + g];
        x[g] = s;
    }
}

#endif /* BEAMGEN_QUADRATURE_H */
