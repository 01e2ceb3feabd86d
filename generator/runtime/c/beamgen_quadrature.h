/* ---- beamgen: the vector helpers of quadrature-form kernels (templates/c/kernel/quadrature.c.j2) ----
 *
 * A quadrature kernel keeps its node tables field-major (row i holds member i at every node), so that its
 * contractions are dot products and scaled sums over the nodes: long, contiguous loops. Each helper works on
 * four-lane vectors (GNU C vector extension) with a fixed order of operations, so that the baseline and the AVX2
 * build of a kernel give the same bits (no FMA in either: -ffp-contract=off and target "avx2").
 */
#ifndef BEAMGEN_QUADRATURE_H
#define BEAMGEN_QUADRATURE_H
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

#endif /* BEAMGEN_QUADRATURE_H */
