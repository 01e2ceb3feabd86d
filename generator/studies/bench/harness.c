/* beamgen bench: ns per call of a kernel's rhs and jac, called from a C loop (python -m generator bench --kernels).
 * Compiled beside the kernel (its own translation unit, the same flags) with -DKERNEL_RHS=<prefix>_rhs and
 * -DKERNEL_JAC=<prefix>_jac. */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
void KERNEL_RHS(const double *y, const double *u, const double *par, double *out);
void KERNEL_JAC(const double *y, const double *u, const double *par, double *out);
/* thread CPU time: on a shared machine, time spent waiting for a core is not the kernel's cost */
static double now(void) { struct timespec ts; clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts); return ts.tv_sec + 1e-9 * ts.tv_nsec; }
static int cmp(const void *a, const void *b) { double x = *(const double *)a, y = *(const double *)b; return (x > y) - (x < y); }
/* usage: harness FILE NSTATES NPAR REPEATS [NINPUTS]: FILE holds y (NSTATES), u (NINPUTS: 6, a 3-D kernel's 8),
   par (NPAR) as doubles */
int main(int argc, char **argv) {
    int n = atoi(argv[2]), np = atoi(argv[3]), reps = atoi(argv[4]), nu = argc > 5 ? atoi(argv[5]) : 6;
    double *buf = malloc(sizeof(double) * (n + nu + np)), *out = malloc(sizeof(double) * n * n), sink = 0.0, t[64];
    FILE *fh = fopen(argv[1], "rb");
    if (!fh || fread(buf, sizeof(double), n + nu + np, fh) != (size_t)(n + nu + np)) return 1;
    fclose(fh);
    for (int which = 0; which < 2; which++) {
        long iters = 1;
        for (;;) { /* calibrate: about 20 ms per repeat */
            double t0 = now();
            for (long k = 0; k < iters; k++) { buf[0] += 1e-300; if (which) KERNEL_JAC(buf, buf + n, buf + n + nu, out); else KERNEL_RHS(buf, buf + n, buf + n + nu, out); sink += out[0]; }
            if (now() - t0 > 0.02) break;
            iters *= 2;
        }
        for (int r = 0; r < reps && r < 64; r++) {
            double t0 = now();
            for (long k = 0; k < iters; k++) { buf[0] += 1e-300; if (which) KERNEL_JAC(buf, buf + n, buf + n + nu, out); else KERNEL_RHS(buf, buf + n, buf + n + nu, out); sink += out[0]; }
            t[r] = (now() - t0) / iters;
        }
        qsort(t, reps, sizeof(double), cmp);
        printf("%s %.6g\n", which ? "jac_ns" : "rhs_ns", 1e9 * t[reps / 2]);
    }
    fprintf(stderr, "sink %g\n", sink);
    return 0;
}
