/* Saved states: round trip, and refusal of corrupt files with clear messages. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "testutil.h"

static vmr_sim *sheared(void)
{
    vmr_sim *s = vmr_test_sim(64, 3.85, 2);
    vmr_params p = *vmr_sim_params(s);
    p.rate = 0.02;
    p.shear_mode = VMR_SHEAR_STRESS;
    p.stress = 0.003;
    vmr_sim_set_params(s, &p);
    vmr_sim_run(s, 500);
    return s;
}

static void test_round_trip(void **state)
{
    vmr_sim *s = sheared();
    char *dir = vmr_test_tmpdir("state");
    assert_non_null(dir);
    char path[600];
    snprintf(path, sizeof path, "%s/s.state", dir);
    assert_int_equal(vmr_sim_save(s, path), 0);
    vmr_sim *t;
    assert_int_equal(vmr_sim_load(path, &t), 0);
    unsigned char *a, *b;
    size_t la, lb;
    vmr_sim_serialize(s, &a, &la);
    vmr_sim_serialize(t, &b, &lb);
    assert_int_equal(la, lb);
    assert_memory_equal(a, b, la);
    assert_true(vmr_sim_energy(s) == vmr_sim_energy(t));
    assert_true(vmr_sim_shear_rate(s) == vmr_sim_shear_rate(t));
    assert_int_equal(vmr_sim_params(t)->shear_mode, VMR_SHEAR_STRESS);
    free(a);
    free(b);
    vmr_sim_free(&s);
    vmr_sim_free(&t);
}

static int load_buf(const unsigned char *b, size_t n)
{
    vmr_sim *t = NULL;
    int st = vmr_sim_deserialize(b, n, &t);
    vmr_sim_free(&t);
    return st;
}

static void test_corrupt(void **state)
{
    vmr_sim *s = sheared();
    unsigned char *a;
    size_t n;
    vmr_sim_serialize(s, &a, &n);
    unsigned char *b = malloc(n);
    /* truncated at many places */
    for (size_t cut = 0; cut < n; cut += n / 37 + 1) {
        int st = load_buf(a, cut);
        assert_int_equal(st, VMR_ERR_TRUNCATED);
        assert_non_null(strstr(vmr_error_detail(), "truncated"));
    }
    /* one flipped byte anywhere is caught (the checksum covers every byte) */
    for (size_t pos = 0; pos < n; pos += n / 53 + 1) {
        memcpy(b, a, n);
        b[pos] ^= 0x40;
        int st = load_buf(b, n);
        assert_int_not_equal(st, VMR_OK);
    }
    memcpy(b, a, n);
    b[n / 2] ^= 1;
    assert_int_equal(load_buf(b, n), VMR_ERR_CHECKSUM);
    assert_non_null(strstr(vmr_error_detail(), "checksum"));
    memcpy(b, a, n);
    b[0] = 'X';
    assert_int_equal(load_buf(b, n), VMR_ERR_FORMAT);
    assert_non_null(strstr(vmr_error_detail(), "magic"));
    memcpy(b, a, n);
    b[8] = 99; /* version */
    assert_int_equal(load_buf(b, n), VMR_ERR_VERSION);
    assert_non_null(strstr(vmr_error_detail(), "version 99"));
    free(a);
    free(b);
    vmr_sim_free(&s);
}

/* vmr_sim_load(path) fails with status st and a detail containing text */
static void refused(const char *name, int st, const char *text)
{
    char p[600];
    vmr_sim *t = NULL;
    snprintf(p, sizeof p, "%s/tests/data/%s", VMR_SOURCE_DIR, name);
    assert_int_equal(vmr_sim_load(p, &t), st);
    assert_null(t);
    if (!strstr(vmr_error_detail(), text))
        fail_msg("%s: detail '%s' lacks '%s'", name, vmr_error_detail(), text);
}

static void test_committed_files(void **state)
{
    /* files committed under tests/data: an old version, corrupt ones, and
     * one whose checksum is right but whose clock is not (what only the
     * checks behind the checksum catch; a fuzz finding) */
    refused("version0.state", VMR_ERR_VERSION, "format version 0 is not supported (this is 1)");
    refused("badmagic.state", VMR_ERR_FORMAT, "not a vmrheo state file (bad magic)");
    refused("flipped.state", VMR_ERR_CHECKSUM, "checksum mismatch (stored f09d787e, computed 4d621b0f)");
    refused("truncated.state", VMR_ERR_TRUNCATED, "truncated at byte 5172 of 5272");
    refused("badclock.state", VMR_ERR_FORMAT, "invalid clock (time 1, strain 0.001, shear rate inf)");
    char p[600];
    vmr_sim *t = NULL;
    snprintf(p, sizeof p, "%s/tests/data/good.state", VMR_SOURCE_DIR);
    assert_int_equal(vmr_sim_load(p, &t), VMR_OK);
    assert_int_equal(vmr_sim_check(t), 0);
    vmr_sim_free(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_corrupt),
        cmocka_unit_test(test_committed_files),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
