/* Helpers shared by the C tests. */
#include "support/testutil.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *join(const char *env, const char *dflt, const char *file, char *buf, size_t cap)
{
    const char *dir = getenv(env);
    if (!dir)
        dir = dflt;
    if (!dir || (size_t)snprintf(buf, cap, "%s/%s", dir, file) >= cap)
        return NULL;
    return buf;
}

const char *tu_model_path(const char *file, char *buf, size_t cap)
{
    return join("MBC_MODELS", "build/models", file, buf, cap);
}

const char *tu_shared_path(const char *file, char *buf, size_t cap)
{
    return join("MBC_SHARED", "../shared", file, buf, cap);
}

int tu_file_exists(const char *path)
{
    FILE *f = path ? fopen(path, "rb") : NULL;
    if (!f)
        return 0;
    fclose(f);
    return 1;
}

uint8_t *tu_read_file(const char *path, size_t *len)
{
    FILE *f = path ? fopen(path, "rb") : NULL;
    uint8_t *buf = NULL;
    long n;
    if (!f)
        return NULL;
    if (fseek(f, 0, SEEK_END) == 0 && (n = ftell(f)) >= 0 && fseek(f, 0, SEEK_SET) == 0) {
        buf = malloc(n ? (size_t)n : 1);
        if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) {
            free(buf);
            buf = NULL;
        }
        *len = (size_t)n;
    }
    fclose(f);
    return buf;
}

int tu_under_valgrind(void)
{
    const char *v = getenv("MBC_UNDER_VALGRIND");
    return v && strcmp(v, "1") == 0;
}
