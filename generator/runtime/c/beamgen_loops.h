/* ---- beamgen: one build of one time loop, compiled once and linked into every kernel of its state count ----
 *
 * The loops depend on a kernel only through its state count and the functions they call, so
 * generator/runtime/build.py compiles each (loop, ISA build, state count) once, as an object in its cache, and
 * links it into each kernel library of that count (a kernel compiled with BEAMGEN_LOOPS_EXTERN,
 * beamgen_integrators.h). The translation unit it writes defines
 *
 *   BEAMGEN_FIXED_STATES   the state count (undefined: any, as a tables kernel's loops)
 *   BEAMGEN_LOOP_RADAU5 or BEAMGEN_LOOP_RODAS5P   the loop
 *   BEAMGEN_LOOP_AVX2      for the AVX2 build (empty without BEAMGEN_AVX2), else the baseline build
 *   BEAMGEN_NO_AVX2        where the kernel defines it
 *
 * and includes this header. The object defines BL(radau5_run_base) (or _avx2, or rodas5p_run), hidden, and calls
 * BG(rhs), BG(jac) and the stage function in BG(stages), which the kernel's library defines (all BEAMGEN_LOOPS_NAME,
 * e.g. beamgen_loops_n_20_rhs). Its names are hidden, so each library has its own copy and the kernels' do not meet.
 */
#ifndef BEAMGEN_LOOPS_H
#define BEAMGEN_LOOPS_H
#define BEAMGEN_LOOPS_OBJECT 1
#include <math.h>
#include "beamgen_support.h"
#if defined(BEAMGEN_AVX2) && !defined(BEAMGEN_NO_STAGES)
#define BEAMGEN_HAVE_RHS_STAGES 1 /* in the AVX2 build, where the kernel has one: BG(stages) says */
#endif
BEAMGEN_HIDDEN void BG(rhs)(const double *restrict y, const double *restrict u, const double *restrict par,
                            double *restrict out);
BEAMGEN_HIDDEN void BG(jac)(const double *restrict y, const double *restrict u, const double *restrict par,
                            double *restrict out);
#include "beamgen_loop.h"
BEAMGEN_HIDDEN extern const beamgen_stages BG(stages);

#if defined(BEAMGEN_LOOP_AVX2) && !defined(BEAMGEN_AVX2)
typedef int beamgen_no_avx2_build; /* no AVX2 build with this compiler or these flags: an empty object */
#elif defined(BEAMGEN_LOOP_RADAU5)
#include "beamgen_radau5.h"
#elif defined(BEAMGEN_LOOP_RODAS5P)
#include "beamgen_rodas5p.h"
#else
#error "define BEAMGEN_LOOP_RADAU5 or BEAMGEN_LOOP_RODAS5P before including beamgen_loops.h"
#endif

#endif /* BEAMGEN_LOOPS_H */
