/* ---- beamgen FMU: the model behind both FMI versions (no FMI type appears here) ----
 *
 * The translation unit (templates/fmu/fmi2.c.j2, fmi3.c.j2) holds a kernel's source (its rhs, jac, out and the
 * compiled time loops of generator/runtime/c), then defines
 *
 *   BFM_NY        the kernel's state count 2n: y = (q, qdot)
 *   BFM_BASE      1 where the FMU has the base-acceleration inputs (the kernel takes all of v1, v2, v1_dot, v2_dot)
 *   BFM_PROFILE   how the scene's spin profile is built: 0 as exported (bfm_motion), 1 spin-up, 2 spin-down,
 *                 3 constant, from the parameters Omega_s and T_s (generator/model/motion.py's segments)
 *   BFM_NP        the number of parameters; bfm_param_id[k] says which each is (BFM_P_*), bfm_param_start[k]
 *   BFM_NPAR      the length of the kernel's parameter array bfm_par (a general kernel's: the scene's numbers)
 *   bfm_motion    the scene's motion program as exported (model/motion.py compile_program)
 *   BFM_MAX_SEGS  the most segments any channel of it has (and at least 3: a spin profile's)
 *
 * and includes this header. The FMU's continuous states are x = (q, qdot, theta, omega[, Vx, Vy]): the kernel's
 * states, the angle and rate of frame A (the hub) and, with BFM_BASE, the root's velocity in the inertial frame.
 * The hub follows the scene's prescribed spin profile plus the input omega_dot_in, and the root the scene's base
 * motion plus the inputs (ax, ay): theta' = omega, omega' = omega_dot_scene(t) + omega_dot_in,
 * V' = X''_scene(t) + a_in. The kernel's inputs u follow from them as in beamgen_motion.h.
 *
 * Co-simulation integrates each communication step with the kernel's compiled Radau IIA loop: the step's motion
 * program is the scene's from the step's start on, plus the offset polynomial of the states and inputs
 * (bfm_step_program); while the inputs hold, the loop's steps pass the communication points, and where they change
 * it rolls back to end on the point (bfm_do_step). Model exchange exposes the right-hand side and J v
 * (bfm_directional).
 */
#ifndef BEAMFMU_MODEL_H
#define BEAMFMU_MODEL_H
#include <math.h>
#include <stdio.h>
#ifndef BEAMGEN_INPUTS
#define BEAMGEN_INPUTS 6 /* the length of u (beamgen_motion.h) */
#endif
#include <stdlib.h>
#include <string.h>

#define BFM_NX (BFM_NY + 2 + 2 * BFM_BASE) /* continuous states */
#define BFM_NU (1 + 2 * BFM_BASE)          /* inputs: omega_dot_in[, ax, ay] */
#define BFM_NO 4                           /* outputs: u1, u2, hub angle, hub rate */
#define BFM_ITH BFM_NY                     /* the index of theta in x */
#define BFM_IOM (BFM_NY + 1)
#define BFM_IVX (BFM_NY + 2)
#define BFM_IVY (BFM_NY + 3)
/* Value references: x, then der(x), inputs, outputs, parameters (generator/fmu/variables.py: the same layout) */
#define BFM_VR_DER BFM_NX
#define BFM_VR_IN (2 * BFM_NX)
#define BFM_VR_OUT (BFM_VR_IN + BFM_NU)
#define BFM_VR_PAR (BFM_VR_OUT + BFM_NO)
#define BFM_VR_END (BFM_VR_PAR + BFM_NP)

enum { BFM_P_OMEGA_S, BFM_P_T_S, BFM_P_GX, BFM_P_GY, BFM_P_R, BFM_P_ATOL };
enum { BFM_INSTANTIATED, BFM_INITIALIZING, BFM_RUNNING, BFM_TERMINATED, BFM_FAILED };

#define BFM_SEG_CAP (3 * (3 + 4 * BEAMGEN_MOTION_MAX_POLY + 3 * BEAMGEN_MOTION_MAX_TRIG) + 1)
#define BFM_PROGRAM_CAP (BEAMGEN_MOTION_HEADER + 3 * (1 + BFM_MAX_SEGS * (2 + BFM_SEG_CAP)))

/* One segment of a channel, decoded: f = sum_j c_j tau^j + sum_k (a_k sin(w_k tau) + b_k cos(w_k tau)) */
typedef struct {
    double start, origin;
    int P, K;
    double c[BEAMGEN_MOTION_MAX_POLY];
    double trig[BEAMGEN_MOTION_MAX_TRIG][3];
} bfm_seg;

typedef struct {
    bfm_seg seg[BFM_MAX_SEGS];
    int S; /* 0: no channel */
} bfm_channel;

typedef struct {
    int phase;
    double t;
    double x[BFM_NX];
    double in[BFM_NU], din[BFM_NU]; /* the inputs and (co-simulation) their first derivatives over the next step */
    double p[BFM_NP > 0 ? BFM_NP : 1];
    double rtol;
    beamgen_resume resume;          /* the Radau loop's state between communication points (beamgen_loop.h) */
    bfm_channel theta, X, Y;        /* the scene's channels, with the parameters applied */
    bfm_channel step[3];            /* a step's channels (bfm_step_program's scratch) */
    double scene_mp[BFM_PROGRAM_CAP];
    double step_mp[BFM_PROGRAM_CAP];
    double gx, gy, r;
    double y_out[2 * BFM_NY], work[BFM_NY * BFM_NY + 4 * BFM_NY + 12];
    /* look-ahead (bfm_do_step): step_mp holds from prog_t0 on for the inputs prog_in, prog_din; the state the last
       step left (x_end at t_end); whether the next step is the run's first */
    int prog_valid, first;
    double prog_t0, prog_in[BFM_NU], prog_din[BFM_NU], x_end[BFM_NX], t_end;
    int bounded;                    /* a stop time was given (t_stop): no step of the loop passes it */
    double t_stop;
    long steps, rhs, lu, rollbacks; /* of the compiled loop, in all: accepted steps, rhs calls, LU factorisations,
                                       rollbacks (bfm_do_step) */
    char message[256];              /* why the last call failed */
} bfm_model;

/* 1 if this CPU runs the library's build: one built for AVX2 alone (export-fmu without --portable on a CPU with
   AVX2: runtime/build.py's BEAMGEN_AVX2_ONLY) needs it; the portable build picks its code at run time */
static int bfm_cpu_ok(void)
{
#if defined(BEAMGEN_AVX2_ONLY) && defined(BEAMGEN_AVX2)
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2");
#else
    return 1;
#endif
}

#define BFM_CPU_MESSAGE                                                                                        \
    "this FMU's binary was built for CPUs with AVX2, and this one has none: export it with --portable, or rebuild " \
    "it from its sources/"

/* ---- channels ---- */

BEAMGEN_INLINE void bfm_decode_channel(const double *mp, int o, bfm_channel *ch)
{
    ch->S = 0;
    if (!o) return;
    const int S = (int)mp[o];
    for (int k = 0; k < S && k < BFM_MAX_SEGS; ++k) {
        const double *r = mp + (size_t)mp[o + 1 + S + k];
        bfm_seg *s = &ch->seg[k];
        s->start = mp[o + 1 + k];
        s->origin = r[0];
        s->P = (int)r[1];
        s->K = (int)r[2];
        const int p = s->P;
        for (int j = 0; j < p; ++j) s->c[j] = r[3 + j];
        const double *t = r + 3 + p + (p > 1 ? p - 1 : 0) + (p > 2 ? p - 2 : 0) + (p > 3 ? p - 3 : 0);
        for (int i = 0; i < s->K; ++i)
            for (int j = 0; j < 3; ++j) s->trig[i][j] = t[3 * i + j];
    }
    ch->S = S;
}

/* Writes the channel's segments seg[k0..k1] at mp + *len in the layout of beamgen_motion.h, the derivative rows as
   model/motion.py's _derivative_rows computes them; returns the channel's offset. */
static int bfm_put_channel(double *mp, int *len, const bfm_seg *seg, int k0, int k1)
{
    const int S = k1 - k0 + 1, o = *len;
    int at = o + 1 + 2 * S;
    mp[o] = (double)S;
    for (int k = 0; k < S; ++k) {
        const bfm_seg *s = &seg[k0 + k];
        mp[o + 1 + k] = s->start;
        mp[o + 1 + S + k] = (double)at;
        mp[at++] = s->origin;
        mp[at++] = (double)s->P;
        mp[at++] = (double)s->K;
        double row[BEAMGEN_MOTION_MAX_POLY];
        int m = s->P;
        for (int j = 0; j < m; ++j) mp[at++] = row[j] = s->c[j];
        for (int d = 0; d < 3; ++d) {
            for (int j = 1; j < m; ++j) row[j - 1] = (double)j * row[j];
            m = m > 0 ? m - 1 : 0;
            for (int j = 0; j < m; ++j) mp[at++] = row[j];
        }
        for (int i = 0; i < s->K; ++i)
            for (int j = 0; j < 3; ++j) mp[at++] = s->trig[i][j];
    }
    *len = at;
    return o;
}

/* The program of channels theta, X, Y (S = 0: absent) with the field and hub radius of the model */
static void bfm_put_program(bfm_model *m, double *mp, const bfm_channel *ch[3], const int k0[3], const int k1[3])
{
    int len = BEAMGEN_MOTION_HEADER;
    mp[0] = BEAMGEN_MOTION_FORMAT;
    mp[2] = m->gx;
    mp[3] = m->gy;
    mp[4] = mp[5] = mp[6] = 0.0;
    mp[7] = m->r;
    for (int k = 8; k < BEAMGEN_MOTION_HEADER; ++k) mp[k] = bfm_motion[k]; /* the rest of the header, as the scene's */
    for (int c = 0; c < 3; ++c)
        if (ch[c]->S) mp[4 + c] = (double)bfm_put_channel(mp, &len, ch[c]->seg, k0[c], k1[c]);
    mp[1] = (double)len;
}

/* The segment of a channel that holds t, as beamgen_find_segment picks it */
BEAMGEN_INLINE int bfm_segment_of(const bfm_channel *ch, double t)
{
    int k = 0;
    while (k + 1 < ch->S && ch->seg[k + 1].start <= t) ++k;
    return k;
}

/* s re-expanded about t0 (tau = t - t0) plus the cubic off[0..3] in tau: the same function of t to rounding,
   its Taylor coefficients about t0 (well conditioned near t0, where the step evaluates it) */
static void bfm_reorigin(const bfm_seg *s, double t0, const double off[4], bfm_seg *out)
{
    const double delta = t0 - s->origin;
    *out = *s;
    out->origin = t0;
    out->P = s->P > 4 ? s->P : 4;
    for (int k = 0; k < out->P; ++k) { /* c'_k = sum_j>=k c_j binom(j, k) delta^(j-k) */
        double sum = 0.0;
        for (int j = s->P - 1; j >= k; --j) {
            double b = 1.0;
            for (int i = 0; i < k; ++i) b = b * (double)(j - i) / (double)(i + 1);
            sum = sum * delta + s->c[j] * b;
        }
        out->c[k] = sum + (k < 4 ? off[k] : 0.0);
    }
    for (int i = 0; i < s->K; ++i) {
        const double a = s->trig[i][0], b = s->trig[i][1], w = s->trig[i][2];
        const double sn = sin(w * delta), cs = cos(w * delta);
        out->trig[i][0] = a * cs - b * sn;
        out->trig[i][1] = a * sn + b * cs;
    }
}

/* The Horner chains of beamgen_channel_eval, on a decoded channel: d[0..2] at t */
static void bfm_channel_value(const bfm_channel *ch, double t, double *d)
{
    d[0] = d[1] = d[2] = 0.0;
    if (!ch->S) return;
    const bfm_seg *s = &ch->seg[bfm_segment_of(ch, t)];
    const double tau = t - s->origin;
    for (int j = s->P - 1; j >= 0; --j) {
        d[2] = d[2] * tau + 2.0 * d[1];
        d[1] = d[1] * tau + d[0];
        d[0] = d[0] * tau + s->c[j];
    }
    for (int i = 0; i < s->K; ++i) {
        const double a = s->trig[i][0], b = s->trig[i][1], w = s->trig[i][2];
        const double sn = sin(w * tau), cs = cos(w * tau);
        d[0] += a * sn + b * cs;
        d[1] += w * (a * cs - b * sn);
        d[2] -= (w * w) * (a * sn + b * cs);
    }
}

/* ---- the model ---- */

static double bfm_param(const bfm_model *m, int id, double fallback)
{
    for (int k = 0; k < BFM_NP; ++k)
        if (bfm_param_id[k] == id) return m->p[k];
    return fallback;
}

/* The scene's channels with the parameters applied (generator/model/motion.py: spin_up_theta, spin_down_theta,
   constant_theta) and the program of them; 0 if the parameters cannot make one (the message says why) */
static int bfm_scene_program(bfm_model *m)
{
    m->gx = bfm_param(m, BFM_P_GX, bfm_motion[2]);
    m->gy = bfm_param(m, BFM_P_GY, bfm_motion[3]);
    m->r = bfm_param(m, BFM_P_R, bfm_motion[7]);
    bfm_decode_channel(bfm_motion, (int)bfm_motion[4], &m->theta);
    bfm_decode_channel(bfm_motion, (int)bfm_motion[5], &m->X);
    bfm_decode_channel(bfm_motion, (int)bfm_motion[6], &m->Y);
    if (BFM_PROFILE) {
        const double W = bfm_param(m, BFM_P_OMEGA_S, 0.0), T = bfm_param(m, BFM_P_T_S, 1.0);
        const double pi = 3.141592653589793, b = W * T / (4.0 * pi * pi);
        if (!(W >= 0.0) || !isfinite(W) || !(T > 0.0) || !isfinite(T) || !isfinite(2.0 * pi / T)) {
            snprintf(m->message, sizeof m->message, "motion.Omega_s must be finite and >= 0 and motion.T_s finite "
                     "and > 0, got %g and %g", W, T);
            return 0;
        }
        bfm_seg *s = m->theta.seg;
        memset(s, 0, 3 * sizeof *s);
        if (BFM_PROFILE == 3) {
            s[0] = (bfm_seg){-INFINITY, 0.0, 2, 0, {0.0, W}, {{0}}};
            m->theta.S = 1;
        } else if (BFM_PROFILE == 1) {
            s[0] = (bfm_seg){-INFINITY, 0.0, 1, 0, {0.0}, {{0}}};
            s[1] = (bfm_seg){0.0, 0.0, 3, 1, {-b, 0.0, 0.5 * W / T}, {{0.0, b, 2.0 * pi / T}}};
            s[2] = (bfm_seg){T, T, 2, 0, {0.5 * W * T, W}, {{0}}};
            m->theta.S = 3;
        } else {
            s[0] = (bfm_seg){-INFINITY, 0.0, 2, 0, {0.0, W}, {{0}}};
            s[1] = (bfm_seg){0.0, 0.0, 3, 1, {b, W, -0.5 * W / T}, {{0.0, -b, 2.0 * pi / T}}};
            s[2] = (bfm_seg){T, T, 1, 0, {0.5 * W * T}, {{0}}};
            m->theta.S = 3;
        }
    }
    const bfm_channel *ch[3] = {&m->theta, &m->X, &m->Y};
    const int k0[3] = {0, 0, 0}, k1[3] = {m->theta.S - 1, m->X.S - 1, m->Y.S - 1};
    bfm_put_program(m, m->scene_mp, ch, k0, k1);
    if (!beamgen_motion_valid(m->scene_mp)) {
        snprintf(m->message, sizeof m->message, "the parameters give no valid motion program");
        return 0;
    }
    return 1;
}

/* Frees what the model holds (the loop's kept work arrays) */
static void bfm_release(bfm_model *m)
{
    beamgen_resume_clear(&m->resume);
}

/* A new model: start values, no run (after bfm_release where the model held one) */
static void bfm_defaults(bfm_model *m)
{
    memset(m, 0, sizeof *m);
    for (int k = 0; k < BFM_NP; ++k) m->p[k] = bfm_param_start[k];
    m->rtol = BFM_DEFAULT_RTOL;
    m->phase = BFM_INSTANTIATED;
}

/* The states at the start time t0: the kernel's at rest (their start values), the hub's and the root's from the
   scene's motion there */
static int bfm_initialize(bfm_model *m, double t0)
{
    if (!bfm_scene_program(m)) return 0;
    double d[3];
    m->t = t0;
    bfm_channel_value(&m->theta, t0, d);
    m->x[BFM_ITH] = d[0];
    m->x[BFM_IOM] = d[1];
#if BFM_BASE
    bfm_channel_value(&m->X, t0, d);
    m->x[BFM_IVX] = d[1];
    bfm_channel_value(&m->Y, t0, d);
    m->x[BFM_IVY] = d[1];
#endif
    beamgen_resume_clear(&m->resume); /* a new run: the loop starts afresh */
    m->steps = m->rhs = m->lu = m->rollbacks = 0;
    m->prog_valid = 0;
    m->first = 1;
    return 1;
}

/* The accelerations of the scene's motion at t: omega_dot and the root's (X'', Y'') */
static void bfm_scene_rates(const bfm_model *m, double t, double *wd, double *ax, double *ay)
{
    double d[3];
    bfm_channel_value(&m->theta, t, d);
    *wd = d[2];
    bfm_channel_value(&m->X, t, d);
    *ax = d[2];
    bfm_channel_value(&m->Y, t, d);
    *ay = d[2];
}

/* z = (theta, omega, Vx, Vy, omega_dot, Ax, Ay) -> the kernel inputs u (beamgen_motion_at's formulas) and, where
   du is not null, du/dz (6 x 7, row-major) */
static void bfm_inputs(const bfm_model *m, const double z[7], double u[BEAMGEN_INPUTS], double *du)
{
    for (int i = 6; i < BEAMGEN_INPUTS; ++i) u[i] = 0.0; /* a 3-D kernel's (the FMU carries planar ones) */
    const double c = cos(z[0]), s = sin(z[0]), w = z[1], wd = z[4], r = m->r;
    const double v1 = c * z[2] + s * z[3], v2 = c * z[3] - s * z[2];
    const double ax = z[5] - m->gx, ay = z[6] - m->gy;
    const double a1 = c * ax + s * ay, a2 = c * ay - s * ax;
    u[0] = w;
    u[1] = wd;
    u[2] = v1;
    u[3] = v2 + r * w;
    u[4] = a1 + w * v2;
    u[5] = (a2 - w * v1) + r * wd;
    if (!du) return;
    memset(du, 0, 42 * sizeof *du);
#define DU(i, j) du[7 * (i) + (j)]
    DU(0, 1) = 1.0;
    DU(1, 4) = 1.0;
    DU(2, 0) = v2, DU(2, 2) = c, DU(2, 3) = s;
    DU(3, 0) = -v1, DU(3, 1) = r, DU(3, 2) = -s, DU(3, 3) = c;
    DU(4, 0) = a2 - w * v1, DU(4, 1) = v2, DU(4, 2) = -w * s, DU(4, 3) = w * c, DU(4, 5) = c, DU(4, 6) = s;
    DU(5, 0) = -a1 - w * v2, DU(5, 1) = -v1, DU(5, 2) = -w * c, DU(5, 3) = -w * s, DU(5, 4) = r, DU(5, 5) = -s,
    DU(5, 6) = c;
#undef DU
}

/* z of the states x and inputs `in` at t */
static void bfm_z(const bfm_model *m, double t, const double *x, const double *in, double z[7])
{
    double wd, ax, ay;
    bfm_scene_rates(m, t, &wd, &ax, &ay);
    z[0] = x[BFM_ITH];
    z[1] = x[BFM_IOM];
    z[4] = wd + in[0];
#if BFM_BASE
    z[2] = x[BFM_IVX], z[3] = x[BFM_IVY], z[5] = ax + in[1], z[6] = ay + in[2];
#else
    (void)ax, (void)ay;
    z[2] = z[3] = 0.0, z[5] = ax, z[6] = ay;
#endif
}

/* dx/dt at (t, x) with the inputs `in` */
static void bfm_derivatives(const bfm_model *m, double t, const double *x, const double *in, double *dx)
{
    double z[7], u[BEAMGEN_INPUTS];
    bfm_z(m, t, x, in, z);
    bfm_inputs(m, z, u, NULL);
    BG(rhs)(x, u, bfm_par, dx);
    dx[BFM_ITH] = z[1];
    dx[BFM_IOM] = z[4];
#if BFM_BASE
    dx[BFM_IVX] = z[5];
    dx[BFM_IVY] = z[6];
#endif
}

/* The outputs (u1, u2 at the scene's output point, the hub's angle and rate) at (t, x) */
static void bfm_outputs(const bfm_model *m, double t, const double *x, const double *in, double *out)
{
    double z[7], u[BEAMGEN_INPUTS];
    bfm_z(m, t, x, in, z);
    bfm_inputs(m, z, u, NULL);
    BG(out)(x, u, bfm_par, out);
    out[2] = x[BFM_ITH];
    out[3] = x[BFM_IOM];
}

/* The directional derivative: for a seed dv over (x, inputs) (BFM_NX + BFM_NU entries), d(dx/dt) (BFM_NX) and
   d(outputs) (BFM_NO). d(ydot)/dy from the kernel's analytic Jacobian; the part through u as the central
   difference of the rhs along du, exact to rounding since the equations are at most quadratic in u
   (docs/architecture.md, Rodas5P's df/dt); the outputs u1, u2 as a central difference along the seed. */
static void bfm_directional(bfm_model *m, double t, const double *dv, double *dxdot, double *dout)
{
    const double *x = m->x, *din = dv + BFM_NX;
    double z[7], u[BEAMGEN_INPUTS], du[42], dz[7] = {0}, duv[BEAMGEN_INPUTS] = {0};
    bfm_z(m, t, x, m->in, z);
    bfm_inputs(m, z, u, du);
    dz[0] = dv[BFM_ITH];
    dz[1] = dv[BFM_IOM];
    dz[4] = din[0];
#if BFM_BASE
    dz[2] = dv[BFM_IVX], dz[3] = dv[BFM_IVY], dz[5] = din[1], dz[6] = din[2];
#endif
    double scale = 0.0, unorm = 1.0;
    for (int i = 0; i < 6; ++i) {
        duv[i] = 0.0;
        for (int j = 0; j < 7; ++j) duv[i] += du[7 * i + j] * dz[j];
        scale = fmax(scale, fabs(duv[i]));
        unorm = fmax(unorm, fabs(u[i]));
    }
    double *J = m->work, *fp = J + BFM_NY * BFM_NY, *fm = fp + BFM_NY, *yp = fm + BFM_NY, *ym = yp + BFM_NY;
    BG(jac)(x, u, bfm_par, J);
    for (int i = 0; i < BFM_NY; ++i) {
        double s = 0.0;
        for (int j = 0; j < BFM_NY; ++j) s += J[(size_t)i * BFM_NY + j] * dv[j];
        dxdot[i] = s;
    }
    if (scale > 0.0) {
        const double eps = 1e-3 * unorm / scale;
        double up[BEAMGEN_INPUTS], um[BEAMGEN_INPUTS];
        for (int i = 0; i < BEAMGEN_INPUTS; ++i) up[i] = u[i] + eps * duv[i], um[i] = u[i] - eps * duv[i];
        BG(rhs)(x, up, bfm_par, fp);
        BG(rhs)(x, um, bfm_par, fm);
        for (int i = 0; i < BFM_NY; ++i) dxdot[i] += (fp[i] - fm[i]) / (2.0 * eps);
    }
    dxdot[BFM_ITH] = dz[1];
    dxdot[BFM_IOM] = dz[4];
#if BFM_BASE
    dxdot[BFM_IVX] = dz[5];
    dxdot[BFM_IVY] = dz[6];
#endif
    double ynorm = 1.0, dnorm = scale;
    for (int j = 0; j < BFM_NY; ++j) ynorm = fmax(ynorm, fabs(x[j])), dnorm = fmax(dnorm, fabs(dv[j]));
    dout[0] = dout[1] = 0.0;
    if (dnorm > 0.0) {
        const double eps = 1e-4 * fmax(ynorm, unorm) / dnorm;
        double up[BEAMGEN_INPUTS], um[BEAMGEN_INPUTS], op[BFM_NO], om[BFM_NO];
        for (int j = 0; j < BFM_NY; ++j) yp[j] = x[j] + eps * dv[j], ym[j] = x[j] - eps * dv[j];
        for (int i = 0; i < BEAMGEN_INPUTS; ++i) up[i] = u[i] + eps * duv[i], um[i] = u[i] - eps * duv[i];
        BG(out)(yp, up, bfm_par, op);
        BG(out)(ym, um, bfm_par, om);
        dout[0] = (op[0] - om[0]) / (2.0 * eps);
        dout[1] = (op[1] - om[1]) / (2.0 * eps);
    }
    dout[2] = dv[BFM_ITH];
    dout[3] = dv[BFM_IOM];
}

/* The motion program from t0 on: each channel's segments from the one that holds t0 to the last (a look-ahead step
   may pass any number of communication points), plus the offset of the states from the scene's motion and the
   inputs with their derivatives from t0, each segment re-expanded about t0 where there is an offset. Without one
   (the scene's motion as it is, input 0) the segments are the scene's, unchanged: the program is then simulate's,
   number for number. Records what the program assumes (prog_*), for bfm_same_inputs. */
static void bfm_step_program(bfm_model *m, double t0)
{
    bfm_channel *step = m->step;
    const bfm_channel *scene[3] = {&m->theta, &m->X, &m->Y};
    double off[3][4] = {{0}};
    double d[3];
    bfm_channel_value(&m->theta, t0, d);
    off[0][0] = m->x[BFM_ITH] - d[0];
    off[0][1] = m->x[BFM_IOM] - d[1];
    off[0][2] = 0.5 * m->in[0];
    off[0][3] = m->din[0] / 6.0;
#if BFM_BASE
    for (int c = 1; c < 3; ++c) {
        bfm_channel_value(scene[c], t0, d);
        off[c][1] = m->x[BFM_IVX + c - 1] - d[1];
        off[c][2] = 0.5 * m->in[c];
        off[c][3] = m->din[c] / 6.0;
    }
#endif
    const bfm_channel *ch[3];
    int k0[3] = {0, 0, 0}, k1[3] = {0, 0, 0};
    for (int c = 0; c < 3; ++c) {
        bfm_channel *out = &step[c];
        out->S = 0;
        ch[c] = out;
        const int moves = off[c][1] != 0.0 || off[c][2] != 0.0 || off[c][3] != 0.0;
        if (!scene[c]->S) {
            if (c == 0 || !moves) continue;
            out->seg[0] = (bfm_seg){-INFINITY, t0, 4, 0, {0.0, off[c][1], off[c][2], off[c][3]}, {{0}}};
            out->S = 1;
            continue;
        }
        const int a = bfm_segment_of(scene[c], t0), b = scene[c]->S - 1;
        for (int k = a; k <= b; ++k) {
            if (moves || off[c][0] != 0.0)
                bfm_reorigin(&scene[c]->seg[k], t0, off[c], &out->seg[k - a]);
            else
                out->seg[k - a] = scene[c]->seg[k];
        }
        out->S = b - a + 1;
        k1[c] = out->S - 1;
    }
    bfm_put_program(m, m->step_mp, ch, k0, k1);
    m->prog_valid = 1;
    m->prog_t0 = t0;
    memcpy(m->prog_in, m->in, sizeof m->prog_in);
    memcpy(m->prog_din, m->din, sizeof m->prog_din);
}

/* 1 if the next step can go on under the program of the step before: the state and time are those the last step
   left (none was set since), and the inputs are the program's, each either held (its value bitwise the same, no
   derivative) or on the same ramp (the same derivative bitwise, and the value the ramp's at t to within rounding:
   a master's linear interpolation recomputes it) */
static int bfm_same_inputs(const bfm_model *m)
{
    if (!m->prog_valid || m->t != m->t_end || memcmp(m->x, m->x_end, sizeof m->x) != 0) return 0;
    const double dt = m->t - m->prog_t0;
    for (int k = 0; k < BFM_NU; ++k) {
        if (m->din[k] != m->prog_din[k]) return 0;
        if (m->din[k] == 0.0) {
            if (m->in[k] != m->prog_in[k]) return 0;
        } else {
            const double ramp = m->prog_din[k] * dt, expected = m->prog_in[k] + ramp;
            if (!(fabs(m->in[k] - expected) <= 4.0 * RADAU5_EPS * (fabs(m->prog_in[k]) + fabs(ramp)))) return 0;
        }
    }
    return 1;
}

/* One call of the compiled Radau IIA loop under step_mp (BG(integrate_resume), the look-ahead of beamgen_loop.h's
   beamgen_resume): the rows at t_out into y_out; 1, or 0 with the message set */
static int bfm_loop(bfm_model *m, const double *t_out, int n_out, int lookahead, int rollback)
{
    double stats[6];
    int n_done = 0;
    const double atol = bfm_param(m, BFM_P_ATOL, 1e-9);
    m->resume.lookahead = lookahead;
    m->resume.rollback = rollback;
    m->resume.bounded = m->bounded;
    m->resume.t_stop = m->t_stop;
    const int code = BG(integrate_resume)(BFM_NY, m->x, t_out, n_out, m->rtol, atol, 0.0, 0.0, 10000000L,
                                          m->step_mp, bfm_par, m->y_out, &n_done, stats, (beamgen_progress)0,
                                          &m->resume);
    m->steps += (long)stats[0];
    m->rhs += (long)stats[2];
    m->lu += (long)stats[4];
    if (code != 0 || n_done != n_out) {
        static const char *why[] = {"ok", "step size too small", "non-finite state", "too many steps",
                                    "singular matrix", "invalid arguments", "allocation failure", "interrupted"};
        snprintf(m->message, sizeof m->message, "the Radau IIA loop failed at t = %.9g s: %s", stats[5],
                 code >= 0 && code <= 7 ? why[code] : "unknown code");
        return 0;
    }
    return 1;
}

/* The hub's (and the root's) states at t, from step_mp: its motion is given, not integrated */
static void bfm_hub_states(bfm_model *m, double t)
{
    beamgen_motion mo;
    double th[4];
    beamgen_motion_init(&mo, m->step_mp);
    beamgen_channel_at(m->step_mp, mo.o_theta, &mo.theta, t, 1, 2, th);
    m->x[BFM_ITH] = th[0];
    m->x[BFM_IOM] = th[1];
#if BFM_BASE
    double X[4] = {0}, Y[4] = {0};
    if (mo.ox) beamgen_channel_at(m->step_mp, mo.ox, &mo.X, t, 0, 2, X);
    if (mo.oy) beamgen_channel_at(m->step_mp, mo.oy, &mo.Y, t, 0, 2, Y);
    m->x[BFM_IVX] = X[1];
    m->x[BFM_IVY] = Y[1];
#endif
}

/* One co-simulation step [t, t + h] with the kernel's compiled Radau IIA loop, going on from the step before
   (BG(integrate_resume)): the communication points are no events, so the loop keeps its step size, Jacobian,
   factors and last collocation polynomial across them. Where the inputs are the program's (bfm_same_inputs), and on
   the run's first step, the loop looks ahead: its steps pass t + h, the state there is the collocation polynomial's
   of the step that holds it (as simulate's rows), and that step is kept for the next call. Where they changed (or
   a tunable parameter did), the loop, if ahead, rolls back: it redoes the kept step from its start with the old
   program to end exactly on t, the new program starts there, and this step ends on t + h (the inputs may change
   again: a master that drives every point pays no rollbacks). A state or time set from outside restarts the loop.
   1 on success; else, with the message set, -1 for a bad step size (the instance goes on, the state unchanged) or
   0 for a failed integration. */
static int bfm_do_step(bfm_model *m, double h)
{
    const double t0 = m->t, t1 = m->t + h;
    if (!(h > 0.0) || !isfinite(t1)) {
        snprintf(m->message, sizeof m->message, "the communication step must be finite and > 0, got %g", h);
        return -1;
    }
    const int same = bfm_same_inputs(m);
    if (!m->first && (m->t != m->t_end || memcmp(m->x, m->x_end, sizeof m->x) != 0))
        beamgen_resume_clear(&m->resume); /* set from outside: not the loop's state */
    if (!same) {
        if (m->resume.active && m->resume.t > t0) { /* ahead: the state at t0 becomes an end-point value */
            const double t_out[1] = {t0};
            if (!bfm_loop(m, t_out, 1, 0, 1)) return 0;
            memcpy(m->x, m->y_out, BFM_NY * sizeof(double));
            ++m->rollbacks;
        }
        bfm_step_program(m, t0);
    }
    const double t_out[2] = {t0, t1};
    if (!bfm_loop(m, t_out, 2, same || m->first, 0)) return 0;
    memcpy(m->x, m->y_out + BFM_NY, BFM_NY * sizeof(double));
    bfm_hub_states(m, t1);
    m->t = m->t_end = t1;
    memcpy(m->x_end, m->x, sizeof m->x_end);
    m->first = 0;
    return 1;
}

/* The loop's counts so far, as one line */
static void bfm_statistics(const bfm_model *m, char *text, size_t size)
{
    snprintf(text, size, "the Radau IIA loop: %ld steps, %ld rhs calls, %ld LU factorisations, %ld rollbacks",
             m->steps, m->rhs, m->lu, m->rollbacks);
}

/* ---- variables by value reference ---- */

/* The value of variable vr into *v: 1, or 0 for a value reference that names no variable */
static int bfm_get(bfm_model *m, unsigned vr, double *v)
{
    if (vr < BFM_NX) {
        *v = m->x[vr];
    } else if (vr < BFM_VR_IN) {
        double dx[BFM_NX];
        bfm_derivatives(m, m->t, m->x, m->in, dx);
        *v = dx[vr - BFM_VR_DER];
    } else if (vr < BFM_VR_OUT) {
        *v = m->in[vr - BFM_VR_IN];
    } else if (vr < BFM_VR_PAR) {
        double out[BFM_NO];
        bfm_outputs(m, m->t, m->x, m->in, out);
        *v = out[vr - BFM_VR_OUT];
    } else if (vr < BFM_VR_END) {
        *v = m->p[vr - BFM_VR_PAR];
    } else {
        return 0;
    }
    return 1;
}

/* Sets variable vr: 1, or 0 with the message set (no such variable, or not settable now). Where: states before
   initialisation ends (their start values), inputs at any time, fixed parameters before initialisation ends,
   tunable ones also later (bfm_param_tunable). */
static int bfm_set(bfm_model *m, unsigned vr, double v, const char *fn)
{
    const int early = m->phase == BFM_INSTANTIATED || m->phase == BFM_INITIALIZING;
    if (vr >= BFM_VR_END) {
        snprintf(m->message, sizeof m->message, "%s: value reference %u is not a variable of this FMU (0..%d)", fn,
                 vr, BFM_VR_END - 1);
        return 0;
    }
    if (!isfinite(v)) {
        snprintf(m->message, sizeof m->message, "%s: value reference %u: the value must be finite, got %g", fn, vr, v);
        return 0;
    }
    if (vr < BFM_NX && early && vr < BFM_NY) {
        m->x[vr] = v;
    } else if (vr >= BFM_VR_IN && vr < BFM_VR_OUT) {
        m->in[vr - BFM_VR_IN] = v;
        m->din[vr - BFM_VR_IN] = 0.0; /* a new value holds until derivatives are given again */
    } else if (vr >= BFM_VR_PAR && (early || bfm_param_tunable[vr - BFM_VR_PAR])) {
        const int k = vr - BFM_VR_PAR;
        m->p[k] = v;
        if (!early && !bfm_scene_program(m)) return 0;
        m->prog_valid = 0; /* the next step's program is another (a rollback where the loop is ahead) */
    } else {
        snprintf(m->message, sizeof m->message, "%s: value reference %u cannot be set %s", fn, vr,
                 vr < BFM_NX ? "after initialisation (a state: give its start value before)"
                 : vr < BFM_VR_IN ? "(a derivative is computed)"
                 : vr < BFM_VR_PAR ? "(an output is computed)" : "after initialisation (a fixed parameter)");
        return 0;
    }
    return 1;
}

#endif /* BEAMFMU_MODEL_H */
