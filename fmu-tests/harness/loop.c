/* A minimal FMI 2.0 (or, built with -DFMI3, FMI 3.0) Co-Simulation importer in C: loads a
 * plant and a controller library (dlopen on Linux, LoadLibrary on Windows: the same source
 * built with gcc, mingw and the aarch64 cross gcc), runs the Gauss-Seidel closed loop and
 * writes the trace. Used to run the Windows build of the FMUs under Wine and the aarch64
 * build under qemu, against the x86_64 Linux build.
 *
 * usage: loop CONFIG TRACE, CONFIG lines (keys in any order; "N VR*N" lists N value
 * references, which stand for 6 or 3 values: scalars in FMI 2.0, arrays in FMI 3.0):
 *   plant LIBRARY GUID | controller LIBRARY GUID | plant_out N VR*N (q, dq) |
 *   plant_in N VR*N (tau) | controller_in N VR*N (q, dq) | controller_out N VR*N (tau) |
 *   plant_param VR VALUE | steps N | step H
 * and, for the loop with the drive (controller -> Actuator -> plant -> Sensor -> controller,
 * at their start values): sensor LIBRARY GUID | sensor_in N VR*N (q, dq) |
 *   sensor_out N VR*N (q_meas, dq_meas) | actuator LIBRARY GUID | actuator_in N VR*N
 *   (tau_cmd) | actuator_out N VR*N (tau); either one alone sits in the loop by itself.
 * TRACE: one line per communication point: t, q[1..3] (plant), tau[1..3] (controller),
 * kept in memory during the loop and written after it, so that the loop's time printed on
 * stdout ("loop: X ns per communication step") is that of the FMI calls alone.
 * Then FMU states and stale handles are checked on the plant (check_states_and_handles). */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _WIN32
#include <windows.h>
#define LOAD(path) ((void *)LoadLibraryA(path))
#define SYMBOL(lib, name) ((void *)GetProcAddress((HMODULE)(lib), name))
/* A monotonic clock in ns. */
static double now_ns(void) {
    LARGE_INTEGER t, f;
    QueryPerformanceCounter(&t);
    QueryPerformanceFrequency(&f);
    return (double)t.QuadPart * 1e9 / (double)f.QuadPart;
}
#else
#include <dlfcn.h>
#include <time.h>
#define LOAD(path) dlopen(path, RTLD_NOW | RTLD_LOCAL)
#define SYMBOL(lib, name) dlsym(lib, name)
static double now_ns(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e9 + (double)t.tv_nsec;
}
#endif

/* The types this importer needs. FMI 2.0 (fmi2TypesPlatform.h "default") by default;
 * built with -DFMI3, the same importer drives the FMI 3.0 Co-Simulation API instead. */
typedef void *Component;
typedef unsigned int ValueReference;
typedef int Status;
typedef void *State;
typedef Status (*ModeFn)(Component);
typedef void (*FreeFn)(Component);
typedef Status (*GetStateFn)(Component, State *);
typedef Status (*SetStateFn)(Component, State);
typedef Status (*SizeFn)(Component, State, size_t *);
typedef Status (*SerializeFn)(Component, State, void *, size_t);
typedef Status (*DeserializeFn)(Component, const void *, size_t, State *);
#ifdef FMI3
#include <stdbool.h>
#define API "fmi3"
#define STATE "FMUState"
typedef void (*Logger)(void *, Status, const char *, const char *);
typedef Component (*InstantiateFn)(const char *, const char *, const char *, bool, bool, bool, bool,
                                   const ValueReference *, size_t, void *, Logger, void *);
typedef Status (*EnterFn)(Component, bool, double, double, bool, double);
typedef Status (*RealsFn)(Component, const ValueReference *, size_t, double *, size_t);
typedef Status (*DoStepFn)(Component, double, double, bool, bool *, bool *, bool *, double *);
typedef struct { int unused; } Callbacks; /* FMI 3.0 passes its callbacks one by one */
#else
#define API "fmi2"
#define STATE "FMUstate"
#include "fmi2_callbacks.h"
typedef Component (*InstantiateFn)(const char *, int, const char *, const char *, const Callbacks *, int, int);
typedef Status (*SetupFn)(Component, int, double, double, int, double);
typedef Status (*RealsFn)(Component, const ValueReference *, size_t, double *);
typedef Status (*DoStepFn)(Component, double, double, int);
#endif

typedef struct {
    InstantiateFn instantiate;
#ifdef FMI3
    EnterFn enter;
#else
    SetupFn setup;
    ModeFn enter;
#endif
    ModeFn exit_init, terminate;
    RealsFn get, set;
    DoStepFn step;
    FreeFn release;
    GetStateFn get_state;
    SetStateFn set_state;
    GetStateFn free_state;
    SizeFn state_size;
    SerializeFn serialize;
    DeserializeFn deserialize;
    Component c;
} Fmu;

/* Value references and how many values they stand for (FMI 3.0: arrays). */
typedef struct {
    ValueReference vr[16];
    size_t n_vr, n_values;
} Vrs;

static int failures = 0;

static void check(Status s, const char *what) {
    if (s != 0) {
        fprintf(stderr, "%s returned %d\n", what, s);
        failures++;
    }
}

static void *symbol(void *lib, const char *name) {
    char full[128];
    snprintf(full, sizeof full, "%s%s", API, name);
    void *p = SYMBOL(lib, full);
    if (!p) {
        fprintf(stderr, "missing symbol %s\n", full);
        exit(2);
    }
    return p;
}

#ifdef FMI3
static void logger(void *env, Status s, const char *category, const char *message) {
    (void)env;
    fprintf(stderr, "%d %s: %s\n", s, category, message);
}
static Component instantiate(Fmu *f, const char *name, const char *token, Callbacks *cb) {
    (void)cb;
    return f->instantiate(name, token, NULL, false, false, false, false, NULL, 0, NULL, logger, NULL);
}
static Status get(Fmu *f, const Vrs *v, double *x) { return f->get(f->c, v->vr, v->n_vr, x, v->n_values); }
static Status set(Fmu *f, const Vrs *v, double *x) { return f->set(f->c, v->vr, v->n_vr, x, v->n_values); }
static Status step(Fmu *f, Component c, double t, double h) {
    bool event, terminate, early;
    double last;
    Status s = f->step(c, t, h, true, &event, &terminate, &early, &last);
    if (s == 0 && (event || terminate || early || last != t + h)) {
        fprintf(stderr, "fmi3DoStep out arguments: %d %d %d %.17g\n", event, terminate, early, last);
        failures++;
    }
    return s;
}
static void start(Fmu *f) { check(f->enter(f->c, false, 0.0, 0.0, false, 0.0), "fmi3EnterInitializationMode"); }
#else
static void logger(void *env, const char *name, Status s, const char *category, const char *message, ...) {
    (void)env;
    fprintf(stderr, "[%s] %d %s: %s\n", name, s, category, message);
}
static Component instantiate(Fmu *f, const char *name, const char *guid, Callbacks *cb) {
    return f->instantiate(name, 1 /* fmi2CoSimulation */, guid, NULL, cb, 0, 0);
}
static Status get(Fmu *f, const Vrs *v, double *x) { return f->get(f->c, v->vr, v->n_vr, x); }
static Status set(Fmu *f, const Vrs *v, double *x) { return f->set(f->c, v->vr, v->n_vr, x); }
static Status step(Fmu *f, Component c, double t, double h) { return f->step(c, t, h, 1); }
static void start(Fmu *f) {
    check(f->setup(f->c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment");
    check(f->enter(f->c), "fmi2EnterInitializationMode");
}
#endif

static void load(Fmu *f, const char *path, const char *guid, const char *name, Callbacks *cb) {
    void *lib = LOAD(path);
    if (!lib) {
        fprintf(stderr, "cannot load %s\n", path);
        exit(2);
    }
#ifdef FMI3
    f->instantiate = (InstantiateFn)symbol(lib, "InstantiateCoSimulation");
    f->enter = (EnterFn)symbol(lib, "EnterInitializationMode");
    f->get = (RealsFn)symbol(lib, "GetFloat64");
    f->set = (RealsFn)symbol(lib, "SetFloat64");
#else
    f->instantiate = (InstantiateFn)symbol(lib, "Instantiate");
    f->setup = (SetupFn)symbol(lib, "SetupExperiment");
    f->enter = (ModeFn)symbol(lib, "EnterInitializationMode");
    f->get = (RealsFn)symbol(lib, "GetReal");
    f->set = (RealsFn)symbol(lib, "SetReal");
#endif
    f->exit_init = (ModeFn)symbol(lib, "ExitInitializationMode");
    f->terminate = (ModeFn)symbol(lib, "Terminate");
    f->step = (DoStepFn)symbol(lib, "DoStep");
    f->release = (FreeFn)symbol(lib, "FreeInstance");
    f->get_state = (GetStateFn)symbol(lib, "Get" STATE);
    f->set_state = (SetStateFn)symbol(lib, "Set" STATE);
    f->free_state = (GetStateFn)symbol(lib, "Free" STATE);
    f->state_size = (SizeFn)symbol(lib, "Serialized" STATE "Size");
    f->serialize = (SerializeFn)symbol(lib, "Serialize" STATE);
#ifdef FMI3
    f->deserialize = (DeserializeFn)symbol(lib, "Deserialize" STATE);
#else
    f->deserialize = (DeserializeFn)symbol(lib, "DeSerialize" STATE);
#endif
    f->c = instantiate(f, name, guid, cb);
    if (!f->c) {
        fprintf(stderr, "instantiation of %s refused\n", path);
        exit(2);
    }
    start(f);
}

static void expect(int ok, const char *what) {
    if (!ok) {
        fprintf(stderr, "check failed: %s\n", what);
        failures++;
    }
}

/* FMU states and stale handles on this platform's build: a state taken at time t, the
 * step repeated from it (directly and through its serialized bytes) gives the same
 * outputs bit for bit; a freed instance handle and a freed state are refused
 * (Error), a double free is harmless, and another model's GUID is refused. */
static void check_states_and_handles(Fmu *f, const Vrs *out, double t, double h, Callbacks *cb,
                                     const char *other_guid) {
    State s = NULL, back = NULL;
    double a[6], b[6], c[6];
    size_t n = 0;
    check(f->get_state(f->c, &s), "Get" STATE);
    check(step(f, f->c, t, h), "DoStep after Get" STATE);
    check(get(f, out, a), "get");
    check(f->set_state(f->c, s), "Set" STATE);
    check(step(f, f->c, t, h), "DoStep after Set" STATE);
    check(get(f, out, b), "get");
    check(f->state_size(f->c, s, &n), "Serialized" STATE "Size");
    char *bytes = malloc(n);
    check(f->serialize(f->c, s, bytes, n), "Serialize" STATE);
    check(f->deserialize(f->c, bytes, n, &back), "Deserialize" STATE);
    check(f->set_state(f->c, back), "Set" STATE " (deserialized)");
    check(step(f, f->c, t, h), "DoStep after the deserialized state");
    check(get(f, out, c), "get");
    expect(!memcmp(a, b, sizeof a) && !memcmp(a, c, sizeof a), "a restored state repeats the step bit for bit");
    State stale = back;
    check(f->free_state(f->c, &back), "Free" STATE);
    expect(f->set_state(f->c, stale) == 3, "a freed FMU state is refused");
    check(f->set_state(f->c, s), "Set" STATE " after the refusal");
    check(f->free_state(f->c, &s), "Free" STATE);
    free(bytes);
    Component old = f->c;
    expect(instantiate(f, "second", NULL, cb) == NULL, "a NULL GUID is refused");
    /* The library knows its own file name (dladdr / GetModuleFileNameW): inside the
     * plant's FMU it refuses the controller's GUID. */
    expect(instantiate(f, "other", other_guid, cb) == NULL, "another model's GUID is refused");
    f->release(old);
    expect(step(f, old, t, h) == 3, "a freed instance handle is refused");
    f->release(old); /* double free: a no-op */
}

/* One of the drive's FMUs (Sensor, Actuator) between two others: the value it passes on. */
typedef struct {
    Fmu f;
    Vrs in, out;
    char lib[4096], guid[128];
} Link;

/* x through the link (its inputs set, its outputs read into y); with no link y = x. */
static void pass(Link *l, double *x, double *y, size_t n) {
    if (!l->lib[0]) {
        memcpy(y, x, sizeof(double) * n);
        return;
    }
    check(set(&l->f, &l->in, x), "set (drive)");
    check(get(&l->f, &l->out, y), "get (drive)");
}

/* "N VR_1 .. VR_N" of a key standing for `values` values. */
static void read_vrs(FILE *in, Vrs *v, size_t values) {
    if (fscanf(in, "%zu", &v->n_vr) != 1 || v->n_vr > 16) exit(3);
    for (size_t i = 0; i < v->n_vr; i++)
        if (fscanf(in, "%u", &v->vr[i]) != 1) exit(3);
    v->n_values = values;
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s CONFIG TRACE\n", argv[0]);
        return 2;
    }
    FILE *in = fopen(argv[1], "r");
    if (!in) return 2;
    char key[64], plant_lib[4096] = "", plant_guid[128], ctrl_lib[4096] = "", ctrl_guid[128];
    Vrs p_out, p_in, c_in, c_out, params[16];
    double param_value[16], h = 1e-3;
    int n_params = 0;
    long steps = 0;
    Link sensor = {0}, actuator = {0};
    while (fscanf(in, "%63s", key) == 1) {
        if (!strcmp(key, "plant")) { if (fscanf(in, "%4095s %127s", plant_lib, plant_guid) != 2) return 3; }
        else if (!strcmp(key, "controller")) { if (fscanf(in, "%4095s %127s", ctrl_lib, ctrl_guid) != 2) return 3; }
        else if (!strcmp(key, "plant_out")) read_vrs(in, &p_out, 6);
        else if (!strcmp(key, "plant_in")) read_vrs(in, &p_in, 3);
        else if (!strcmp(key, "controller_in")) read_vrs(in, &c_in, 6);
        else if (!strcmp(key, "controller_out")) read_vrs(in, &c_out, 3);
        else if (!strcmp(key, "plant_param") && n_params < 16) {
            params[n_params].n_vr = params[n_params].n_values = 1;
            if (fscanf(in, "%u %lf", &params[n_params].vr[0], &param_value[n_params]) != 2) return 3;
            n_params++;
        }
        else if (!strcmp(key, "sensor")) { if (fscanf(in, "%4095s %127s", sensor.lib, sensor.guid) != 2) return 3; }
        else if (!strcmp(key, "actuator")) { if (fscanf(in, "%4095s %127s", actuator.lib, actuator.guid) != 2) return 3; }
        else if (!strcmp(key, "sensor_in")) read_vrs(in, &sensor.in, 6);
        else if (!strcmp(key, "sensor_out")) read_vrs(in, &sensor.out, 6);
        else if (!strcmp(key, "actuator_in")) read_vrs(in, &actuator.in, 3);
        else if (!strcmp(key, "actuator_out")) read_vrs(in, &actuator.out, 3);
        else if (!strcmp(key, "steps")) { if (fscanf(in, "%ld", &steps) != 1) return 3; }
        else if (!strcmp(key, "step")) { if (fscanf(in, "%lf", &h) != 1) return 3; }
        else { fprintf(stderr, "unknown key %s\n", key); return 3; }
    }
    fclose(in);
    Link *links[2] = {&sensor, &actuator};
    for (int i = 0; i < 2; i++)
        if (links[i]->lib[0] && (!links[i]->in.n_vr || !links[i]->out.n_vr)) {
            fprintf(stderr, "%s: its _in and _out value references are needed\n", i ? "actuator" : "sensor");
            return 3;
        }
#ifdef FMI3
    Callbacks cb_struct = {0};
#else
    Callbacks cb_struct = {logger, NULL, NULL, NULL, NULL};
#endif
    Callbacks *cb = &cb_struct;
    Fmu plant, ctrl;
    load(&plant, plant_lib, plant_guid, "plant", cb);
    load(&ctrl, ctrl_lib, ctrl_guid, "controller", cb);
    for (int i = 0; i < 2; i++)
        if (links[i]->lib[0]) {
            load(&links[i]->f, links[i]->lib, links[i]->guid, i ? "actuator" : "sensor", cb);
            check(links[i]->f.exit_init(links[i]->f.c), "ExitInitializationMode (drive)");
        }
    for (int i = 0; i < n_params; i++)
        check(set(&plant, &params[i], &param_value[i]), "set parameter");
    check(plant.exit_init(plant.c), "ExitInitializationMode (plant)");
    check(ctrl.exit_init(ctrl.c), "ExitInitializationMode (controller)");
    if (steps < 0 || steps > 100000000) return 3;
    double *trace = malloc(sizeof(double) * 7 * (size_t)(steps + 1));
    if (!trace) return 2;
    long rows = 0;
    double started = now_ns();
    for (long k = 0; k <= steps; k++) {
        double t = k * h, *y = trace + 7 * k + 1, *u = y + 3, q_dq[6], meas[6], applied[3];
        check(get(&plant, &p_out, q_dq), "get (plant)");
        pass(&sensor, q_dq, meas, 6);
        check(set(&ctrl, &c_in, meas), "set (controller)");
        check(get(&ctrl, &c_out, u), "get (controller)");
        pass(&actuator, u, applied, 3);
        trace[7 * k] = t;
        memcpy(y, q_dq, sizeof(double) * 3);
        rows = k + 1;
        if (k < steps) {
            check(set(&plant, &p_in, applied), "set (plant)");
            check(step(&plant, plant.c, t, h), "DoStep (plant)");
            check(step(&ctrl, ctrl.c, t, h), "DoStep (controller)");
            for (int i = 0; i < 2; i++)
                if (links[i]->lib[0]) check(step(&links[i]->f, links[i]->f.c, t, h), "DoStep (drive)");
        }
        if (failures) break;
    }
    double elapsed = now_ns() - started;
    if (steps > 0) printf("loop: %.1f ns per communication step\n", elapsed / (double)steps);
    FILE *out = fopen(argv[2], "w");
    if (!out) return 2;
    for (long k = 0; k < rows; k++) {
        const double *r = trace + 7 * k;
        fprintf(out, "%.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", r[0], r[1], r[2], r[3], r[4], r[5], r[6]);
    }
    fclose(out);
    free(trace);
    check(ctrl.terminate(ctrl.c), "Terminate (controller)");
    ctrl.release(ctrl.c);
    for (int i = 0; i < 2; i++)
        if (links[i]->lib[0]) {
            check(links[i]->f.terminate(links[i]->f.c), "Terminate (drive)");
            links[i]->f.release(links[i]->f.c);
        }
    check_states_and_handles(&plant, &p_out, steps * h, h, cb, ctrl_guid);
    if (!failures) printf("closed loop, states and handles: ok\n");
    return failures ? 1 : 0;
}
