/* The FMI 2.0 callback functions an importer passes to fmi2Instantiate (fmi2FunctionTypes.h),
 * shared by the closed-loop importer (loop.c) and the cross-check one (xcheck.c). Status is
 * the includer's int status type. */
#ifndef FMI2_CALLBACKS_H
#define FMI2_CALLBACKS_H
typedef void (*Logger)(void *, const char *, Status, const char *, const char *, ...);
typedef struct {
    Logger logger;
    void *(*allocate)(size_t, size_t);
    void (*release)(void *);
    void (*step_finished)(void *, Status);
    void *environment;
} Callbacks;
#endif
