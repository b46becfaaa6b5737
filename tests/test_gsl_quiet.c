/* The library's GSL error handler (src/gsl_quiet.c): quiet inside a quiet
 * region of the calling thread only, the previous handler everywhere else.
 * A process-wide swap of the handler (the library's former way) fails the
 * two-thread test: the quiet thread would silence the other one too. */
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

#include <pthread.h>
#include <stdio.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_sf_log.h>

#include "gsl_quiet.h"
#include "vmrheo/fit.h"

/* Calls of the handler installed before the library's (written by one
 * thread at a time: the threads below take turns through barriers). */
static volatile int calls;

static void counting_handler(const char *reason, const char *file, int line, int gsl_errno)
{
    (void)reason;
    (void)file;
    (void)line;
    (void)gsl_errno;
    calls++;
}

/* A GSL domain error: ln of a negative number. */
static int domain_error(void)
{
    gsl_sf_result r;
    return gsl_sf_log_e(-1.0, &r);
}

static void test_quiet_region(void **state)
{
    (void)state;
    int before = calls;
    vmr_gsl_quiet_begin();
    assert_true(vmr_gsl_quiet_active());
    assert_int_equal(domain_error(), GSL_EDOM); /* reported by the return code only */
    vmr_gsl_quiet_begin(); /* nested */
    vmr_gsl_quiet_end();
    assert_true(vmr_gsl_quiet_active());
    assert_int_equal(domain_error(), GSL_EDOM);
    assert_int_equal(calls, before);
    vmr_gsl_quiet_end();
    assert_false(vmr_gsl_quiet_active());
    /* outside: the previous handler is called */
    assert_int_equal(domain_error(), GSL_EDOM);
    assert_int_equal(calls, before + 1);
    /* a library call whose GSL routine fails inside its quiet region */
    double x[3] = {1, 1, 1}, y[3] = {1, 2, 3};
    vmr_fit_result fr;
    assert_int_equal(vmr_fit_line(x, y, NULL, 3, &fr), VMR_ERR_INVALID);
    assert_false(vmr_gsl_quiet_active());
    assert_int_equal(domain_error(), GSL_EDOM);
    assert_int_equal(calls, before + 2);
}

static pthread_barrier_t inside, raised;
static int loud_saw_quiet = -1;

/* Enters a quiet region, lets the other thread raise, then raises itself. */
static void *quiet_thread(void *arg)
{
    (void)arg;
    vmr_gsl_quiet_begin();
    pthread_barrier_wait(&inside);
    pthread_barrier_wait(&raised);
    domain_error();
    vmr_gsl_quiet_end();
    return NULL;
}

/* Raises while the other thread is inside its quiet region. */
static void *loud_thread(void *arg)
{
    (void)arg;
    pthread_barrier_wait(&inside);
    loud_saw_quiet = vmr_gsl_quiet_active();
    domain_error();
    pthread_barrier_wait(&raised);
    return NULL;
}

static void test_two_threads(void **state)
{
    (void)state;
    int before = calls;
    assert_int_equal(pthread_barrier_init(&inside, NULL, 2), 0);
    assert_int_equal(pthread_barrier_init(&raised, NULL, 2), 0);
    pthread_t q, l;
    assert_int_equal(pthread_create(&q, NULL, quiet_thread, NULL), 0);
    assert_int_equal(pthread_create(&l, NULL, loud_thread, NULL), 0);
    pthread_join(q, NULL);
    pthread_join(l, NULL);
    pthread_barrier_destroy(&inside);
    pthread_barrier_destroy(&raised);
    /* the loud thread's error reached the handler, the quiet thread's did not */
    assert_int_equal(loud_saw_quiet, 0);
    assert_int_equal(calls, before + 1);
}

int main(void)
{
    /* the program's own handler, installed before the library's first quiet
     * region: the library forwards to it */
    gsl_set_error_handler(counting_handler);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_quiet_region),
        cmocka_unit_test(test_two_threads),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
