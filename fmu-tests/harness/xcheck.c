/* The C importer's FMI Cross-Check mode (rules 4.1, sections 9.2.3 and 9.2.4): runs one
 * submission folder of any FMI 2.0 exporter and judges the result against its reference.
 *
 * usage: xcheck FMU_DIR FOLDER RESULT_DIR
 *   FMU_DIR     the folder's FMU, unzipped (modelDescription.xml, binaries/)
 *   FOLDER      fmus/2.0/{cs,me}/<platform>/<tool>/<version>/<Model>: <Model>_ref.opt,
 *               <Model>_ref.csv and, for an FMU with inputs, <Model>_in.csv
 *   RESULT_DIR  where <Model>_out.csv and one of passed / failed (with README.md saying why)
 *               go
 * Co-Simulation: the inputs of t_k set, fmi2DoStep(t_k, StepSize), the outputs recorded at
 * t_k+1. Model Exchange: classical Runge-Kutta, 10 steps per StepSize, the inputs set at each
 * step's midpoint, time and state events handled at the step ends. Inputs between rows are
 * interpolated linearly; at a time given twice (a step) the later row holds. The comparison is
 * the cross-check's own (fmpy.util.validate_result): the reference resampled on 1000 points, a
 * band of +-20 of them and 10% of the reference's range around it; more than 10% of a
 * variable's samples outside the band fails. Exit status 0 for passed, 1 for failed, 2 for
 * bad arguments or files. FMI 2.0 only: the cross-check knows FMI 1.0 and 2.0. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _WIN32
#include <windows.h>
#define LOAD(path) ((void *)LoadLibraryA(path))
#define SYMBOL(lib, name) ((void *)GetProcAddress((HMODULE)(lib), name))
#define PLATFORM "win64"
#define SUFFIX ".dll"
#else
#include <dlfcn.h>
#define LOAD(path) dlopen(path, RTLD_NOW | RTLD_LOCAL)
#define SYMBOL(lib, name) dlsym(lib, name)
#define PLATFORM "linux64"
#define SUFFIX ".so"
#endif

typedef void *Component;
typedef unsigned int Vr;
typedef int Status; /* 0 OK, 1 Warning, 2 Discard, 3 Error, 4 Fatal */
#include "fmi2_callbacks.h"
typedef struct {
    int new_discrete_states_needed, terminate, nominals_changed, values_changed, next_time_defined;
    double next_time;
} EventInfo;

static struct {
    Component (*instantiate)(const char *, int, const char *, const char *, const Callbacks *, int, int);
    Status (*setup)(Component, int, double, double, int, double);
    Status (*enter_init)(Component), (*exit_init)(Component), (*terminate)(Component);
    Status (*get)(Component, const Vr *, size_t, double *), (*set)(Component, const Vr *, size_t, const double *);
    Status (*step)(Component, double, double, int);
    Status (*set_time)(Component, double), (*set_x)(Component, const double *, size_t);
    Status (*get_x)(Component, double *, size_t), (*derivatives)(Component, double *, size_t);
    Status (*indicators)(Component, double *, size_t), (*event_mode)(Component), (*ct_mode)(Component);
    Status (*new_states)(Component, EventInfo *), (*completed)(Component, int, int *, int *);
    void (*release)(Component);
} fmi;

static char why[1024] = ""; /* the first failure, for the README */

static void fail(const char *fmt, ...) {
    if (why[0]) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, sizeof why, fmt, ap);
    va_end(ap);
}

static void logger(void *env, const char *name, Status s, const char *category, const char *message, ...) {
    (void)env;
    if (s >= 3) fail("the FMU logged [%s] %s: %s", name, category, message);
}

#define CALL(what, call)                                                   \
    do {                                                                   \
        Status s_ = (call);                                                \
        if (s_ > 1) { fail("%s returned status %d", what, s_); return 0; } \
    } while (0)

static char *slurp(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    if (s && fread(s, 1, (size_t)n, f) != (size_t)n) { free(s); s = NULL; }
    if (s) s[n] = 0;
    fclose(f);
    return s;
}

/* The end of the tag starting at `tag`: its '>' outside quoted values. */
static const char *tag_end(const char *tag) {
    int quoted = 0;
    for (const char *p = tag; *p; p++) {
        if (*p == '"') quoted = !quoted;
        else if (*p == '>' && !quoted) return p;
    }
    return NULL;
}

/* The value of attribute `name` of the tag starting at `tag`. */
static int attribute(const char *tag, const char *name, char *out, size_t size) {
    const char *end = tag_end(tag), *p = tag;
    char key[64];
    snprintf(key, sizeof key, "%s=\"", name);
    while ((p = strstr(p + 1, key)) && end && p < end) {
        if (p[-1] != ' ' && p[-1] != '\n' && p[-1] != '\t' && p[-1] != '\r') continue;
        p += strlen(key);
        const char *q = strchr(p, '"');
        if (!q || (size_t)(q - p) >= size) return 0;
        memcpy(out, p, (size_t)(q - p));
        out[q - p] = 0;
        return 1;
    }
    return 0;
}

typedef struct {
    char guid[128], id[128];
    size_t n_states, n_indicators;
    char **names;
    Vr *vrs;
    size_t n_vars;
} Description;

static int describe(const char *xml, int me, Description *d) {
    memset(d, 0, sizeof *d);
    char buf[64];
    const char *root = strstr(xml, "<fmiModelDescription");
    const char *kind = strstr(xml, me ? "<ModelExchange" : "<CoSimulation");
    if (!root || !kind || !attribute(root, "guid", d->guid, sizeof d->guid) ||
        !attribute(kind, "modelIdentifier", d->id, sizeof d->id))
        return 0;
    if (attribute(root, "numberOfEventIndicators", buf, sizeof buf)) d->n_indicators = strtoul(buf, NULL, 10);
    const char *der = strstr(xml, "<Derivatives"), *der_end = der ? strstr(der, "</Derivatives>") : NULL;
    for (const char *p = der; p && der_end && (p = strstr(p + 1, "<Unknown")) && p < der_end;) d->n_states++;
    for (const char *p = xml; (p = strstr(p + 1, "<ScalarVariable"));) d->n_vars++;
    d->names = calloc(d->n_vars, sizeof *d->names);
    d->vrs = calloc(d->n_vars, sizeof *d->vrs);
    size_t i = 0;
    for (const char *p = xml; (p = strstr(p + 1, "<ScalarVariable")) && i < d->n_vars; i++) {
        char name[512];
        if (!attribute(p, "name", name, sizeof name) || !attribute(p, "valueReference", buf, sizeof buf)) return 0;
        d->names[i] = strdup(name);
        d->vrs[i] = (Vr)strtoul(buf, NULL, 10);
    }
    return 1;
}

static int lookup(const Description *d, const char *name, Vr *vr) {
    for (size_t i = 0; i < d->n_vars; i++)
        if (!strcmp(d->names[i], name)) { *vr = d->vrs[i]; return 1; }
    return 0;
}

/* A CSV of the rules' appendix B: a quoted header, time first, numbers. */
typedef struct {
    size_t cols, rows;
    char **names;
    double *v; /* rows x cols, row-major; column 0 is the time */
} Table;

static int read_table(const char *path, Table *t) {
    memset(t, 0, sizeof *t);
    char *s = slurp(path);
    if (!s) return 0;
    char *line = strtok(s, "\r\n");
    if (!line) return 0;
    t->names = calloc(strlen(line) + 1, sizeof *t->names);
    for (char *p = line; p; t->cols++) {
        char *comma = strchr(p, ',');
        if (comma) *comma = 0;
        size_t n = strlen(p);
        if (n >= 2 && p[0] == '"' && p[n - 1] == '"') { p[n - 1] = 0; p++; }
        t->names[t->cols] = strdup(p);
        p = comma ? comma + 1 : NULL;
    }
    size_t cap = 1024;
    t->v = malloc(cap * t->cols * sizeof(double));
    while ((line = strtok(NULL, "\r\n"))) {
        if (t->rows == cap) t->v = realloc(t->v, (cap *= 2) * t->cols * sizeof(double));
        char *p = line, *end;
        for (size_t c = 0; c < t->cols; c++) {
            t->v[t->rows * t->cols + c] = strtod(p, &end);
            if (end == p) { free(s); return 0; }
            p = (*end == ',') ? end + 1 : end;
        }
        t->rows++;
    }
    free(s);
    return t->rows > 0;
}

/* Column c of table t at time x: linear between rows, the later row of a repeated time. */
static double at(const Table *t, size_t c, double x) {
    const double eps = 1e-12 * fmax(1.0, fabs(x));
    size_t lo = 0, hi = t->rows; /* the last row with time <= x + eps */
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (t->v[mid * t->cols] <= x + eps) lo = mid; else hi = mid;
    }
    const double *a = t->v + lo * t->cols;
    if (lo + 1 >= t->rows || x <= a[0]) return a[c];
    const double *b = a + t->cols;
    return a[c] + (b[c] - a[c]) * (x - a[0]) / (b[0] - a[0]);
}

typedef struct {
    Component c;
    const Table *in;
    Vr in_vr[256], out_vr[64];
    size_t n_in, n_out;
    double *out; /* rows of time and outputs */
    size_t rows;
} Run;

static int apply_inputs(Run *r, double t) {
    double u[256];
    for (size_t i = 0; i < r->n_in; i++) u[i] = at(r->in, i + 1, t);
    if (r->n_in) CALL("fmi2SetReal (inputs)", fmi.set(r->c, r->in_vr, r->n_in, u));
    return 1;
}

static int record(Run *r, double t) {
    double *row = r->out + r->rows * (r->n_out + 1);
    row[0] = t;
    CALL("fmi2GetReal (outputs)", fmi.get(r->c, r->out_vr, r->n_out, row + 1));
    r->rows++;
    return 1;
}

static int cosimulate(Run *r, double t0, double h, long n) {
    if (!apply_inputs(r, t0)) return 0;
    CALL("fmi2ExitInitializationMode", fmi.exit_init(r->c));
    if (!record(r, t0)) return 0;
    for (long k = 0; k < n; k++) {
        double t = t0 + k * h;
        if (!apply_inputs(r, t)) return 0;
        CALL("fmi2DoStep", fmi.step(r->c, t, h, 1));
        if (!record(r, t0 + (k + 1) * h)) return 0;
    }
    return 1;
}

/* Event Mode until the FMU needs no new discrete states; the next time event (or HUGE_VAL). */
static int event_iteration(Run *r, double *next) {
    EventInfo e;
    do {
        memset(&e, 0, sizeof e);
        CALL("fmi2NewDiscreteStates", fmi.new_states(r->c, &e));
        if (e.terminate) { fail("the FMU asked to terminate (fmi2NewDiscreteStates)"); return 0; }
    } while (e.new_discrete_states_needed);
    *next = e.next_time_defined ? e.next_time : HUGE_VAL;
    CALL("fmi2EnterContinuousTimeMode", fmi.ct_mode(r->c));
    return 1;
}

static int derivative(Run *r, double t, const double *x, double *dx, size_t n) {
    CALL("fmi2SetTime", fmi.set_time(r->c, t));
    CALL("fmi2SetContinuousStates", fmi.set_x(r->c, x, n));
    CALL("fmi2GetDerivatives", fmi.derivatives(r->c, dx, n));
    return 1;
}

/* One classical Runge-Kutta step of the continuous states x from t to t + h. */
static int rk4(Run *r, double t, double h, double *x, size_t n) {
    double k[4][64], y[64];
    const double c[4] = {0, 0.5, 0.5, 1};
    if (!apply_inputs(r, t + h / 2)) return 0;
    for (int s = 0; s < 4; s++) {
        for (size_t i = 0; i < n; i++) y[i] = x[i] + (s ? c[s] * h * k[s - 1][i] : 0);
        if (!derivative(r, t + c[s] * h, y, k[s], n)) return 0;
    }
    for (size_t i = 0; i < n; i++) x[i] += h / 6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
    CALL("fmi2SetTime", fmi.set_time(r->c, t + h));
    CALL("fmi2SetContinuousStates", fmi.set_x(r->c, x, n));
    return 1;
}

static int sign_changed(const double *a, const double *b, size_t n) {
    for (size_t i = 0; i < n; i++)
        if ((a[i] > 0) != (b[i] > 0)) return 1;
    return 0;
}

static int model_exchange(Run *r, const Description *d, double t0, double h, long n) {
    double x[64], z[64], z_new[64], next;
    size_t nx = d->n_states, nz = d->n_indicators;
    if (nx > 64 || nz > 64) { fail("more than 64 states or event indicators"); return 0; }
    if (!apply_inputs(r, t0)) return 0;
    CALL("fmi2ExitInitializationMode", fmi.exit_init(r->c));
    if (!event_iteration(r, &next)) return 0;
    CALL("fmi2GetContinuousStates", fmi.get_x(r->c, x, nx));
    if (nz) CALL("fmi2GetEventIndicators", fmi.indicators(r->c, z, nz));
    if (!record(r, t0)) return 0;
    const int sub = 10;
    for (long k = 0; k < n; k++) {
        for (int j = 0; j < sub; j++) {
            double t = t0 + k * h + j * h / sub, dt = h / sub;
            if (!rk4(r, t, dt, x, nx)) return 0;
            int enter = 0, stop = 0;
            CALL("fmi2CompletedIntegratorStep", fmi.completed(r->c, 1, &enter, &stop));
            if (stop) { fail("the FMU asked to terminate at t = %g", t + dt); return 0; }
            if (nz) CALL("fmi2GetEventIndicators", fmi.indicators(r->c, z_new, nz));
            if (enter || t + dt >= next || (nz && sign_changed(z, z_new, nz))) {
                CALL("fmi2EnterEventMode", fmi.event_mode(r->c));
                if (!event_iteration(r, &next)) return 0;
                CALL("fmi2GetContinuousStates", fmi.get_x(r->c, x, nx));
                if (nz) CALL("fmi2GetEventIndicators", fmi.indicators(r->c, z_new, nz));
            }
            memcpy(z, z_new, sizeof(double) * nz);
        }
        if (!apply_inputs(r, t0 + (k + 1) * h)) return 0;
        if (!record(r, t0 + (k + 1) * h)) return 0;
    }
    return 1;
}

static void *need(void *lib, const char *name) {
    void *p = SYMBOL(lib, name);
    if (!p) fail("the library has no %s", name);
    return p;
}

static int load(const char *fmu_dir, const Description *d, int me) {
    char path[4096];
    snprintf(path, sizeof path, "%s/binaries/" PLATFORM "/%s" SUFFIX, fmu_dir, d->id);
    void *lib = LOAD(path);
    if (!lib) { fail("cannot load %s", path); return 0; }
    *(void **)&fmi.instantiate = need(lib, "fmi2Instantiate");
    *(void **)&fmi.setup = need(lib, "fmi2SetupExperiment");
    *(void **)&fmi.enter_init = need(lib, "fmi2EnterInitializationMode");
    *(void **)&fmi.exit_init = need(lib, "fmi2ExitInitializationMode");
    *(void **)&fmi.terminate = need(lib, "fmi2Terminate");
    *(void **)&fmi.get = need(lib, "fmi2GetReal");
    *(void **)&fmi.set = need(lib, "fmi2SetReal");
    *(void **)&fmi.release = need(lib, "fmi2FreeInstance");
    if (me) {
        *(void **)&fmi.set_time = need(lib, "fmi2SetTime");
        *(void **)&fmi.set_x = need(lib, "fmi2SetContinuousStates");
        *(void **)&fmi.get_x = need(lib, "fmi2GetContinuousStates");
        *(void **)&fmi.derivatives = need(lib, "fmi2GetDerivatives");
        *(void **)&fmi.indicators = need(lib, "fmi2GetEventIndicators");
        *(void **)&fmi.event_mode = need(lib, "fmi2EnterEventMode");
        *(void **)&fmi.ct_mode = need(lib, "fmi2EnterContinuousTimeMode");
        *(void **)&fmi.new_states = need(lib, "fmi2NewDiscreteStates");
        *(void **)&fmi.completed = need(lib, "fmi2CompletedIntegratorStep");
    } else {
        *(void **)&fmi.step = need(lib, "fmi2DoStep");
    }
    return !why[0];
}

/* The cross-check's judgement of one variable: the share of result samples outside the band. */
static double outliers(const Table *ref, size_t c, const double *res, size_t stride, size_t rows) {
    enum { N = 1000, WIDTH = 20 };
    static double band[N], lo[N], hi[N], tb[N];
    double t0 = ref->v[0], t1 = ref->v[(ref->rows - 1) * ref->cols], mn = HUGE_VAL, mx = -HUGE_VAL;
    for (int i = 0; i < N; i++) {
        tb[i] = t0 + (t1 - t0) * i / (N - 1);
        band[i] = at(ref, c, tb[i]);
        mn = fmin(mn, band[i]);
        mx = fmax(mx, band[i]);
    }
    double w = mn == mx ? (mn == 0 ? 0.5 : fabs(mn) * 0.1) : (mx - mn) * 0.1;
    for (int i = 0; i < N; i++) { /* scipy's minimum/maximum_filter1d, size 20 */
        lo[i] = HUGE_VAL;
        hi[i] = -HUGE_VAL;
        for (int j = i - WIDTH / 2; j < i + WIDTH / 2; j++) {
            double y = band[j < 0 ? -j - 1 : j >= N ? 2 * N - j - 1 : j]; /* scipy's mode "reflect" */
            lo[i] = fmin(lo[i], y);
            hi[i] = fmax(hi[i], y);
        }
        lo[i] -= w;
        hi[i] += w;
    }
    size_t out = 0;
    for (size_t k = 0; k < rows; k++) {
        double t = res[k * stride], y = res[k * stride + 1 + (c - 1)];
        if (t <= t0 || t >= t1) continue;
        double f = (t - t0) / (t1 - t0) * (N - 1);
        size_t i = (size_t)f;
        double a = f - (double)i, l = lo[i] + a * (lo[i + 1] - lo[i]), u = hi[i] + a * (hi[i + 1] - hi[i]);
        if (y < l || y > u || isnan(y)) out++;
    }
    return (double)out / (double)rows;
}

static double option(const char *opt, const char *key) {
    const char *p = strstr(opt, key);
    if (!p || !(p = strchr(p, ','))) return NAN;
    return strtod(p + 1, NULL);
}

static int run(const char *fmu_dir, const char *folder, const char *model, int me, const char *result_dir) {
    char path[4096];
    snprintf(path, sizeof path, "%s/modelDescription.xml", fmu_dir);
    char *xml = slurp(path);
    Description d;
    if (!xml || !describe(xml, me, &d)) { fail("cannot read %s", path); return 0; }
    snprintf(path, sizeof path, "%s/%s_ref.opt", folder, model);
    char *opt = slurp(path);
    Table ref, in = {0};
    double t0 = opt ? option(opt, "StartTime") : NAN, t1 = opt ? option(opt, "StopTime") : NAN;
    double h = opt ? option(opt, "StepSize") : NAN;
    if (!(h > 0) || !(t1 > t0)) { fail("%s: no StartTime < StopTime and StepSize > 0", path); return 0; }
    snprintf(path, sizeof path, "%s/%s_ref.csv", folder, model);
    if (!read_table(path, &ref)) { fail("cannot read %s", path); return 0; }
    snprintf(path, sizeof path, "%s/%s_in.csv", folder, model);
    int has_inputs = read_table(path, &in);
    Run r = {0};
    r.in = &in;
    if ((has_inputs && in.cols - 1 > 256) || ref.cols - 1 > 64) { fail("more than 256 inputs or 64 outputs"); return 0; }
    for (size_t i = 1; has_inputs && i < in.cols; i++)
        if (!lookup(&d, in.names[i], &r.in_vr[r.n_in++])) { fail("no input %s in the FMU", in.names[i]); return 0; }
    for (size_t i = 1; i < ref.cols; i++)
        if (!lookup(&d, ref.names[i], &r.out_vr[r.n_out++])) { fail("no variable %s in the FMU", ref.names[i]); return 0; }
    long n = lround((t1 - t0) / h);
    if (n < 1 || n > 100000000) { fail("%ld steps from StartTime to StopTime", n); return 0; }
    r.out = malloc(sizeof(double) * (size_t)(n + 1) * (r.n_out + 1));
    if (!r.out) { fail("out of memory for %ld rows", n + 1); return 0; }
    if (!load(fmu_dir, &d, me)) return 0;
    Callbacks cb = {logger, calloc, free, NULL, NULL};
    r.c = fmi.instantiate(model, me ? 0 : 1, d.guid, "", &cb, 0, 0);
    if (!r.c) { fail("fmi2Instantiate refused"); return 0; }
    CALL("fmi2SetupExperiment", fmi.setup(r.c, 0, 0.0, t0, 1, t1));
    CALL("fmi2EnterInitializationMode", fmi.enter_init(r.c));
    int ok = me ? model_exchange(&r, &d, t0, h, n) : cosimulate(&r, t0, h, n);
    if (ok) CALL("fmi2Terminate", fmi.terminate(r.c));
    fmi.release(r.c);
    snprintf(path, sizeof path, "%s/%s_out.csv", result_dir, model);
    FILE *out = fopen(path, "w");
    if (!out) { fail("cannot write %s", path); return 0; }
    for (size_t c = 0; c < ref.cols; c++) fprintf(out, "%s\"%s\"", c ? "," : "", ref.names[c]);
    for (size_t k = 0; k < r.rows; k++) {
        fputc('\n', out);
        for (size_t c = 0; c <= r.n_out; c++) fprintf(out, "%s%.17g", c ? "," : "", r.out[k * (r.n_out + 1) + c]);
    }
    fputc('\n', out);
    fclose(out);
    if (!ok) return 0;
    if (r.rows < 2 || r.out[(r.rows - 1) * (r.n_out + 1)] < t1 - 1e-9 * fmax(1, fabs(t1))) {
        fail("the run ended before the stop time");
        return 0;
    }
    for (size_t c = 1; c < ref.cols; c++) {
        double share = outliers(&ref, c, r.out, r.n_out + 1, r.rows);
        if (share > 0.1) { fail("%.0f%% of %s outside the band (more than 10%%)", 100 * share, ref.names[c]); return 0; }
    }
    return 1;
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: %s FMU_DIR FOLDER RESULT_DIR\n", argv[0]);
        return 2;
    }
    char folder[4096];
    snprintf(folder, sizeof folder, "%s", argv[2]);
    for (char *p = folder; *p; p++)
        if (*p == '\\') *p = '/';
    size_t len = strlen(folder);
    while (len && folder[len - 1] == '/') folder[--len] = 0;
    const char *model = strrchr(folder, '/') ? strrchr(folder, '/') + 1 : folder;
    int me = strstr(folder, "/me/") != NULL;
    if (!me && !strstr(folder, "/cs/")) {
        fprintf(stderr, "%s is not under a cs or me folder\n", argv[2]);
        return 2;
    }
    int passed = run(argv[1], argv[2], model, me, argv[3]);
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", argv[3], passed ? "passed" : "failed");
    FILE *f = fopen(path, "w");
    if (!f) return 2;
    fclose(f);
    if (!passed) {
        snprintf(path, sizeof path, "%s/README.md", argv[3]);
        if ((f = fopen(path, "w"))) {
            fprintf(f, "# %s: failed\n\n%s\n", model, why);
            fclose(f);
        }
        fprintf(stderr, "%s: failed: %s\n", model, why);
    }
    return passed ? 0 : 1;
}
