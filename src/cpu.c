/* Which SIMD level the hot kernels run at.
 *
 * The kernels are compiled three times (portable, AVX2, AVX-512F) from the
 * same C; -ffp-contract=off and correctly rounded + - * / sqrt make every
 * level give the same bits, which tests/cli_simd.sh checks by forcing each
 * level with the VMR_SIMD environment variable (generic, avx2, avx512f). */
#include <stdlib.h>
#include <string.h>
#include "core.h"

int vmr_cpu_simd_level(void)
{
    static _Atomic int cached = -1;
    int lv = cached;
    if (lv >= 0)
        return lv;
    lv = VMR_SIMD_GENERIC;
#ifdef VMR_HAVE_SIMD
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f"))
        lv = VMR_SIMD_AVX512;
    else if (__builtin_cpu_supports("avx2"))
        lv = VMR_SIMD_AVX2;
    /* a request can only lower the level: the CPU must have what runs */
    const char *force = getenv("VMR_SIMD");
    if (force && strcmp(force, "generic") == 0)
        lv = VMR_SIMD_GENERIC;
    else if (force && strcmp(force, "avx2") == 0 && lv > VMR_SIMD_AVX2)
        lv = VMR_SIMD_AVX2;
#endif
    cached = lv;
    return lv;
}

const char *vmr_cpu_simd_name(int level)
{
    static const char *const names[] = {"generic", "avx2", "avx512f"};
    return level >= 0 && level <= VMR_SIMD_AVX512 ? names[level] : "unknown";
}

const char *vmr_simd(void) { return vmr_cpu_simd_name(vmr_cpu_simd_level()); }
