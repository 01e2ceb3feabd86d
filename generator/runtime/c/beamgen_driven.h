/* ---- beamgen: a driven hub's kernel, assembled from a prescribed-motion kernel and the hub row ----
 *
 * A driven kernel's source (templates/c/kernel/driven.c.j2) holds a prescribed-motion kernel (its base: the
 * functions BGD_BASE(rhs), BGD_BASE(jac), BGD_BASE(out), BGD_BASE(energy) of the method and counts) and the hub
 * row's terms derived from the same kinetic energy (generator/symbolic/hub.py): bgd_hub_rhs gives [J, r, h_1..h_n],
 * bgd_hub_jac their partials and the beam rows' input sensitivities. This header defines the kernel's four
 * functions over the driven state
 *
 *     yd = (q_1..q_n, theta, qdot_1..qdot_n, omega)      (positions, then rates: the loops' [[0, I], [A, B]])
 *
 * and the inputs of a driven motion program (beamgen_motion.h, BEAMGEN_DRIVEN): ud = [drive channel, its rate,
 * X', Y', X'' - gx, Y'' - gy, Z', Z'' - gz]. The drive channel is the integral of the torque profile (so ud[1] is
 * the torque) or, for the PD controller, the reference angle (ud[0]) and rate (ud[1]).
 *
 * The beam's rows keep their constant M^-1: qddot = a + b omega_dot, a the base's M^-1 f at omega_dot = 0 and
 * b = -M^-1 h; the hub row (J_h + J) omega_dot + h . qddot + r = tau - c omega then gives
 *     omega_dot = (tau - c omega - r - h . a) / (J_h + J - h^T M^-1 h)
 * (docs/physics.md §12). The Jacobian is the exact derivative of that, from the base's Jacobian, the hub terms'
 * partials and M^-1 (a block of the parameters).
 *
 * Parameters: the base's array (BGD_BASE_PAR entries), the hub terms' (from BGD_HUB_PAR), M^-1 (n x n, from
 * BGD_MINV), then the drive's scalars (from BGD_DRIVE): J_h, c, r, kp, kd, max_torque (0: none), controller
 * (0: a torque profile, 1: PD).
 */
#ifndef BEAMGEN_DRIVEN_H
#define BEAMGEN_DRIVEN_H
#include <math.h>
#include <string.h>

#define BGD_N2 (2 * BGD_N)
#define BGD_JH 0
#define BGD_DAMPING 1
#define BGD_RADIUS 2
#define BGD_KP 3
#define BGD_KD 4
#define BGD_MAX_TORQUE 5
#define BGD_CONTROLLER 6
/* the hub terms' Jacobian block (bgd_hub_jac): offsets of its parts */
#define BGD_J_GOMEGA 0
#define BGD_J_GTHETA (BGD_N)
#define BGD_J_DJ (2 * BGD_N)
#define BGD_J_DRQ (3 * BGD_N)
#define BGD_J_DRQD (4 * BGD_N)
#define BGD_J_DROMEGA (5 * BGD_N)
#define BGD_J_DRTHETA (5 * BGD_N + 1)
#define BGD_J_DH (5 * BGD_N + 2)
#define BGD_J_SIZE (5 * BGD_N + 2 + BGD_N * BGD_N)

/* The base kernel's state and inputs at a driven state, and the hub terms' inputs d = [omega, w1, w2, w3, a1, a2,
   a3, r]: the base's velocity and acceleration turned into frame A by theta, the hub radius's r omega a2 added
   to v2, and omega_dot = 0 (its terms are b omega_dot) */
typedef struct {
    double y[BGD_N2];
    double u[8];
    double d[8];
} bgd_point;

BEAMGEN_INLINE void bgd_point_at(const double *restrict yd, const double *restrict ud, const double *restrict par,
                                 bgd_point *restrict p)
{
    for (int k = 0; k < BGD_N; ++k) {
        p->y[k] = yd[k];
        p->y[BGD_N + k] = yd[BGD_N + 1 + k];
    }
    const double theta = yd[BGD_N], omega = yd[BGD_N2 + 1], r = par[BGD_DRIVE + BGD_RADIUS];
    double w1 = 0.0, w2 = 0.0, a1 = 0.0, a2 = 0.0;
    if (ud[2] != 0.0 || ud[3] != 0.0 || ud[4] != 0.0 || ud[5] != 0.0) {
        const double c = cos(theta), s = sin(theta);
        w1 = c * ud[2] + s * ud[3];
        w2 = c * ud[3] - s * ud[2];
        a1 = c * ud[4] + s * ud[5];
        a2 = c * ud[5] - s * ud[4];
    }
    p->u[0] = omega;
    p->u[1] = 0.0;
    p->u[2] = w1;
    p->u[3] = w2 + r * omega;
    p->u[4] = a1 + omega * w2;
    p->u[5] = a2 - omega * w1;
    p->u[6] = ud[6];
    p->u[7] = ud[7];
    p->d[0] = omega;
    p->d[1] = w1;
    p->d[2] = w2;
    p->d[3] = ud[6];
    p->d[4] = a1;
    p->d[5] = a2;
    p->d[6] = ud[7];
    p->d[7] = r;
}

/* The drive's torque at a state, and its partials in theta and omega (the PD controller's, zero where the limit
   holds it) */
BEAMGEN_INLINE double bgd_torque(const double *restrict yd, const double *restrict ud, const double *restrict S,
                                 double *restrict dtheta, double *restrict domega)
{
    *dtheta = *domega = 0.0;
    if (S[BGD_CONTROLLER] == 0.0) return ud[1];
    const double kp = S[BGD_KP], kd = S[BGD_KD], limit = S[BGD_MAX_TORQUE];
    const double tau = kp * (ud[0] - yd[BGD_N]) + kd * (ud[1] - yd[BGD_N2 + 1]);
    if (limit > 0.0 && fabs(tau) > limit) return copysign(limit, tau);
    *dtheta = -kp;
    *domega = -kd;
    return tau;
}

/* M^-1's diagonal blocks (bgd_blocks[k] .. bgd_blocks[k + 1]: rows and columns; the template emits them from the
   mass matrix's pattern, one block where it is not block-diagonal): the products below skip its zero blocks,
   whose terms are exact zeros, so the sums are those of the full products */
#define BGD_FOR_BLOCK(lo, hi) \
    for (int bgd_k_ = 0, lo = bgd_blocks[0], hi = bgd_blocks[1]; bgd_k_ < BGD_BLOCKS; \
         ++bgd_k_, lo = bgd_blocks[bgd_k_ < BGD_BLOCKS ? bgd_k_ : 0], hi = bgd_blocks[bgd_k_ < BGD_BLOCKS ? bgd_k_ + 1 : 0])

/* b = -M^-1 h. Column by column: each b_i sums its terms in the order j = 0..n-1 as a row's dot product would,
   but the n sums are independent, not one chain of dependent additions per row. */
BEAMGEN_INLINE void bgd_coupling(const double *restrict Minv, const double *restrict h, double *restrict b)
{
    double s[BGD_N];
    for (int i = 0; i < BGD_N; ++i) s[i] = 0.0;
    BGD_FOR_BLOCK(lo, hi)
        for (int j = lo; j < hi; ++j)
            for (int i = lo; i < hi; ++i) s[i] += Minv[i * BGD_N + j] * h[j];
    for (int i = 0; i < BGD_N; ++i) b[i] = -s[i];
}

/* The driven state's rates: what rhs writes, with the intermediate values the Jacobian reuses */
typedef struct {
    bgd_point p;
    double f[BGD_N2];       /* the base's rhs: f[n + i] = a_i */
    double H[2 + BGD_N];    /* J, r, h */
    double b[BGD_N];
    double D, omega_dot, dtau_dtheta, dtau_domega;
} bgd_state;

BEAMGEN_INLINE void bgd_evaluate(const double *restrict yd, const double *restrict ud, const double *restrict par,
                                 bgd_state *restrict s)
{
    const double *S = par + BGD_DRIVE;
    bgd_point_at(yd, ud, par, &s->p);
    BGD_BASE(rhs)(s->p.y, s->p.u, par, s->f);
    bgd_hub_rhs(s->p.y, s->p.d, par + BGD_HUB_PAR, s->H);
    const double *h = s->H + 2, *a = s->f + BGD_N;
    bgd_coupling(par + BGD_MINV, h, s->b);
    double hb = 0.0, ha = 0.0;
    for (int i = 0; i < BGD_N; ++i) {
        hb += h[i] * s->b[i];
        ha += h[i] * a[i];
    }
    s->D = S[BGD_JH] + s->H[0] + hb;
    const double tau = bgd_torque(yd, ud, S, &s->dtau_dtheta, &s->dtau_domega);
    s->omega_dot = (tau - S[BGD_DAMPING] * yd[BGD_N2 + 1] - s->H[1] - ha) / s->D;
}

BEAMGEN_HOT void BG(rhs)(const double *restrict y, const double *restrict u, const double *restrict par,
                         double *restrict out)
{
    bgd_state s;
    bgd_evaluate(y, u, par, &s);
    for (int k = 0; k <= BGD_N; ++k) out[k] = y[BGD_N + 1 + k];
    for (int i = 0; i < BGD_N; ++i) out[BGD_N + 1 + i] = s.f[BGD_N + i] + s.b[i] * s.omega_dot;
    out[BGD_N2 + 1] = s.omega_dot;
}

#ifdef BEAMGEN_HAVE_RHS_STAGES
/* BG(rhs) at up to four points in one call (the AVX2 build's Radau stages and Rodas5P's vector calls): lane s of
   y, u and out belongs to point s. The base's stage function (BGD_BASE(rhs_stages), an unrolled base's) gives a,
   bgd_hub_rhs_stages the hub terms, and the assembly is bgd_evaluate's on vectors; the moving base's rotation and
   the torque limit branch per lane as the scalar code does. Every lane does BG(rhs)'s operations, so it is bitwise
   what BG(rhs) gives. w: the base's workspace (BEAMGEN_RHS_STAGES_WORK vectors, the base's). */
BEAMGEN_AVX2 static void BG(rhs_stages)(const beamgen_v4d *restrict y, const beamgen_v4d *restrict u,
                                        const double *restrict par, beamgen_v4d *restrict out,
                                        beamgen_v4d *restrict w)
{
    enum { N = BGD_N };
    const beamgen_v4d zero = {0.0, 0.0, 0.0, 0.0};
    const double *S = par + BGD_DRIVE, *Minv = par + BGD_MINV, r = S[BGD_RADIUS];
    beamgen_v4d py[BGD_N2], pu[8], pd[8], f[BGD_N2], H[2 + BGD_N], b[BGD_N];
    /* bgd_point_at */
    for (int k = 0; k < N; ++k) {
        py[k] = y[k];
        py[N + k] = y[N + 1 + k];
    }
    const beamgen_v4d theta = y[N], omega = y[BGD_N2 + 1];
    beamgen_v4d w1 = zero, w2 = zero, a1 = zero, a2 = zero;
    for (int l = 0; l < 4; ++l)
        if (u[2][l] != 0.0 || u[3][l] != 0.0 || u[4][l] != 0.0 || u[5][l] != 0.0) {
            const double c = cos(theta[l]), sn = sin(theta[l]);
            w1[l] = c * u[2][l] + sn * u[3][l];
            w2[l] = c * u[3][l] - sn * u[2][l];
            a1[l] = c * u[4][l] + sn * u[5][l];
            a2[l] = c * u[5][l] - sn * u[4][l];
        }
    pu[0] = omega;
    pu[1] = zero;
    pu[2] = w1;
    pu[3] = w2 + r * omega;
    pu[4] = a1 + omega * w2;
    pu[5] = a2 - omega * w1;
    pu[6] = u[6];
    pu[7] = u[7];
    pd[0] = omega;
    pd[1] = w1;
    pd[2] = w2;
    pd[3] = u[6];
    pd[4] = a1;
    pd[5] = a2;
    pd[6] = u[7];
    pd[7] = (beamgen_v4d){r, r, r, r};
    /* bgd_evaluate */
    BGD_BASE(rhs_stages)(py, pu, par, f, w);
    bgd_hub_rhs_stages(py, pd, par + BGD_HUB_PAR, H);
    const beamgen_v4d *h = H + 2, *a = f + N;
    beamgen_v4d acc[BGD_N]; /* bgd_coupling */
    for (int i = 0; i < N; ++i) acc[i] = zero;
    BGD_FOR_BLOCK(lo, hi)
        for (int j = lo; j < hi; ++j)
            for (int i = lo; i < hi; ++i) acc[i] += Minv[i * N + j] * h[j];
    for (int i = 0; i < N; ++i) b[i] = -acc[i];
    beamgen_v4d hb = zero, ha = zero;
    for (int i = 0; i < N; ++i) {
        hb += h[i] * b[i];
        ha += h[i] * a[i];
    }
    const beamgen_v4d D = S[BGD_JH] + H[0] + hb;
    beamgen_v4d tau = u[1]; /* bgd_torque */
    if (S[BGD_CONTROLLER] != 0.0) {
        const double kp = S[BGD_KP], kd = S[BGD_KD], limit = S[BGD_MAX_TORQUE];
        tau = kp * (u[0] - theta) + kd * (u[1] - omega);
        for (int l = 0; l < 4; ++l)
            if (limit > 0.0 && fabs(tau[l]) > limit) tau[l] = copysign(limit, tau[l]);
    }
    const beamgen_v4d wd = (tau - S[BGD_DAMPING] * omega - H[1] - ha) / D;
    for (int k = 0; k <= N; ++k) out[k] = y[N + 1 + k];
    for (int i = 0; i < N; ++i) out[N + 1 + i] = a[i] + b[i] * wd;
    out[BGD_N2 + 1] = wd;
}
#endif

/* d ydot / d yd, row-major (2n + 2)^2. Columns: q_j at j, theta at n, qdot_j at n + 1 + j, omega at 2n + 1. */
BEAMGEN_HOT void BG(jac)(const double *restrict y, const double *restrict u, const double *restrict par,
                         double *restrict out)
{
    enum { N = BGD_N, W = 2 * BGD_N + 2 };
    bgd_state s;
    bgd_evaluate(y, u, par, &s);
    double jb[BGD_N2 * BGD_N2], hj[BGD_J_SIZE], da[BGD_N][W], dN[W], dwd[W], db[BGD_N * BGD_N];
    BGD_BASE(jac)(s.p.y, s.p.u, par, jb);
    bgd_hub_jac(s.p.y, s.p.d, par + BGD_HUB_PAR, hj);
    const double *Minv = par + BGD_MINV, *S = par + BGD_DRIVE, *h = s.H + 2, *a = s.f + N, *dh = hj + BGD_J_DH;
    const double wd = s.omega_dot;
    /* da_i / d column: the base's Jacobian for q and qdot, M^-1 (df/dtheta, df/domega) for the hub's */
    for (int i = 0; i < N; ++i) {
        const double *row = jb + (size_t)(N + i) * BGD_N2;
        for (int j = 0; j < N; ++j) {
            da[i][j] = row[j];
            da[i][N + 1 + j] = row[N + j];
        }
    }
    BGD_FOR_BLOCK(lo, hi)
        for (int i = lo; i < hi; ++i) {
            double gt = 0.0, go = 0.0;
            for (int j = lo; j < hi; ++j) {
                gt += Minv[i * N + j] * hj[BGD_J_GTHETA + j];
                go += Minv[i * N + j] * hj[BGD_J_GOMEGA + j];
            }
            da[i][N] = gt;
            da[i][W - 1] = go;
        }
    /* db_i / dq_j = -(M^-1 dh)_ij */
    BGD_FOR_BLOCK(lo, hi)
        for (int i = lo; i < hi; ++i)
            for (int j = 0; j < N; ++j) {
                double acc = 0.0;
                for (int k = lo; k < hi; ++k) acc += Minv[i * N + k] * dh[k * N + j];
                db[i * N + j] = -acc;
            }
    /* the numerator N = tau - c omega - r - h . a and the Schur complement D = J_h + J + h . b */
    for (int c = 0; c < W; ++c) {
        double acc = 0.0;
        for (int i = 0; i < N; ++i) acc += h[i] * da[i][c];
        dN[c] = -acc;
    }
    for (int j = 0; j < N; ++j) {
        double ah = 0.0, bh = 0.0;
        for (int i = 0; i < N; ++i) {
            ah += a[i] * dh[i * N + j];
            bh += s.b[i] * dh[i * N + j];
        }
        dN[j] -= hj[BGD_J_DRQ + j] + ah;
        dN[N + 1 + j] -= hj[BGD_J_DRQD + j];
        const double dD = hj[BGD_J_DJ + j] + 2.0 * bh;
        dwd[j] = (dN[j] - wd * dD) / s.D;
        dwd[N + 1 + j] = dN[N + 1 + j] / s.D;
    }
    dN[N] += s.dtau_dtheta - hj[BGD_J_DRTHETA];
    dN[W - 1] += s.dtau_domega - S[BGD_DAMPING] - hj[BGD_J_DROMEGA];
    dwd[N] = dN[N] / s.D;
    dwd[W - 1] = dN[W - 1] / s.D;
    memset(out, 0, sizeof(double) * (size_t)W * W);
    for (int k = 0; k <= N; ++k) out[(size_t)k * W + N + 1 + k] = 1.0;
    for (int i = 0; i < N; ++i) {
        double *row = out + (size_t)(N + 1 + i) * W;
        for (int c = 0; c < W; ++c) row[c] = da[i][c] + s.b[i] * dwd[c];
        for (int j = 0; j < N; ++j) row[j] += wd * db[i * N + j];
    }
    double *row = out + (size_t)(W - 1) * W;
    for (int c = 0; c < W; ++c) row[c] = dwd[c];
}

/* u1, u2 (and u3, phi in 3-D) as the base writes them, then theta and omega of the hub */
void BG(out)(const double *restrict y, const double *restrict u, const double *restrict par, double *restrict out)
{
    bgd_point p;
    bgd_point_at(y, u, par, &p);
    BGD_BASE(out)(p.y, p.u, par, out);
    out[BGD_BASE_OUTPUTS] = y[BGD_N];
    out[BGD_BASE_OUTPUTS + 1] = y[BGD_N2 + 1];
}

/* T of the beam and the hub (1/2 J_h omega^2), V, and the total energy T + V: conserved without a torque, damping
   or a moving base */
void BG(energy)(const double *restrict y, const double *restrict u, const double *restrict par,
                double *restrict out)
{
    bgd_point p;
    bgd_point_at(y, u, par, &p);
    BGD_BASE(energy)(p.y, p.u, par, out);
    const double omega = y[BGD_N2 + 1];
    out[0] += 0.5 * par[BGD_DRIVE + BGD_JH] * omega * omega;
    out[2] = out[0] + out[1];
}

/* The hub terms [J, r, h_1..h_n] at a base state y (q, qdot) and hub inputs d = [omega, w1, w2, w3, a1, a2, a3, r]
   (the root loads of a prescribed run: generator/runtime/loads.py) */
void BG(hub_terms)(const double *restrict y, const double *restrict d, const double *restrict par,
                   double *restrict out)
{
    bgd_hub_rhs(y, d, par + BGD_HUB_PAR, out);
}

/* The hub's force on the beam at the root, frame A [F1, F2, F3], at a base state y, with d = [u (the prescribed
   inputs, 8), qddot (n)] */
void BG(root_force)(const double *restrict y, const double *restrict d, const double *restrict par,
                    double *restrict out)
{
    bgd_hub_force(y, d, par + BGD_HUB_PAR, out);
}

/* The hub terms' partials (bgd_hub_jac's layout, BGD_J_*) at a base state y and hub inputs d */
void BG(hub_partials)(const double *restrict y, const double *restrict d, const double *restrict par,
                      double *restrict out)
{
    bgd_hub_jac(y, d, par + BGD_HUB_PAR, out);
}

/* The linear models' partials (generator/symbolic/hub.py, linear_terms) at a base state y, with d = [u (8),
   qddot (n), r] */
void BG(linear_terms)(const double *restrict y, const double *restrict d, const double *restrict par,
                      double *restrict out)
{
    bgd_hub_lin(y, d, par + BGD_HUB_PAR, out);
}

#endif /* BEAMGEN_DRIVEN_H */
