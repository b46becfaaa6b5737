/* Shared declarations of the fuzz targets (libFuzzer entry point) and their
 * helpers. Each fuzz_*.c defines LLVMFuzzerTestOneInput; it is linked either
 * with libFuzzer (clang, -DVMR_FUZZ=ON) or with replay.c, the standalone
 * driver of the smoke tests in the normal build. */
#ifndef VMR_FUZZ_H
#define VMR_FUZZ_H

#include <stddef.h>
#include <stdint.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Write data to this process's scratch file (created on first use, removed
 * at exit) and return its path; NULL if it cannot be written. */
const char *fuzz_scratch_file(const uint8_t *data, size_t size);

/* Report a violated property and abort, so that libFuzzer and the replay
 * driver both record the input as a crash. */
_Noreturn void fuzz_fail(const char *what);

#endif
