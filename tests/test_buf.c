/* The growable buffer of the in-memory writers (src/buf.h). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "testutil.h"
#include "buf.h"
#include "vmrheo/status.h"

static void test_append_and_printf(void **state)
{
    (void)state;
    vmr_buf b = {0};
    assert_int_equal(vmr_buf_append(&b, "abc", 3), 0);
    assert_int_equal(b.len, 3);
    assert_true(b.cap >= 256);
    /* grow well beyond the first reservation, by text and by bytes */
    for (int i = 0; i < 10000; i++)
        assert_int_equal(vmr_buf_printf(&b, "%d,", i), 0);
    assert_int_equal(b.data[b.len], '\0');
    assert_memory_equal(b.data, "abc0,1,2,", 9);
    assert_memory_equal(b.data + b.len - 5, "9999,", 5);
    size_t n = b.len;
    unsigned char big[5000];
    memset(big, 7, sizeof big);
    assert_int_equal(vmr_buf_append(&b, big, sizeof big), 0);
    assert_int_equal(b.len, n + sizeof big);
    assert_true(b.cap >= b.len);
    assert_int_equal(b.data[b.len - 1], 7);
    assert_int_equal(vmr_buf_append(&b, NULL, 0), 0);
    assert_false(b.failed);
    vmr_buf_free(&b);
    assert_null(b.data);
    assert_true(b.len == 0 && b.cap == 0);
}

/* The first reservation is exact (a file of known size), then it doubles. */
static void test_reserve(void **state)
{
    (void)state;
    vmr_buf b = {0};
    assert_int_equal(vmr_buf_reserve(&b, 100000), 0);
    assert_int_equal(b.cap, 100000);
    assert_int_equal(b.len, 0);
    b.len = 100000;
    assert_int_equal(vmr_buf_reserve(&b, 1), 0);
    assert_int_equal(b.cap, 200000);
    vmr_buf_free(&b);
}

/* A size that overflows is refused, the buffer keeps its contents and every
 * later call fails too (the writers check once at the end). */
static void test_overflow_is_sticky(void **state)
{
    (void)state;
    vmr_buf b = {0};
    assert_int_equal(vmr_buf_printf(&b, "kept"), 0);
    unsigned char *before = b.data;
    assert_int_equal(vmr_buf_reserve(&b, SIZE_MAX - 2), VMR_ERR_NOMEM);
    assert_true(b.failed);
    assert_non_null(strstr(vmr_error_detail(), "overflow"));
    assert_ptr_equal(b.data, before);
    assert_int_equal(b.len, 4);
    assert_memory_equal(b.data, "kept", 4);
    assert_int_equal(vmr_buf_append(&b, "x", 1), VMR_ERR_NOMEM);
    assert_int_equal(vmr_buf_printf(&b, "y"), VMR_ERR_NOMEM);
    assert_int_equal(b.len, 4);
    vmr_buf_free(&b);
    assert_false(b.failed);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_append_and_printf),
        cmocka_unit_test(test_reserve),
        cmocka_unit_test(test_overflow_is_sticky),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
