/* ---- beamgen: the compiled time loops, for the kernel of this translation unit ----
 *
 * A kernel's C source defines BEAMGEN_PREFIX, and BEAMGEN_FIXED_STATES where its state count is fixed, then its
 * functions BG(rhs), BG(jac), BG(out), BG(energy) (and, optionally, the vector stage function BG(rhs_stages) with
 * BEAMGEN_HAVE_RHS_STAGES and BEAMGEN_RHS_STAGES_WORK), and includes this header last. It adds
 *
 *   void BG(motion)(double t, const double *motion, double *u)  the inputs u(t) of a motion program
 *   void BG(sample)(n, n_rows, t, y_rows, motion, par, out_rows, energy_rows)
 *                                                               the output columns of a run's rows, in one call
 *   int  BG(integrate)(int n, BEAMGEN_LOOP_ARGS)                 Radau IIA (order 5), beamgen_radau5.h
 *   int  BG(integrate_resume)(int n, BEAMGEN_LOOP_ARGS, beamgen_resume *)  the same, going on from the call before
 *   int  BG(rodas_integrate)(int n, BEAMGEN_LOOP_ARGS)           Rodas5P, beamgen_rodas5p.h
 *   int  BG(batch)(...)                                          many runs of either loop in one call, each
 *                                                               reduced to a sweep's row, beamgen_batch.h
 *
 * with the contract of beamgen_loop.h. Compile with this folder on the include path (-I generator/runtime/c).
 *
 * By default the time loops are compiled here, in this translation unit: a complete library from one file. With
 * BEAMGEN_LOOPS_EXTERN they are not: the library is linked with the loop objects of beamgen_loops.h, compiled once
 * for every kernel of the same state count (generator/runtime/build.py caches them), and this header gives them
 * the kernel's functions under their names (hidden, so each library keeps its own). The loops' machine code and so
 * their results are the same either way; a kernel's compile is then its own functions alone.
 */
#ifndef BEAMGEN_INTEGRATORS_H
#define BEAMGEN_INTEGRATORS_H
#include "beamgen_support.h"
#include "beamgen_motion.h"
#ifdef BEAMGEN_LOOPS_EXTERN
#if !defined(__GNUC__)
#error "BEAMGEN_LOOPS_EXTERN needs GNU C (aliases, hidden visibility): compile without it"
#endif
#include "beamgen_loop.h"
/* The kernel's functions under the names the loop objects call (BL(rhs) is BG(rhs) of beamgen_loops.h) */
extern __typeof__(BG(rhs)) BL(rhs) __attribute__((alias(BEAMGEN_STR(BG(rhs))))) BEAMGEN_HIDDEN;
extern __typeof__(BG(jac)) BL(jac) __attribute__((alias(BEAMGEN_STR(BG(jac))))) BEAMGEN_HIDDEN;
#ifdef BEAMGEN_HAVE_RHS_STAGES
BEAMGEN_HIDDEN const beamgen_stages BL(stages) = {BG(rhs_stages), BEAMGEN_RHS_STAGES_WORK};
#else
BEAMGEN_HIDDEN const beamgen_stages BL(stages) = {0, 0};
#endif
BEAMGEN_EXTERN_ENTRY(radau5_run, integrate)
BEAMGEN_RESUME_ENTRY(radau5_run, integrate_resume)
BEAMGEN_EXTERN_ENTRY(rodas5p_run, rodas_integrate)
#else
#include "beamgen_radau5.h"
#include "beamgen_rodas5p.h"
#endif

/* The entries of a kernel's out: u1, u2 (a 3-D kernel defines 4: u1, u2, u3, phi) */
#ifndef BEAMGEN_OUTPUTS
#define BEAMGEN_OUTPUTS 2
#endif

/* The inputs u = [omega3, omega3_dot, v1, v2, v1_dot, v2_dot, v3, v3_dot] at t (for callers outside the loops) */
void BG(motion)(double t, const double *motion, double *u)
{
    beamgen_motion_eval(t, motion, u, (double *)0);
}

/* The output columns of a run's state rows (row-major n_rows x n): out_rows[k] = BG(out)(y_k, u(t_k)) (2 per
   row) and, where energy_rows is not null, BG(energy) (3 per row). One call per run: from Python, a call per row
   cost six times the whole integration at the paper's counts. */
void BG(sample)(int n, int n_rows, const double *t, const double *y_rows, const double *motion, const double *par,
                double *out_rows, double *energy_rows)
{
    beamgen_motion mo;
    double u[BEAMGEN_INPUTS];
    beamgen_motion_init(&mo, motion);
    for (int k = 0; k < n_rows; ++k) {
        const double *y = y_rows + (size_t)k * (size_t)n;
        beamgen_motion_at(&mo, t[k], u, (double *)0);
        BG(out)(y, u, par, out_rows + BEAMGEN_OUTPUTS * (size_t)k);
        if (energy_rows) BG(energy)(y, u, par, energy_rows + 3 * (size_t)k);
    }
}

#include "beamgen_batch.h" /* after BG(sample), which it calls */

#endif /* BEAMGEN_INTEGRATORS_H */
