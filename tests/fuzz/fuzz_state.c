/* Fuzz target: the saved-state and checkpoint reader (src/state.c).
 *
 * Every input is read twice by vmr_sim_deserialize: as it is (magic,
 * version, size and checksum checks), and with its header repaired (magic,
 * version 1, the declared size and the CRC-32 set to match), so that
 * mutations reach the record parser and the topology checks behind the
 * checksum. A state that is accepted must then
 *  - serialise and read back to the same bytes,
 *  - pass the invariant check (vmr_sim_check) and survive the library's
 *    use of it: observables and, with tame parameters, two steps of the
 *    dynamics (what `vmrheo run --resume` does with it),
 *  - load the same through the file API with its metadata, the checkpoint
 *    path: vmr_sim_load_meta, the metadata parsed as JSON and its stored
 *    configuration parsed and validated as `vmrheo run --resume` does.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>
#include <zlib.h>

#include "config.h"
#include "fuzz.h"
#include "vmrheo/sim.h"

static void use_config_text(const char *text)
{
    vmr_cli_config c;
    char err[1024];
    vmr_cli_config_default(&c);
    if (vmr_cli_config_load_string(&c, text, "checkpoint config", err, sizeof err) == 0)
        (void)vmr_cli_config_validate(&c, err, sizeof err);
}

/* The checkpoint metadata as the CLI reads it: JSON with numbers and
 * strings, "user" holding the run's configuration as INI text. */
static void use_meta(const char *meta)
{
    cJSON *m = cJSON_Parse(meta);
    if (!m)
        return;
    const char *num[] = {"ts_bytes", "step0", "t1_0"};
    for (size_t i = 0; i < sizeof num / sizeof num[0]; i++) {
        cJSON *x = cJSON_GetObjectItem(m, num[i]);
        if (cJSON_IsNumber(x))
            (void)x->valuedouble;
    }
    cJSON *u = cJSON_GetObjectItem(m, "user");
    if (cJSON_IsString(u) && u->valuestring)
        use_config_text(u->valuestring);
    cJSON_Delete(m);
}

/* Parameters of the order of the paper's: two steps cannot blow up. */
static int tame(const vmr_params *p)
{
    for (int i = 0; i < p->n_species; i++)
        if (!(p->A0[i] >= 0.1 && p->A0[i] <= 10))
            return 0;
    return p->dt <= 0.01 && p->T <= 0.1 && p->KA <= 10 && p->KP <= 10 && p->p0 <= 10 && p->xi >= 0.1 &&
           p->xi <= 10 && fabs(p->rate) <= 0.1 && fabs(p->stress) <= 0.1 && p->B <= 10;
}

static void check_accepted(vmr_sim *s, const unsigned char *buf, size_t len)
{
    unsigned char *a = NULL, *b = NULL;
    size_t la = 0, lb = 0;
    if (vmr_sim_serialize(s, &a, &la) != VMR_OK)
        return; /* out of memory only */
    vmr_sim *t = NULL;
    if (vmr_sim_deserialize(a, la, &t) != VMR_OK)
        fuzz_fail("an accepted state does not read back after serialisation");
    if (vmr_sim_serialize(t, &b, &lb) != VMR_OK || la != lb || memcmp(a, b, la) != 0)
        fuzz_fail("the serialisation of an accepted state is not stable");
    free(a);
    free(b);
    vmr_sim_free(&t);

    /* the checkpoint path: same bytes through the file API, with metadata */
    const char *path = fuzz_scratch_file(buf, len);
    if (path) {
        char *meta = NULL;
        if (vmr_sim_load_meta(path, &t, &meta) != VMR_OK)
            fuzz_fail("vmr_sim_load_meta refuses a state vmr_sim_deserialize accepts");
        vmr_sim_free(&t);
        if (meta)
            use_meta(meta);
        free(meta);
    }

    /* what a run does with a loaded state; the steps only with tame
     * parameters: extreme ones (a huge dt, rate, T, gain or modulus) blow
     * the dynamics up whatever the state, a finding of its own (src/box.c,
     * docs/reliability.md) that is not the reader's */
    if (vmr_sim_check(s) != VMR_OK)
        fuzz_fail("an accepted state fails vmr_sim_check");
    vmr_observables o;
    vmr_sim_observe(s, &o);
    if (tame(vmr_sim_params(s)))
        (void)vmr_sim_run(s, 2);
}

static void read_one(const unsigned char *buf, size_t len)
{
    vmr_sim *s = NULL;
    int st = vmr_sim_deserialize(buf, len, &s);
    if (st == VMR_OK) {
        if (!s)
            fuzz_fail("vmr_sim_deserialize succeeded without a simulation");
        check_accepted(s, buf, len);
    } else if (s) {
        fuzz_fail("vmr_sim_deserialize failed but returned a simulation");
    }
    vmr_sim_free(&s);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    read_one(data, size);
    if (size < 28)
        return 0;
    /* repaired header: reach the records behind the checksum */
    unsigned char *b = malloc(size);
    if (!b)
        return 0;
    memcpy(b, data, size);
    const uint32_t ver = 1;
    const uint64_t total = size;
    memcpy(b, "VMRSTATE", 8);
    memcpy(b + 8, &ver, 4);
    memcpy(b + 16, &total, 8);
    uint32_t crc = (uint32_t)crc32(0L, b, (uInt)(size - 4));
    memcpy(b + size - 4, &crc, 4);
    if (memcmp(b, data, size) != 0)
        read_one(b, size);
    free(b);
    return 0;
}
