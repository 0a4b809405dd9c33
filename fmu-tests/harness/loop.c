/* A minimal FMI 2.0 Co-Simulation importer in C: loads a plant and a controller library
 * (dlopen on Linux, LoadLibrary on Windows: the same source built with gcc and mingw),
 * runs the Gauss-Seidel closed loop and writes the trace. Used to run the Windows build of
 * the FMUs for real, under Wine, against the Linux build.
 *
 * usage: loop CONFIG TRACE, CONFIG lines (keys in any order):
 *   plant LIBRARY GUID | controller LIBRARY GUID | plant_out VR*6 | plant_in VR*3 |
 *   controller_in VR*6 | controller_out VR*3 | plant_param VR VALUE | steps N | step H
 * TRACE: one line per communication point: t, q[1..3] (plant), tau[1..3] (controller).
 * Then FMU states and stale handles are checked on the plant (check_states_and_handles). */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _WIN32
#include <windows.h>
#define LOAD(path) ((void *)LoadLibraryA(path))
#define SYMBOL(lib, name) ((void *)GetProcAddress((HMODULE)(lib), name))
#else
#include <dlfcn.h>
#define LOAD(path) dlopen(path, RTLD_NOW | RTLD_LOCAL)
#define SYMBOL(lib, name) dlsym(lib, name)
#endif

/* The FMI 2.0 types this importer needs (fmi2TypesPlatform.h "default"). */
typedef void *Component;
typedef unsigned int ValueReference;
typedef int Status;
typedef void (*Logger)(void *, const char *, Status, const char *, const char *, ...);
typedef struct {
    Logger logger;
    void *(*allocate)(size_t, size_t);
    void (*release)(void *);
    void (*step_finished)(void *, Status);
    void *environment;
} Callbacks;

typedef Component (*InstantiateFn)(const char *, int, const char *, const char *, const Callbacks *, int, int);
typedef Status (*SetupFn)(Component, int, double, double, int, double);
typedef Status (*ModeFn)(Component);
typedef Status (*RealsFn)(Component, const ValueReference *, size_t, double *);
typedef Status (*DoStepFn)(Component, double, double, int);
typedef void (*FreeFn)(Component);
typedef void *State;
typedef Status (*GetStateFn)(Component, State *);
typedef Status (*SetStateFn)(Component, State);
typedef Status (*SizeFn)(Component, State, size_t *);
typedef Status (*SerializeFn)(Component, State, char *, size_t);
typedef Status (*DeserializeFn)(Component, const char *, size_t, State *);

typedef struct {
    InstantiateFn instantiate;
    SetupFn setup;
    ModeFn enter, exit_init, terminate;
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

static int failures = 0;

static void logger(void *env, const char *name, Status s, const char *category, const char *message, ...) {
    (void)env;
    fprintf(stderr, "[%s] %d %s: %s\n", name, s, category, message);
}

static void check(Status s, const char *what) {
    if (s != 0) {
        fprintf(stderr, "%s returned %d\n", what, s);
        failures++;
    }
}

static void *symbol(void *lib, const char *name) {
    void *p = SYMBOL(lib, name);
    if (!p) {
        fprintf(stderr, "missing symbol %s\n", name);
        exit(2);
    }
    return p;
}

static void load(Fmu *f, const char *path, const char *guid, const char *name, const Callbacks *cb) {
    void *lib = LOAD(path);
    if (!lib) {
        fprintf(stderr, "cannot load %s\n", path);
        exit(2);
    }
    f->instantiate = (InstantiateFn)symbol(lib, "fmi2Instantiate");
    f->setup = (SetupFn)symbol(lib, "fmi2SetupExperiment");
    f->enter = (ModeFn)symbol(lib, "fmi2EnterInitializationMode");
    f->exit_init = (ModeFn)symbol(lib, "fmi2ExitInitializationMode");
    f->terminate = (ModeFn)symbol(lib, "fmi2Terminate");
    f->get = (RealsFn)symbol(lib, "fmi2GetReal");
    f->set = (RealsFn)symbol(lib, "fmi2SetReal");
    f->step = (DoStepFn)symbol(lib, "fmi2DoStep");
    f->release = (FreeFn)symbol(lib, "fmi2FreeInstance");
    f->get_state = (GetStateFn)symbol(lib, "fmi2GetFMUstate");
    f->set_state = (SetStateFn)symbol(lib, "fmi2SetFMUstate");
    f->free_state = (GetStateFn)symbol(lib, "fmi2FreeFMUstate");
    f->state_size = (SizeFn)symbol(lib, "fmi2SerializedFMUstateSize");
    f->serialize = (SerializeFn)symbol(lib, "fmi2SerializeFMUstate");
    f->deserialize = (DeserializeFn)symbol(lib, "fmi2DeSerializeFMUstate");
    f->c = f->instantiate(name, 1 /* fmi2CoSimulation */, guid, NULL, cb, 0, 0);
    if (!f->c) {
        fprintf(stderr, "fmi2Instantiate of %s refused\n", path);
        exit(2);
    }
    check(f->setup(f->c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment");
    check(f->enter(f->c), "fmi2EnterInitializationMode");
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
 * (fmi2Error), a double free is harmless, and another model's GUID is refused. */
static void check_states_and_handles(Fmu *f, const ValueReference *out, double t, double h, const Callbacks *cb,
                                     const char *other_guid) {
    State s = NULL, back = NULL;
    double a[6], b[6], c[6];
    size_t n = 0;
    check(f->get_state(f->c, &s), "fmi2GetFMUstate");
    check(f->step(f->c, t, h, 0), "fmi2DoStep after fmi2GetFMUstate");
    check(f->get(f->c, out, 6, a), "fmi2GetReal");
    check(f->set_state(f->c, s), "fmi2SetFMUstate");
    check(f->step(f->c, t, h, 0), "fmi2DoStep after fmi2SetFMUstate");
    check(f->get(f->c, out, 6, b), "fmi2GetReal");
    check(f->state_size(f->c, s, &n), "fmi2SerializedFMUstateSize");
    char *bytes = malloc(n);
    check(f->serialize(f->c, s, bytes, n), "fmi2SerializeFMUstate");
    check(f->deserialize(f->c, bytes, n, &back), "fmi2DeSerializeFMUstate");
    check(f->set_state(f->c, back), "fmi2SetFMUstate (deserialized)");
    check(f->step(f->c, t, h, 0), "fmi2DoStep after the deserialized state");
    check(f->get(f->c, out, 6, c), "fmi2GetReal");
    expect(!memcmp(a, b, sizeof a) && !memcmp(a, c, sizeof a), "a restored state repeats the step bit for bit");
    State stale = back;
    check(f->free_state(f->c, &back), "fmi2FreeFMUstate");
    expect(f->set_state(f->c, stale) == 3, "a freed FMU state is refused");
    check(f->set_state(f->c, s), "fmi2SetFMUstate after the refusal");
    check(f->free_state(f->c, &s), "fmi2FreeFMUstate");
    free(bytes);
    Component old = f->c;
    f->c = f->instantiate("second", 1, NULL, NULL, cb, 0, 0);
    expect(f->c == NULL, "a NULL GUID is refused");
    /* The library knows its own file name (dladdr / GetModuleFileNameW): inside the
     * plant's FMU it refuses the controller's GUID. */
    f->c = f->instantiate("other", 1, other_guid, NULL, cb, 0, 0);
    expect(f->c == NULL, "another model's GUID is refused");
    f->release(old);
    expect(f->step(old, t, h, 0) == 3, "a freed instance handle is refused");
    f->release(old); /* double free: a no-op */
}

static void read_vrs(FILE *in, ValueReference *v, int n) {
    for (int i = 0; i < n; i++)
        if (fscanf(in, "%u", &v[i]) != 1) exit(3);
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s CONFIG TRACE\n", argv[0]);
        return 2;
    }
    FILE *in = fopen(argv[1], "r");
    if (!in) return 2;
    char key[64], plant_lib[4096] = "", plant_guid[128], ctrl_lib[4096] = "", ctrl_guid[128];
    ValueReference p_out[6], p_in[3], c_in[6], c_out[3], param_vr[16];
    double param_value[16], h = 1e-3;
    int n_params = 0;
    long steps = 0;
    while (fscanf(in, "%63s", key) == 1) {
        if (!strcmp(key, "plant")) { if (fscanf(in, "%4095s %127s", plant_lib, plant_guid) != 2) return 3; }
        else if (!strcmp(key, "controller")) { if (fscanf(in, "%4095s %127s", ctrl_lib, ctrl_guid) != 2) return 3; }
        else if (!strcmp(key, "plant_out")) read_vrs(in, p_out, 6);
        else if (!strcmp(key, "plant_in")) read_vrs(in, p_in, 3);
        else if (!strcmp(key, "controller_in")) read_vrs(in, c_in, 6);
        else if (!strcmp(key, "controller_out")) read_vrs(in, c_out, 3);
        else if (!strcmp(key, "plant_param") && n_params < 16) {
            if (fscanf(in, "%u %lf", &param_vr[n_params], &param_value[n_params]) != 2) return 3;
            n_params++;
        }
        else if (!strcmp(key, "steps")) { if (fscanf(in, "%ld", &steps) != 1) return 3; }
        else if (!strcmp(key, "step")) { if (fscanf(in, "%lf", &h) != 1) return 3; }
        else { fprintf(stderr, "unknown key %s\n", key); return 3; }
    }
    fclose(in);
    Callbacks cb = {logger, NULL, NULL, NULL, NULL};
    Fmu plant, ctrl;
    load(&plant, plant_lib, plant_guid, "plant", &cb);
    load(&ctrl, ctrl_lib, ctrl_guid, "controller", &cb);
    for (int i = 0; i < n_params; i++)
        check(plant.set(plant.c, &param_vr[i], 1, &param_value[i]), "fmi2SetReal parameter");
    check(plant.exit_init(plant.c), "fmi2ExitInitializationMode (plant)");
    check(ctrl.exit_init(ctrl.c), "fmi2ExitInitializationMode (controller)");
    FILE *out = fopen(argv[2], "w");
    if (!out) return 2;
    double y[6], u[3];
    for (long k = 0; k <= steps; k++) {
        double t = k * h;
        check(plant.get(plant.c, p_out, 6, y), "fmi2GetReal (plant)");
        check(ctrl.set(ctrl.c, c_in, 6, y), "fmi2SetReal (controller)");
        check(ctrl.get(ctrl.c, c_out, 3, u), "fmi2GetReal (controller)");
        fprintf(out, "%.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", t, y[0], y[1], y[2], u[0], u[1], u[2]);
        if (k < steps) {
            check(plant.set(plant.c, p_in, 3, u), "fmi2SetReal (plant)");
            check(plant.step(plant.c, t, h, 1), "fmi2DoStep (plant)");
            check(ctrl.step(ctrl.c, t, h, 1), "fmi2DoStep (controller)");
        }
        if (failures) break;
    }
    fclose(out);
    check(ctrl.terminate(ctrl.c), "fmi2Terminate (controller)");
    ctrl.release(ctrl.c);
    check_states_and_handles(&plant, p_out, steps * h, h, &cb, ctrl_guid);
    if (!failures) printf("closed loop, states and handles: ok\n");
    return failures ? 1 : 0;
}
