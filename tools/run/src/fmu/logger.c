/* The FMI 2 logger callback is printf-style (variadic), which stable Rust cannot define:
   this formats the message and hands it to eps_run_fmi2_message (src/fmu/fmi2.rs) with the
   instance's environment, the master's message list. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

void eps_run_fmi2_message(void *environment, const char *instance, int status,
                          const char *category, const char *message);

void eps_run_fmi2_logger(void *environment, const char *instance, int status,
                         const char *category, const char *format, ...) {
    char small[1024];
    va_list args;
    va_start(args, format);
    int n = vsnprintf(small, sizeof small, format ? format : "(null)", args);
    va_end(args);
    if (n < 0) {
        eps_run_fmi2_message(environment, instance, status, category, "(a message that could not be formatted)");
        return;
    }
    if ((size_t)n < sizeof small) {
        eps_run_fmi2_message(environment, instance, status, category, small);
        return;
    }
    char *large = malloc((size_t)n + 1);
    if (large == NULL) {
        eps_run_fmi2_message(environment, instance, status, category, small);
        return;
    }
    va_start(args, format);
    vsnprintf(large, (size_t)n + 1, format, args);
    va_end(args);
    eps_run_fmi2_message(environment, instance, status, category, large);
    free(large);
}
