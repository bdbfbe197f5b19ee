/* The FMI 2.0 logger callback is variadic (printf-like), which stable Rust cannot
 * define. This shim formats the message with vsnprintf and forwards the finished text
 * to the sink the host stored at the start of the component environment. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*exo_log_sink_fn)(void *env, const char *instance, int status,
                                const char *category, const char *message);

/* Layout shared with `logger::LogEnv` (repr(C)): the sink is the first field. */
typedef struct {
    exo_log_sink_fn sink;
} exo_log_env;

void fmi2_host_logger(void *env, const char *instance, int status,
                             const char *category, const char *message, ...) {
    char small[1024];
    char *text = small;
    char *heap = NULL;
    va_list ap;
    if (message == NULL) message = "(null message)";
    va_start(ap, message);
    int n = vsnprintf(small, sizeof small, message, ap);
    va_end(ap);
    if (n < 0) {
        text = (char *)message; /* formatting failed: pass the format itself */
    } else if ((size_t)n >= sizeof small) {
        heap = (char *)malloc((size_t)n + 1);
        if (heap != NULL) {
            va_start(ap, message);
            vsnprintf(heap, (size_t)n + 1, message, ap);
            va_end(ap);
            text = heap;
        } /* else: keep the truncated text */
    }
    exo_log_env *e = (exo_log_env *)env;
    if (e != NULL && e->sink != NULL) {
        e->sink(env, instance, status, category, text);
    } else {
        fprintf(stderr, "[%s] status %d [%s] %s\n", instance ? instance : "?", status,
                category ? category : "", text);
    }
    free(heap);
}
