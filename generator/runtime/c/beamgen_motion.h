/* ---- beamgen: the prescribed motion of frame A and of the root, evaluated from a motion program ----
 *
 * Every motion profile (Eq. 42's spin-up and the others) is written once, in generator/model/motion.py, which
 * compiles it into a motion program: a flat array of doubles that this header and motion.py's own evaluator
 * read with the same operations in the same order (the two agree bit for bit: tests/model/test_motion.py).
 *
 *   mp[0]  format (BEAMGEN_MOTION_FORMAT)       mp[1]  length of the program (doubles)
 *   mp[2], mp[3]  gx, gy: a uniform acceleration field (gravity) in the inertial frame, m/s^2
 *   mp[4]  offset of the channel theta (the angle of frame A, rad); mp[5], mp[6]: offsets of the channels
 *          X, Y (the root's position in the inertial frame, m), 0 where the root does not translate
 *   mp[7]  the hub radius r (m): the root sits at r a1 from the spin axis
 *   mp[8]  gz: the field's component along the spin axis a3 (the 3-D beam's inputs v3 = 0, v3_dot = -gz)
 *   mp[9]  format 4 only (BEAMGEN_MOTION_FORMAT_Z, header of 10): the offset of the channel Z, the root's position
 *          along a3 (m). a3 does not turn, so v3 = Z' and v3_dot = Z'' - gz. A program without a Z channel is
 *          format 3, header 9 (every planar scene's, byte for byte as before the Z channel)
 *   channel at o:  mp[o] = S segments; mp[o+1 .. o+S] their start times (non-decreasing; before the first
 *          start the first segment applies); mp[o+S+1 .. o+2S] the offsets of their records
 *   record at r:   mp[r] origin t0, mp[r+1] P polynomial coefficients (1..8), mp[r+2] K sinusoids (0..4),
 *          mp[r+3 ..] c_0 .. c_{P-1}, then the coefficients of the first, second and third derivative of the
 *          polynomial (P-1, P-2 and P-3 of them, none where that is below 1), then K triples (a, b, w): with
 *          tau = t - t0, f(t) = sum_j c_j tau^j + sum_k (a_k sin(w_k tau) + b_k cos(w_k tau))
 *
 * The kernel inputs (docs/architecture.md) follow from the channels: omega3 = theta', omega3_dot = theta'';
 * v = R^T X' (the root's velocity in frame A, Eq. 2) and dv/dt = R^T (X'' - g) + omega3 (v2, -v1), so that the
 * combinations the equations contain, dv1/dt - omega3 v2 and dv2/dt + omega3 v1, are the frame-A components of
 * the root's acceleration relative to the field: a uniform field acts as the opposite acceleration of the root.
 * A hub radius adds the root's velocity omega3 x r a1 = omega3 r a2: v2 += r omega3, dv2/dt += r omega3_dot.
 */
#ifndef BEAMGEN_MOTION_H
#define BEAMGEN_MOTION_H
#include <math.h>
#include <stddef.h>

#define BEAMGEN_MOTION_FORMAT 3
#define BEAMGEN_MOTION_HEADER 9
#define BEAMGEN_MOTION_FORMAT_Z 4
#define BEAMGEN_MOTION_HEADER_Z 10
/* the inputs u of every kernel: a planar kernel reads the first six (docs/architecture.md) */
#define BEAMGEN_INPUTS 8
#define BEAMGEN_MOTION_MAX_POLY 8
#define BEAMGEN_MOTION_MAX_TRIG 4

/* A channel's segment in use: the time range it covers and its record, decoded once. A loop keeps one per
   channel (beamgen_motion below) and reads the program again only when t leaves the range, so the evaluation
   is a plain function of (t, program): the cache changes no operation. */
typedef struct {
    double lo, hi;   /* the segment applies for lo <= t < hi */
    const double *c; /* its coefficients: P polynomial ones, then K triples */
    double origin;
    int P, K;
} beamgen_segment;

/* The segment of the channel at offset o that holds t (the first before them all) */
BEAMGEN_INLINE void beamgen_find_segment(const double *mp, int o, double t, beamgen_segment *seg)
{
    const int S = (int)mp[o];
    const double *start = mp + o + 1;
    int lo = 0, hi = S - 1; /* the last segment that starts at or before t */
    while (lo < hi) {
        const int mid = (lo + hi + 1) / 2;
        if (start[mid] <= t)
            lo = mid;
        else
            hi = mid - 1;
    }
    const double *r = mp + (size_t)mp[o + 1 + S + lo];
    seg->lo = lo == 0 ? -INFINITY : start[lo];
    seg->hi = lo + 1 < S ? start[lo + 1] : INFINITY;
    seg->origin = r[0];
    seg->P = (int)r[1];
    seg->K = (int)r[2];
    seg->c = r + 3;
}

BEAMGEN_INLINE double beamgen_horner(const double *c, int n, double tau)
{
    double r = 0.0;
    for (int j = n - 1; j >= 0; --j) r = r * tau + c[j];
    return r;
}

/* d[0..3]: the channel and its first three time derivatives at t, from its segment. The record holds the
   coefficients of f and of its derivatives (rows of P, P-1, P-2, P-3 numbers), so each derivative is a short
   Horner chain of its own, and the chains overlap. need0: whether f itself is wanted; nd: the highest derivative
   wanted (2 or 3). */
BEAMGEN_INLINE void beamgen_channel_eval(const beamgen_segment *seg, double t, int need0, int nd, double *d)
{
    const double tau = t - seg->origin;
    const int P = seg->P;
    const double *row = seg->c;
    double d0 = 0.0, d1, d2, d3 = 0.0;
    if (need0) d0 = beamgen_horner(row, P, tau);
    row += P;
    d1 = beamgen_horner(row, P - 1, tau);
    row += P > 1 ? P - 1 : 0;
    d2 = beamgen_horner(row, P - 2, tau);
    row += P > 2 ? P - 2 : 0;
    if (nd >= 3) d3 = beamgen_horner(row, P - 3, tau);
    row += P > 3 ? P - 3 : 0;
    const double *s = row;
    for (int k = 0; k < seg->K; ++k, s += 3) {
        const double a = s[0], b = s[1], w = s[2];
        const double sn = sin(w * tau), cs = cos(w * tau);
        const double e0 = a * sn + b * cs, e1 = a * cs - b * sn;
        d0 += e0;
        d1 += w * e1;
        d2 -= (w * w) * e0;
        if (nd >= 3) d3 -= (w * w * w) * e1;
    }
    d[0] = d0;
    d[1] = d1;
    d[2] = d2;
    d[3] = d3;
}

/* The prescribed motion of one integration: the program and the segment in use of each channel */
typedef struct {
    const double *mp;
    beamgen_segment theta, X, Y, Z;
    int o_theta, ox, oy, oz, base; /* base: the root translates in the plane or sits off the axis, or a field acts */
    double gx, gy, gz, hub;
} beamgen_motion;

BEAMGEN_INLINE void beamgen_motion_init(beamgen_motion *m, const double *mp)
{
    m->mp = mp;
    m->o_theta = (int)mp[4];
    m->ox = (int)mp[5];
    m->oy = (int)mp[6];
    m->oz = mp[0] == BEAMGEN_MOTION_FORMAT_Z ? (int)mp[9] : 0;
    m->gx = mp[2];
    m->gy = mp[3];
    m->hub = mp[7];
    m->gz = mp[8];
    m->base = m->ox != 0 || m->oy != 0 || m->gx != 0.0 || m->gy != 0.0 || m->hub != 0.0;
    const beamgen_segment none = {NAN, NAN, NULL, 0.0, 0, 0}; /* an empty range: found on first use */
    m->theta = m->X = m->Y = m->Z = none;
}

BEAMGEN_INLINE void beamgen_channel_at(const double *mp, int o, beamgen_segment *seg, double t, int need0, int nd,
                                      double *d)
{
    if (!(t >= seg->lo && t < seg->hi)) beamgen_find_segment(mp, o, t, seg);
    beamgen_channel_eval(seg, t, need0, nd, d);
}

#ifdef BEAMGEN_DRIVEN
/* A driven hub's kernel (beamgen_driven.h) turns the base into frame A with its own angle, a state: its inputs
   are the program's channels as they stand, ud = [drive channel, its rate, X', Y', X'' - gx, Y'' - gy, Z',
   Z'' - gz] (the drive channel: the integral of the torque profile, or the PD controller's reference angle) */
BEAMGEN_INLINE void beamgen_driven_motion_at(beamgen_motion *m, double t, double *u, double *udot)
{
    double th[4], X[4] = {0.0, 0.0, 0.0, 0.0}, Y[4] = {0.0, 0.0, 0.0, 0.0}, Z[4] = {0.0, 0.0, 0.0, 0.0};
    const int nd = udot ? 3 : 2;
    beamgen_channel_at(m->mp, m->o_theta, &m->theta, t, 1, nd, th);
    if (m->ox) beamgen_channel_at(m->mp, m->ox, &m->X, t, 0, nd, X);
    if (m->oy) beamgen_channel_at(m->mp, m->oy, &m->Y, t, 0, nd, Y);
    if (m->oz) beamgen_channel_at(m->mp, m->oz, &m->Z, t, 0, nd, Z);
    u[0] = th[0];
    u[1] = th[1];
    u[2] = X[1];
    u[3] = Y[1];
    u[4] = X[2] - m->gx;
    u[5] = Y[2] - m->gy;
    u[6] = Z[1];
    u[7] = Z[2] - m->gz;
    if (udot) {
        udot[0] = th[1];
        udot[1] = th[2];
        udot[2] = X[2];
        udot[3] = Y[2];
        udot[4] = X[3];
        udot[5] = Y[3];
        udot[6] = Z[2];
        udot[7] = Z[3];
    }
}
#endif

/* u = [omega3, omega3_dot, v1, v2, v1_dot, v2_dot, v3, v3_dot] at t, and, unless udot is NULL, du/dt */
BEAMGEN_INLINE void beamgen_motion_at(beamgen_motion *m, double t, double *u, double *udot)
{
#ifdef BEAMGEN_DRIVEN
    beamgen_driven_motion_at(m, t, u, udot);
    return;
#endif
    double th[4];
    const int nd = udot ? 3 : 2;
    beamgen_channel_at(m->mp, m->o_theta, &m->theta, t, m->base, nd, th); /* theta itself: to rotate the root's */
    u[0] = th[1];
    u[1] = th[2];
    u[2] = u[3] = u[4] = u[5] = u[6] = 0.0;
    u[7] = m->gz != 0.0 ? -m->gz : 0.0; /* the field along a3 acts as the opposite acceleration of the root (a3 does not turn) */
    if (udot) {
        udot[0] = th[2];
        udot[1] = th[3];
        udot[2] = udot[3] = udot[4] = udot[5] = udot[6] = udot[7] = 0.0;
    }
    if (m->oz) { /* a3 does not turn: v3 = Z', v3_dot = Z'' - gz, their rates Z'' and Z(3) */
        double Z[4];
        beamgen_channel_at(m->mp, m->oz, &m->Z, t, 0, nd, Z);
        u[6] = Z[1];
        u[7] = Z[2] - m->gz;
        if (udot) {
            udot[6] = Z[2];
            udot[7] = Z[3];
        }
    }
    if (!m->base) return;
    double X[4] = {0.0, 0.0, 0.0, 0.0}, Y[4] = {0.0, 0.0, 0.0, 0.0};
    if (m->ox) beamgen_channel_at(m->mp, m->ox, &m->X, t, 0, nd, X);
    if (m->oy) beamgen_channel_at(m->mp, m->oy, &m->Y, t, 0, nd, Y);
    const double c = cos(th[0]), s = sin(th[0]), w = th[1], wd = th[2], r = m->hub;
    const double v1 = c * X[1] + s * Y[1], v2 = c * Y[1] - s * X[1];
    const double ax = X[2] - m->gx, ay = Y[2] - m->gy;
    const double a1 = c * ax + s * ay, a2 = c * ay - s * ax;
    u[2] = v1;
    u[3] = v2 + r * w;
    u[4] = a1 + w * v2;
    u[5] = (a2 - w * v1) + r * wd;
    if (udot) { /* v's own rates hold no field: the field enters u[4], u[5] alone */
        const double j1 = c * X[3] + s * Y[3], j2 = c * Y[3] - s * X[3];
        const double v1d = (c * X[2] + s * Y[2]) + w * v2, v2d = (c * Y[2] - s * X[2]) - w * v1;
        udot[2] = v1d;
        udot[3] = v2d + r * wd;
        udot[4] = (j1 + w * a2) + wd * v2 + w * v2d;
        udot[5] = ((j2 - w * a1) - wd * v1 - w * v1d) + r * th[3];
    }
}

/* The same for one evaluation with no motion of the caller's (the program is read each time) */
BEAMGEN_INLINE void beamgen_motion_eval(double t, const double *mp, double *u, double *udot)
{
    beamgen_motion m;
    beamgen_motion_init(&m, mp);
    beamgen_motion_at(&m, t, u, udot);
}

BEAMGEN_NOINLINE int beamgen_channel_valid(const double *mp, int len, int o)
{
    const int header = mp[0] == BEAMGEN_MOTION_FORMAT_Z ? BEAMGEN_MOTION_HEADER_Z : BEAMGEN_MOTION_HEADER;
    if (o < header || o >= len) return 0;
    const double S_ = mp[o];
    if (!(S_ >= 1.0 && S_ <= 1e6) || S_ != (int)S_ || o + 1 + 2 * (int)S_ > len) return 0;
    const int S = (int)S_;
    for (int k = 0; k < S; ++k) {
        const double st = mp[o + 1 + k], ro = mp[o + 1 + S + k];
        if (isnan(st) || (k > 0 && st < mp[o + k])) return 0;
        if (!(ro >= header && ro < len) || ro != (int)ro) return 0;
        const int r = (int)ro;
        if (r + 3 > len || !isfinite(mp[r])) return 0;
        const double P = mp[r + 1], K = mp[r + 2];
        if (!(P >= 1.0 && P <= BEAMGEN_MOTION_MAX_POLY) || P != (int)P) return 0;
        if (!(K >= 0.0 && K <= BEAMGEN_MOTION_MAX_TRIG) || K != (int)K) return 0;
        const int p = (int)P;
        const int end = r + 3 + p + (p > 1 ? p - 1 : 0) + (p > 2 ? p - 2 : 0) + (p > 3 ? p - 3 : 0) + 3 * (int)K;
        if (end > len) return 0;
        for (int i = r + 3; i < end; ++i)
            if (!isfinite(mp[i])) return 0;
    }
    return 1;
}

/* 1 if mp is a well-formed motion program (checked once per integration, before the loop starts). Not inlined:
   inlined into both loops' builds it grew them enough to slow their step (6 %, side by side). */
BEAMGEN_NOINLINE int beamgen_motion_valid(const double *mp)
{
    if (!mp || (mp[0] != BEAMGEN_MOTION_FORMAT && mp[0] != BEAMGEN_MOTION_FORMAT_Z)) return 0;
    const int z = mp[0] == BEAMGEN_MOTION_FORMAT_Z;
    const int header = z ? BEAMGEN_MOTION_HEADER_Z : BEAMGEN_MOTION_HEADER;
    if (!(mp[1] >= header && mp[1] <= 1e8) || mp[1] != (int)mp[1]) return 0;
    const int len = (int)mp[1];
    if (!isfinite(mp[2]) || !isfinite(mp[3]) || !isfinite(mp[7]) || !isfinite(mp[8])) return 0;
    for (int c = 4; c <= (z ? 9 : 6); ++c) { /* theta always; X, Y and Z where present (offset 0: absent) */
        if (c == 7 || c == 8) continue; /* the hub radius and gz */
        const double o = mp[c];
        if (c > 4 && o == 0.0) continue;
        if (!(o >= header && o < len) || o != (int)o || !beamgen_channel_valid(mp, len, (int)o)) return 0;
    }
    return 1;
}

#endif /* BEAMGEN_MOTION_H */
