/* Dynamics: free diffusion, affine flow, reproducibility and run splitting. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "testutil.h"

/* With KA = KP = 0 and no T1s each vertex is a free Brownian walker:
 * <|dr|^2> = 4 (T / xi) t. r^2 / (4 D t) is exponential (variance 1), so the
 * mean over n vertices has a relative standard error 1/sqrt(n); we allow 5 of
 * those. */
static void test_free_diffusion(void **state)
{
    vmr_params p;
    vmr_params_default(&p);
    p.N = 400;
    p.KA = p.KP = 0;
    p.t1_threshold = 0;
    p.rate = 0;
    p.T = 0.01;
    p.xi = 2.0;
    vmr_sim *s;
    assert_int_equal(vmr_sim_create(&p, &s), 0);
    int nv = vmr_sim_nverts(s);
    double Lx, Ly;
    vmr_sim_box(s, &Lx, &Ly, NULL);
    double *ux = malloc(nv * sizeof *ux), *uy = malloc(nv * sizeof *uy);
    double *px = malloc(nv * sizeof *px), *py = malloc(nv * sizeof *py);
    double *x0 = malloc(nv * sizeof *x0), *y0 = malloc(nv * sizeof *y0);
    for (int v = 0; v < nv; v++) {
        ux[v] = px[v] = x0[v] = vmr_sim_x(s)[v];
        uy[v] = py[v] = y0[v] = vmr_sim_y(s)[v];
    }
    const int checks[] = {100, 1000, 5000};
    int step = 0;
    for (int c = 0; c < 3; c++) {
        while (step < checks[c]) {
            vmr_sim_step(s);
            step++;
            for (int v = 0; v < nv; v++) { /* unwrap the per-step moves */
                double dx = vmr_sim_x(s)[v] - px[v], dy = vmr_sim_y(s)[v] - py[v];
                dx -= nearbyint(dx / Lx) * Lx;
                dy -= nearbyint(dy / Ly) * Ly;
                ux[v] += dx;
                uy[v] += dy;
                px[v] = vmr_sim_x(s)[v];
                py[v] = vmr_sim_y(s)[v];
            }
        }
        double t = step * p.dt, msd = 0, mx = 0, my = 0;
        for (int v = 0; v < nv; v++) {
            double dx = ux[v] - x0[v], dy = uy[v] - y0[v];
            msd += dx * dx + dy * dy;
            mx += dx;
            my += dy;
        }
        msd /= nv;
        double expect = 4 * p.T / p.xi * t;
        print_message("t = %g: MSD %.5g, 4Tt/xi = %.5g (ratio %.4f)\n", t, msd, expect, msd / expect);
        assert_true(fabs(msd / expect - 1) < 5 / sqrt((double)nv));
        /* no drift: mean displacement ~ N(0, 2Dt/n) */
        assert_true(fabs(mx / nv) < 5 * sqrt(2 * p.T / p.xi * t / nv));
    }
    free(ux);
    free(uy);
    free(px);
    free(py);
    free(x0);
    free(y0);
    vmr_sim_free(&s);
}

/* At T = 0 with no forces, a vertex follows the affine flow x += gdot y dt. */
static void test_affine_flow(void **state)
{
    vmr_params p;
    vmr_params_default(&p);
    p.N = 64;
    p.KA = p.KP = 0;
    p.T = 0;
    p.t1_threshold = 0;
    p.rate = 0.01;
    vmr_sim *s;
    assert_int_equal(vmr_sim_create(&p, &s), 0);
    int nv = vmr_sim_nverts(s);
    double *x0 = malloc(nv * sizeof *x0), *y0 = malloc(nv * sizeof *y0);
    memcpy(x0, vmr_sim_x(s), nv * sizeof *x0);
    memcpy(y0, vmr_sim_y(s), nv * sizeof *y0);
    double Lx, Ly, off;
    vmr_sim_run(s, 10);
    vmr_sim_box(s, &Lx, &Ly, &off);
    for (int v = 0; v < nv; v++) {
        double dx = vmr_sim_x(s)[v] - (x0[v] + 10 * p.dt * p.rate * y0[v]);
        dx -= nearbyint(dx / Lx) * Lx;
        assert_true(fabs(dx) < 1e-12);
        assert_true(vmr_sim_y(s)[v] == y0[v]);
    }
    assert_true(fabs(vmr_sim_strain(s) - 10 * p.dt * p.rate) < 1e-15);
    assert_true(fabs(off - 10 * p.dt * p.rate * Ly) < 1e-12);
    free(x0);
    free(y0);
    vmr_sim_free(&s);
}

static int same_state(const vmr_sim *a, const vmr_sim *b)
{
    int nv = vmr_sim_nverts(a);
    return nv == vmr_sim_nverts(b) && memcmp(vmr_sim_x(a), vmr_sim_x(b), nv * sizeof(double)) == 0 &&
           memcmp(vmr_sim_y(a), vmr_sim_y(b), nv * sizeof(double)) == 0 &&
           vmr_sim_t1_count(a) == vmr_sim_t1_count(b);
}

static vmr_sim *thermal(uint64_t seed)
{
    vmr_sim *s = vmr_test_sim(100, 3.9, 3);
    vmr_params p = *vmr_sim_params(s);
    p.seed = seed;
    p.T = 2e-3;
    p.rate = 0.01;
    vmr_sim_set_params(s, &p);
    return s;
}

static void test_reproducible(void **state)
{
    vmr_sim *a = thermal(42), *b = thermal(42), *c = thermal(43);
    vmr_sim_run(a, 2000);
    vmr_sim_run(b, 2000);
    vmr_sim_run(c, 2000);
    assert_true(same_state(a, b));
    assert_false(same_state(a, c));
    assert_true(vmr_sim_t1_count(a) > 0);
    /* split into pieces through a save/load cycle: bitwise the same */
    vmr_sim *d = thermal(42);
    vmr_sim_run(d, 777);
    unsigned char *buf;
    size_t len;
    assert_int_equal(vmr_sim_serialize(d, &buf, &len), 0);
    vmr_sim *e;
    assert_int_equal(vmr_sim_deserialize(buf, len, &e), 0);
    free(buf);
    vmr_sim_run(e, 2000 - 777);
    assert_true(same_state(a, e));
    vmr_sim_free(&a);
    vmr_sim_free(&b);
    vmr_sim_free(&c);
    vmr_sim_free(&d);
    vmr_sim_free(&e);
}


/* A blow-up is a status of its own, never a silent NaN (docs/reliability.md
 * "Numerical blow-up"): clearly unstable parameters are refused; a dt above
 * the stability limit but not refused stops vmr_sim_run within steps with
 * VMR_ERR_BLOWUP and a detail naming the step, the quantity and the cause; a
 * non-finite state cannot be written under any name, does not read as
 * minimised, and absurd moves of the box or of a vertex leave the int image
 * counts in range (UBSan in the sanitizer build). */
static void test_blowup(void **state)
{
    (void)state;
    assert_string_equal(vmr_strerror(VMR_ERR_BLOWUP), "numerical blow-up");
    vmr_params p;
    vmr_params_default(&p);
    p.N = 36;
    p.dt = 0.2; /* dt (5 KA max A0 + 16 KP) / xi = 4.4 */
    assert_int_equal(vmr_params_check(&p), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "dynamics.dt = 0.2 is unstable for tissue.KA = 1, tissue.KP = 1"));
    p.dt = 0.01;
    p.shear_mode = VMR_SHEAR_STRESS;
    p.B = 1e9;
    assert_int_equal(vmr_params_check(&p), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "shear.B = 1e+09 is unstable"));
    p.shear_mode = VMR_SHEAR_RATE;
    p.rate = 1e3;
    assert_int_equal(vmr_params_check(&p), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "shear.rate = 1000"));
    p.rate = 1e-3;
    p.dt = 0.15; /* above the limit (about 0.09), below the refusal */
    p.T = 0;
    assert_int_equal(vmr_params_check(&p), VMR_OK);
    vmr_sim *s;
    assert_int_equal(vmr_sim_create(&p, &s), 0);
    assert_int_equal(vmr_sim_run(s, 1000), VMR_ERR_BLOWUP);
    print_message("%s\n", vmr_error_detail());
    assert_true(vmr_sim_step_count(s) < 50);
    assert_non_null(strstr(vmr_error_detail(), "numerical blow-up at step "));
    assert_non_null(strstr(vmr_error_detail(), "the force on vertex "));
    assert_non_null(strstr(vmr_error_detail(), "Likely cause: dynamics.dt = 0.15 is too large"));
    vmr_sim_free(&s);

    /* a NaN vertex: not written, not minimised, stepping reports it */
    p.dt = 0.01;
    assert_int_equal(vmr_sim_create(&p, &s), 0);
    char *dir = vmr_test_tmpdir("blowup");
    char path[600];
    snprintf(path, sizeof path, "%s/nan.state", dir);
    vmr_sim_move_vertex(s, 3, NAN, 0.5);
    assert_true(isnan(vmr_sim_x(s)[3]));
    assert_int_equal(vmr_sim_save(s, path), VMR_ERR_BLOWUP);
    assert_non_null(strstr(vmr_error_detail(), "refusing to write a non-finite state"));
    assert_int_equal(vmr_test_system("test ! -e '%s' && ! ls '%s' | grep -q tmp", path, dir), 0);
    assert_true(isnan(vmr_sim_max_force(s)));
    long it = 0;
    assert_int_not_equal(vmr_sim_minimize(s, 1e-8, 100, &it), VMR_OK);
    assert_int_equal(vmr_sim_step(s), VMR_ERR_BLOWUP);
    assert_non_null(strstr(vmr_error_detail(), "numerical blow-up at step 1 "));
    vmr_sim_free(&s);

    /* absurd offsets and vertex moves: the image counts stay in range */
    assert_int_equal(vmr_sim_create(&p, &s), 0);
    double Lx, Ly, off0, off;
    vmr_sim_box(s, &Lx, &Ly, &off0);
    vmr_sim_affine_shear(s, 1e300 / Ly);
    vmr_sim_box(s, NULL, NULL, &off);
    assert_true(off == off0); /* refused, not reduced */
    vmr_sim_affine_shear(s, -1e300 / Ly);
    for (int k = 0; k < 6; k++) /* 5e8 box lengths each: the counts would pass 2^31 */
        vmr_sim_move_vertex(s, 0, vmr_sim_x(s)[0] + 5e8 * Lx, vmr_sim_y(s)[0]);
    assert_int_equal(vmr_sim_step(s), VMR_ERR_BLOWUP);
    vmr_sim_free(&s);
}

/* The stop callback ends vmr_sim_run and FIRE between two steps with
 * VMR_ERR_INTERRUPTED. */
static int stop_after(void *user)
{
    int *n = user;
    return (*n)-- <= 0;
}

static void test_stop_callback(void **state)
{
    vmr_sim *s = vmr_test_sim(36, 3.9, 2);
    assert_non_null(s);
    long step0 = vmr_sim_step_count(s);
    int n = 5;
    vmr_sim_set_stop_callback(s, stop_after, &n);
    assert_int_equal(vmr_sim_run(s, 100), VMR_ERR_INTERRUPTED);
    assert_int_equal(vmr_sim_step_count(s) - step0, 5);
    n = 3;
    long it = -1;
    assert_int_equal(vmr_sim_minimize(s, 1e-14, 1000000, &it), VMR_ERR_INTERRUPTED);
    assert_int_equal(it, 3);
    vmr_sim *c = NULL;
    assert_int_equal(vmr_sim_copy(s, &c), 0);
    n = 0;
    assert_int_equal(vmr_sim_run(c, 10), VMR_OK); /* a copy has no callback */
    vmr_sim_set_stop_callback(s, NULL, NULL);
    assert_int_equal(vmr_sim_run(s, 10), VMR_OK);
    vmr_sim_free(&c);
    vmr_sim_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_free_diffusion),
        cmocka_unit_test(test_affine_flow),
        cmocka_unit_test(test_reproducible),
        cmocka_unit_test(test_blowup),
        cmocka_unit_test(test_stop_callback),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
