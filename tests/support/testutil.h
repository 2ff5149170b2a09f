/* Helpers shared by the C tests (host only: stdio and heap allowed here). */
#ifndef MBC_TESTUTIL_H
#define MBC_TESTUTIL_H

#include <stddef.h>
#include <stdint.h>

/* Path of a file in $MBC_MODELS (packed models built by make), or NULL. */
const char *tu_model_path(const char *file, char *buf, size_t cap);
/* Path in $MBC_SHARED (../shared: third-party data), or NULL if unset. */
const char *tu_shared_path(const char *file, char *buf, size_t cap);
/* Read a whole file into a malloc'd buffer of exactly its size; NULL if absent. */
uint8_t *tu_read_file(const char *path, size_t *len);
int tu_file_exists(const char *path);
/* 1 when running under valgrind (make sets MBC_UNDER_VALGRIND): long loops shrink. */
int tu_under_valgrind(void);

#endif
