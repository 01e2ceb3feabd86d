/* The FMI 2.0 calls of tests/fmu/test_sanitized.py, linked with an FMU's own sources and built with the address and
 * undefined-behaviour sanitizers: two co-simulation instances in one process, one driven; a bad value reference and
 * a step before initialisation (fmi2Error, a logged message, no crash); reset and a second run (the same bits);
 * terminate and free; a model-exchange instance with its derivatives and a directional derivative.
 * argv: GUID, the value references of u2, of hub.omega_dot and of der(q1_1_dot), the number of states. Prints "ok"
 * and exits 0. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

static int logged = 0;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    (void)env, (void)name, (void)status, (void)category;
    va_list ap;
    va_start(ap, message);
    char text[512];
    vsnprintf(text, sizeof text, message, ap);
    va_end(ap);
    ++logged;
    fprintf(stderr, "logged: %s\n", text);
}

#define CHECK(cond)                                                                                            \
    do {                                                                                                       \
        if (!(cond)) {                                                                                         \
            fprintf(stderr, "failed: %s (line %d)\n", #cond, __LINE__);                                        \
            return 1;                                                                                          \
        }                                                                                                      \
    } while (0)

static int start(fmi2Component c)
{
    return fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) == fmi2OK
           && fmi2EnterInitializationMode(c) == fmi2OK && fmi2ExitInitializationMode(c) == fmi2OK;
}

int main(int argc, char **argv)
{
    if (argc != 6) return 2;
    const char *guid = argv[1];
    const fmi2ValueReference vr_u2 = (fmi2ValueReference)atoi(argv[2]), vr_in = (fmi2ValueReference)atoi(argv[3]);
    const fmi2ValueReference vr_acc = (fmi2ValueReference)atoi(argv[4]);
    const size_t nx = (size_t)atoi(argv[5]);
    const fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component a = fmi2Instantiate("a", fmi2CoSimulation, guid, "", &cb, fmi2False, fmi2False);
    fmi2Component b = fmi2Instantiate("b", fmi2CoSimulation, guid, "", &cb, fmi2False, fmi2False);
    CHECK(a && b);
    CHECK(fmi2Instantiate("c", fmi2CoSimulation, "{not-this-fmu}", "", &cb, fmi2False, fmi2False) == NULL);
    int before = logged;
    CHECK(fmi2DoStep(a, 0.0, 0.01, fmi2True) == fmi2Error && logged == before + 1);
    CHECK(start(a) && start(b));
    double first[100], second[100], value;
    const double drive = 0.5, slope = 0.1;
    const fmi2Integer order = 1;
    for (int k = 0; k < 100; ++k) {
        /* b's drive: held (the loop looks ahead), changed at 0.5 s (a rollback), then a ramp from 0.7 s: the input
           derivative, and the value on the ramp at each point (the ramp holds: look-ahead again) */
        const double held = k < 50 ? drive : 0.5 * drive, ramp = held + slope * (0.01 * k - 0.7);
        CHECK(fmi2SetReal(b, &vr_in, 1, k < 70 ? &held : &ramp) == fmi2OK);
        if (k >= 70) CHECK(fmi2SetRealInputDerivatives(b, &vr_in, 1, &order, &slope) == fmi2OK);
        CHECK(fmi2DoStep(a, 0.01 * k, 0.01, fmi2True) == fmi2OK && fmi2DoStep(b, 0.01 * k, 0.01, fmi2True) == fmi2OK);
        CHECK(fmi2GetReal(a, &vr_u2, 1, &first[k]) == fmi2OK);
    }
    const fmi2ValueReference bad = 123456;
    before = logged;
    CHECK(fmi2GetReal(a, &bad, 1, &value) == fmi2Error && logged == before + 1);
    CHECK(fmi2SetReal(a, &bad, 1, &drive) == fmi2Error && logged == before + 2);
    CHECK(fmi2Reset(a) == fmi2OK && start(a));
    for (int k = 0; k < 100; ++k) {
        CHECK(fmi2DoStep(a, 0.01 * k, 0.01, fmi2True) == fmi2OK);
        CHECK(fmi2GetReal(a, &vr_u2, 1, &second[k]) == fmi2OK);
    }
    CHECK(memcmp(first, second, sizeof first) == 0);
    CHECK(fmi2Terminate(a) == fmi2OK && fmi2Terminate(b) == fmi2OK);
    fmi2FreeInstance(a);
    fmi2FreeInstance(b);

    fmi2Component m = fmi2Instantiate("m", fmi2ModelExchange, guid, "", &cb, fmi2False, fmi2False);
    CHECK(m && start(m) && fmi2EnterContinuousTimeMode(m) == fmi2OK);
    double *x = calloc(nx, sizeof *x), *dx = calloc(nx, sizeof *dx), seed = 1.0, jv = 0.0;
    CHECK(fmi2GetContinuousStates(m, x, nx) == fmi2OK && fmi2GetDerivatives(m, dx, nx) == fmi2OK);
    CHECK(fmi2GetDerivatives(m, dx, nx + 1) == fmi2Error);
    const fmi2ValueReference known = 0, unknown = vr_acc; /* d qdot_1 / d q_1 */
    CHECK(fmi2GetDirectionalDerivative(m, &unknown, 1, &known, 1, &seed, &jv) == fmi2OK);
    CHECK(jv < 0.0); /* the first bending mode's stiffness pulls back */
    free(x);
    free(dx);
    CHECK(fmi2Terminate(m) == fmi2OK);
    fmi2FreeInstance(m);
    printf("ok\n");
    return 0;
}
