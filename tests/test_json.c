/* vmr_json_print_exact (vmrheo/io.h): every finite double written to a JSON
 * file reads back as the same double, keys and structure kept. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cjson/cJSON.h>
#include "testutil.h"
#include "vmrheo/io.h"

/* Doubles of every exponent from about 1e-30 to 1e30 and random mantissas
 * (splitmix64, fixed seed), both signs. */
static double sample(uint64_t *z)
{
    uint64_t x = (*z += 0x9e3779b97f4a7c15ULL);
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    x ^= x >> 31;
    double m = 1.0 + (double)(x >> 12) * 0x1p-52;
    int e = (int)((x >> 3) % 200) - 100;
    return ((x & 1) ? -1.0 : 1.0) * ldexp(m, e);
}

static int same(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

/* Print, parse, and compare n numbers bit for bit, in an array and under
 * keys of an object nested below it; returns how many came back different. */
static int round_trip(const double *x, int n, int formatted)
{
    cJSON *root = cJSON_CreateObject(), *arr = cJSON_CreateDoubleArray(x, n), *obj = cJSON_CreateObject();
    assert_non_null(root);
    cJSON_AddItemToObject(root, "values", arr);
    cJSON_AddItemToObject(root, "named", obj);
    char key[32];
    for (int i = 0; i < n; i++) {
        snprintf(key, sizeof key, "k%d", i);
        cJSON_AddNumberToObject(obj, key, x[i]);
    }
    char *txt = vmr_json_print_exact(root, formatted);
    assert_non_null(txt);
    cJSON *back = cJSON_Parse(txt);
    assert_non_null(back);
    const cJSON *va = cJSON_GetObjectItemCaseSensitive(back, "values");
    const cJSON *vo = cJSON_GetObjectItemCaseSensitive(back, "named");
    assert_true(cJSON_IsArray(va) && cJSON_IsObject(vo));
    assert_int_equal(cJSON_GetArraySize(va), n);
    int bad = 0;
    for (int i = 0; i < n; i++) {
        const cJSON *a = cJSON_GetArrayItem(va, i);
        snprintf(key, sizeof key, "k%d", i);
        const cJSON *o = cJSON_GetObjectItemCaseSensitive(vo, key); /* the key survived */
        assert_true(cJSON_IsNumber(a));
        assert_true(cJSON_IsNumber(o));
        bad += !same(a->valuedouble, x[i]) + !same(o->valuedouble, x[i]);
    }
    /* the document given was not changed */
    assert_true(cJSON_IsNumber(cJSON_GetArrayItem(arr, 0)));
    cJSON_Delete(back);
    cJSON_Delete(root);
    free(txt);
    return bad;
}

static void test_exact_round_trip(void **state)
{
    (void)state;
    enum { N = 20000 };
    double *x = malloc(N * sizeof *x);
    assert_non_null(x);
    uint64_t z = 42;
    for (int i = 0; i < N; i++)
        x[i] = sample(&z);
    /* the cases cJSON's 15 digits get wrong, and ones it gets right */
    x[0] = 0.1 + 0.2;
    x[1] = 0.033333333333333895;
    x[2] = 1.0 / 3.0;
    x[3] = 0.5;
    x[4] = 3.0;
    x[5] = -1e-300;
    x[6] = 2.9999999999997806;
    assert_int_equal(round_trip(x, N, 1), 0);
    assert_int_equal(round_trip(x, N, 0), 0);
    free(x);
}

/* Integers keep cJSON's own form, short numbers theirs (the files stay
 * readable), and non-finite numbers are null as before. */
static void test_forms(void **state)
{
    (void)state;
    cJSON *root = cJSON_CreateObject();
    cJSON_AddNumberToObject(root, "i", 42);
    cJSON_AddNumberToObject(root, "h", 0.25);
    cJSON_AddNumberToObject(root, "t", 0.1 + 0.2);
    cJSON_AddNumberToObject(root, "n", NAN);
    cJSON_AddStringToObject(root, "s", "1.5");
    char *txt = vmr_json_print_exact(root, 0);
    assert_non_null(txt);
    assert_string_equal(txt, "{\"i\":42,\"h\":0.25,\"t\":0.30000000000000004,\"n\":null,\"s\":\"1.5\"}");
    free(txt);
    cJSON_Delete(root);
    assert_null(vmr_json_print_exact(NULL, 1));
}

/* A document that is a number alone (valid JSON) is exact too. */
static void test_scalar_document(void **state)
{
    (void)state;
    const double x = 0.1 + 0.2;
    cJSON *root = cJSON_CreateNumber(x);
    char *txt = vmr_json_print_exact(root, 1);
    assert_non_null(txt);
    assert_string_equal(txt, "0.30000000000000004");
    cJSON *back = cJSON_Parse(txt);
    assert_true(cJSON_IsNumber(back) && same(back->valuedouble, x));
    assert_true(cJSON_IsNumber(root)); /* the document given was not changed */
    cJSON_Delete(back);
    cJSON_Delete(root);
    free(txt);
}

/* -0.0 keeps its sign (it equals its int value 0, which cJSON may print as
 * "0"), alone and inside an object. */
static void test_negative_zero(void **state)
{
    (void)state;
    cJSON *root = cJSON_CreateObject();
    cJSON_AddNumberToObject(root, "z", -0.0);
    char *txt = vmr_json_print_exact(root, 0);
    assert_non_null(txt);
    cJSON *back = cJSON_Parse(txt);
    cJSON *z = cJSON_GetObjectItemCaseSensitive(back, "z");
    assert_true(cJSON_IsNumber(z) && z->valuedouble == 0.0 && signbit(z->valuedouble));
    cJSON_Delete(back);
    free(txt);
    cJSON_Delete(root);
    root = cJSON_CreateNumber(-0.0);
    txt = vmr_json_print_exact(root, 1);
    assert_non_null(txt);
    assert_true(signbit(strtod(txt, NULL)) && strtod(txt, NULL) == 0.0);
    free(txt);
    cJSON_Delete(root);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exact_round_trip),
        cmocka_unit_test(test_forms),
        cmocka_unit_test(test_scalar_document),
        cmocka_unit_test(test_negative_zero),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
