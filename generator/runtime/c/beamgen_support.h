/* ---- beamgen: compiler support shared by the kernels and the compiled time loops ----
 *
 * A kernel translation unit defines BEAMGEN_PREFIX (its function-name prefix, e.g. bg_mixed_5_5_5_5) before it
 * includes this header; BG(name) then spells <prefix>_name, the names of docs/architecture.md's kernel contract.
 * BL(name) spells the names of the time loops' builds: the kernel's own with the loops in its translation unit
 * (the default), those of the loop objects (beamgen_loops.h) with BEAMGEN_LOOPS_EXTERN or BEAMGEN_LOOPS_OBJECT.
 * Headers in this folder are hand-written C99 (GNU C extensions where available, plain C99 without).
 *
 * BEAMGEN_INLINE   always-inline helpers, so the fixed-size copy of a step loop sees constant sizes.
 * BEAMGEN_NOINLINE code that runs once per integration (argument checks): kept out of the step loops.
 * beamgen_v4d      four doubles in one vector (GCC/Clang vector extension).
 * BEAMGEN_AVX2     on x86-64 Linux with GCC: the attribute of a function built for AVX2, beside a baseline
 *                  build of each time loop; the entry point picks one when it is called. Target "avx2" does
 *                  not enable FMA, so both builds do the same IEEE operations. With it, the Radau stages are
 *                  evaluated in one vector call (BG(rhs_stages); define BEAMGEN_NO_STAGES to keep them
 *                  scalar). Define BEAMGEN_NO_AVX2 for the baseline build alone, BEAMGEN_AVX2_ONLY for the AVX2
 *                  build alone (of the loops and of BEAMGEN_HOT: a library for CPUs with AVX2, which
 *                  generator/runtime/build.py builds on such a machine).
 * BEAMGEN_HOT      the kernel functions the time loops call at every stage (rhs, jac): built twice, for the
 *                  baseline ISA and for AVX2 (`target_clones`; the loader picks one for the CPU), or for AVX2
 *                  alone with BEAMGEN_AVX2_ONLY. Again no FMA, so both give the same bits; the AVX2 build's
 *                  three-operand instructions drop the register copies of the baseline's (Rodas5P 0.95x the time
 *                  at the default counts; compiling takes 25 % longer).
 * BEAMGEN_LOOP_OPT the AVX2 builds of the time loops at -O3 under GCC: it peels and unrolls their short loops of
 *                  fixed trip count (8 % faster Rodas5P, 10 % faster Radau at the default counts, measured side
 *                  by side), with the same operations, so the same results bit for bit. The baseline builds at
 *                  -O3 would add 1 s of compile time, and the kernel functions stay at the command line's level.
 *                  (It doubles the compile of the Radau loop's AVX2 object; at -O2 that loop took 1.17x the time
 *                  per step, measured side by side with the loop objects of beamgen_loops.h.)
 * BEAMGEN_HIDDEN   a name that stays inside its shared library: the loop objects' and the names they call.
 */
#ifndef BEAMGEN_SUPPORT_H
#define BEAMGEN_SUPPORT_H

#define BEAMGEN_CAT_(a, b) a##_##b
#define BEAMGEN_CAT(a, b) BEAMGEN_CAT_(a, b)
#define BEAMGEN_STR_(x) #x
#define BEAMGEN_STR(x) BEAMGEN_STR_(x)
/* The prefix of a loop object's names (beamgen_loops.h): one per state count, so that a kernel linked with the
   loops of another state count fails to link instead of running them */
#ifdef BEAMGEN_FIXED_STATES
#define BEAMGEN_LOOPS_NAME BEAMGEN_CAT(beamgen_loops_n, BEAMGEN_FIXED_STATES)
#else
#define BEAMGEN_LOOPS_NAME beamgen_loops_any
#endif
#if defined(BEAMGEN_LOOPS_OBJECT) && !defined(BEAMGEN_PREFIX)
#define BEAMGEN_PREFIX BEAMGEN_LOOPS_NAME
#endif
#ifndef BEAMGEN_PREFIX
#error "define BEAMGEN_PREFIX (the kernel's function-name prefix) before including beamgen_support.h"
#endif
#define BG(name) BEAMGEN_CAT(BEAMGEN_PREFIX, name)
/* BL(name): the builds of the time loops, the kernel's own (static) in an all-in-one translation unit, those of the
   linked loop objects (hidden) with BEAMGEN_LOOPS_EXTERN or BEAMGEN_LOOPS_OBJECT */
#if defined(BEAMGEN_LOOPS_EXTERN) || defined(BEAMGEN_LOOPS_OBJECT)
#define BL(name) BEAMGEN_CAT(BEAMGEN_LOOPS_NAME, name)
#else
#define BL(name) BG(name)
#endif

#if defined(__GNUC__)
#define BEAMGEN_INLINE static inline __attribute__((always_inline))
#define BEAMGEN_NOINLINE static __attribute__((noinline))
#define BEAMGEN_HIDDEN __attribute__((visibility("hidden")))
#define BEAMGEN_HAVE_V4D 1
typedef double beamgen_v4d __attribute__((vector_size(32)));
#else
#define BEAMGEN_INLINE static inline
#define BEAMGEN_NOINLINE static
#define BEAMGEN_HIDDEN
typedef double beamgen_v4d; /* a placeholder for pointer types: vector code is compiled only with the extension */
#endif
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 6 && defined(__x86_64__) && defined(__linux__) \
    && !defined(BEAMGEN_NO_AVX2)
#define BEAMGEN_AVX2 __attribute__((target("avx2")))
#ifdef BEAMGEN_AVX2_ONLY
#define BEAMGEN_HOT BEAMGEN_AVX2
#else
#define BEAMGEN_HOT __attribute__((target_clones("avx2", "default")))
#endif
#else
#define BEAMGEN_HOT
#endif
#if defined(__GNUC__) && !defined(__clang__) && !defined(__OPTIMIZE_SIZE__)
#define BEAMGEN_LOOP_OPT __attribute__((optimize("O3")))
#else
#define BEAMGEN_LOOP_OPT
#endif

#endif /* BEAMGEN_SUPPORT_H */
