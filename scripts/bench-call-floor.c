/* The floor of a master's cost per step (scripts/bench-orchestrator.py): a plain C loop
 * over the benchmark's two test FMUs, with the calls any master of that scenario must
 * make and nothing else (issue 20 names this anchor: "a plain C loop of set, step, get
 * at 12 to 16 ns"). No checks of FMI statuses beyond the one that stops the loop, no
 * variable lookup, no recording but a store of each row's four numbers into memory.
 *
 * Per step, in the orchestrator's order (cosim/src/master.rs): both instances step from
 * t_k, then the Gauss-Seidel exchange at t_{k+1} = (k + 1) h: the sine source into a.u,
 * a's outputs y, iy, by read and set into b's inputs u, iu, bu, b's y and x read, and
 * the row (t_{k+1}, a.y, b.y, b.x) stored. Ten FMI calls a step, as the orchestrator's.
 * The scenario's step (1 ms), its source (amplitude 1, 0.5 Hz) and the test FMU's GUID
 * are those of scenario() in bench-orchestrator.py and of
 * orchestrator/tests/fixtures/testfmu/modelDescription.xml.
 *
 *   cc -O2 -o floor bench-call-floor.c -ldl -lm
 *   ./floor TESTFMU.so STEPS      prints: <nanoseconds per step per FMU> <checksum>
 */
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

typedef void *Component;
typedef unsigned int Vr;
typedef struct {
    void (*logger)(void *, const char *, int, const char *, const char *, ...);
    void *(*allocate)(size_t, size_t);
    void (*free)(void *);
    void *step_finished;
    void *env;
} Callbacks;

typedef Component (*Instantiate)(const char *, int, const char *, const char *,
                                 const Callbacks *, int, int);
typedef int (*Setup)(Component, int, double, double, int, double);
typedef int (*Mode)(Component);
typedef int (*RealIo)(Component, const Vr *, size_t, double *);
typedef int (*IntIo)(Component, const Vr *, size_t, int *);
typedef int (*DoStep)(Component, double, double, int);

static void logger(void *env, const char *name, int status, const char *cat, const char *msg, ...) {
    (void)env; (void)cat;
    va_list ap;
    va_start(ap, msg);
    fprintf(stderr, "%s (status %d): ", name, status);
    vfprintf(stderr, msg, ap);
    fputc('\n', stderr);
    va_end(ap);
}

static void *need(void *lib, const char *name) {
    void *f = dlsym(lib, name);
    if (f == NULL) {
        fprintf(stderr, "bench-call-floor: %s not found: %s\n", name, dlerror());
        exit(2);
    }
    return f;
}

static double seconds(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s TESTFMU.so STEPS\n", argv[0]);
        return 2;
    }
    long steps = atol(argv[2]);
    if (steps <= 0) {
        fprintf(stderr, "bench-call-floor: STEPS must be a positive count, got %s\n", argv[2]);
        return 2;
    }
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (lib == NULL) {
        fprintf(stderr, "bench-call-floor: cannot load %s: %s\n", argv[1], dlerror());
        return 2;
    }
    Instantiate instantiate = (Instantiate)need(lib, "fmi2Instantiate");
    Setup setup = (Setup)need(lib, "fmi2SetupExperiment");
    Mode enter = (Mode)need(lib, "fmi2EnterInitializationMode");
    Mode exit_init = (Mode)need(lib, "fmi2ExitInitializationMode");
    RealIo get_real = (RealIo)need(lib, "fmi2GetReal");
    RealIo set_real = (RealIo)need(lib, "fmi2SetReal");
    IntIo get_int = (IntIo)need(lib, "fmi2GetInteger");
    IntIo set_int = (IntIo)need(lib, "fmi2SetInteger");
    IntIo get_bool = (IntIo)need(lib, "fmi2GetBoolean");
    IntIo set_bool = (IntIo)need(lib, "fmi2SetBoolean");
    DoStep do_step = (DoStep)need(lib, "fmi2DoStep");

    Callbacks cb = {logger, calloc, free, NULL, NULL};
    const char *guid = "{7e57f00d-0000-4000-8000-000000000001}";
    Component a = instantiate("a", 1, guid, "", &cb, 0, 0);
    Component b = instantiate("b", 1, guid, "", &cb, 0, 0);
    if (a == NULL || b == NULL) return 1;
    Component both[2] = {a, b};
    for (int i = 0; i < 2; i++) {
        if (setup(both[i], 0, 0.0, 0.0, 0, 0.0) || enter(both[i]) || exit_init(both[i])) return 1;
    }

    const double h = 1e-3, pi = 3.14159265358979323846;
    const Vr u = 0, y = 1, yx[2] = {1, 2};
    double *rows = malloc(sizeof(double) * 4 * (size_t)steps);
    if (rows == NULL) return 1;
    double t0 = seconds();
    for (long k = 0; k < steps; k++) {
        double t = (double)k * h, next = (double)(k + 1) * h, au, ay, bout[2];
        int iy, by, status = 0;
        status |= do_step(a, t, h, 1);
        status |= do_step(b, t, h, 1);
        au = sin(2.0 * pi * 0.5 * next);
        status |= set_real(a, &u, 1, &au);
        status |= get_real(a, &y, 1, &ay);
        status |= get_int(a, &y, 1, &iy);
        status |= get_bool(a, &y, 1, &by);
        status |= set_real(b, &u, 1, &ay);
        status |= set_int(b, &u, 1, &iy);
        status |= set_bool(b, &u, 1, &by);
        status |= get_real(b, yx, 2, bout);
        if (status) {
            fprintf(stderr, "bench-call-floor: an FMI call failed at step %ld\n", k);
            return 1;
        }
        double *row = rows + 4 * k;
        row[0] = next;
        row[1] = ay;
        row[2] = bout[0];
        row[3] = bout[1];
    }
    double elapsed = seconds() - t0;
    /* The rows are read, so that the stores are not optimized away. */
    double sum = 0.0;
    for (long k = 0; k < 4 * steps; k++) sum += rows[k];
    printf("%.3f %.17g\n", elapsed / ((double)steps * 2.0) * 1e9, sum);
    free(rows);
    return 0;
}
