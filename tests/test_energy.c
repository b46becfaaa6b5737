/* Energy, forces and stress against finite differences and analytic results. */
#include <math.h>
#include <stdlib.h>
#include "testutil.h"
#include "core.h"

static void test_forces_unsheared(void **state)
{
    for (uint64_t seed = 1; seed <= 3; seed++) {
        vmr_sim *s = vmr_test_sim(64, 3.6 + 0.15 * seed, seed);
        assert_non_null(s);
        double err = vmr_test_force_fd_error(s, 1e-6);
        print_message("seed %llu: force FD relative error %.3g\n", (unsigned long long)seed, err);
        assert_true(err < 1e-6);
        vmr_sim_free(&s);
    }
}

static void test_forces_sheared(void **state)
{
    vmr_sim *s = vmr_test_sim(64, 3.8, 11);
    vmr_params p = *vmr_sim_params(s);
    p.rate = 0.05;
    p.T = 1e-3;
    assert_int_equal(vmr_sim_set_params(s, &p), 0);
    assert_int_equal(vmr_sim_run(s, 300), 0); /* strain 0.15: non-zero Lees-Edwards offset */
    vmr_sim_affine_shear(s, 0.37);
    double off;
    vmr_sim_box(s, NULL, NULL, &off);
    assert_true(off > 0.1);
    double err = vmr_test_force_fd_error(s, 1e-6);
    print_message("sheared: force FD relative error %.3g (offset %.3g)\n", err, off);
    assert_true(err < 1e-6);
    vmr_sim_free(&s);
}

static void test_stress_virial_fd(void **state)
{
    for (uint64_t seed = 4; seed <= 5; seed++) {
        vmr_sim *s = vmr_test_sim(100, 3.75, seed);
        vmr_params p = *vmr_sim_params(s);
        p.rate = 0.02;
        vmr_sim_set_params(s, &p);
        vmr_sim_run(s, 500);
        double Lx, Ly;
        vmr_sim_box(s, &Lx, &Ly, NULL);
        double A = Lx * Ly, h = 1e-6;
        double sv[3], sp[3];
        vmr_sim_stress(s, VMR_STRESS_VIRIAL, sv);
        vmr_sim_stress(s, VMR_STRESS_PAPER, sp);
        vmr_sim_affine_shear(s, h);
        double ep = vmr_sim_energy(s);
        vmr_sim_affine_shear(s, -2 * h);
        double em = vmr_sim_energy(s);
        vmr_sim_affine_shear(s, h);
        double fd = (ep - em) / (2 * h) / A;
        print_message("sigma_xy virial %.10g, FD %.10g, paper %.10g\n", sv[1], fd, sp[1]);
        assert_true(fabs(sv[1] - fd) < 1e-6 * fabs(fd) + 1e-9);
        assert_true(fabs(sp[1] - 0.5 * sv[1]) <= 1e-14 * fabs(sv[1]));
        /* diagonal components against affine stretches of the box */
        for (int d = 0; d < 2; d++) {
            double exx = d == 0 ? h : 0, eyy = d == 1 ? h : 0;
            vmr_sim *c;
            vmr_sim_copy(s, &c);
            vmr_sim_affine_stretch(c, exx, eyy);
            double e1 = vmr_sim_energy(c);
            vmr_sim_free(&c);
            vmr_sim_copy(s, &c);
            vmr_sim_affine_stretch(c, -exx, -eyy);
            double e2 = vmr_sim_energy(c);
            vmr_sim_free(&c);
            double fdd = (e1 - e2) / (2 * h) / A;
            double v = d == 0 ? sv[0] : sv[2];
            print_message("sigma_%s virial %.10g, FD %.10g\n", d == 0 ? "xx" : "yy", v, fdd);
            assert_true(fabs(v - fdd) < 1e-6 * (fabs(fdd) + 1e-3));
        }
        vmr_sim_free(&s);
    }
}

static void test_cell_stress_mean(void **state)
{
    vmr_sim *s = vmr_test_sim(100, 3.8, 9);
    vmr_params p = *vmr_sim_params(s);
    p.rate = 0.02;
    vmr_sim_set_params(s, &p);
    vmr_sim_run(s, 300);
    int n = vmr_sim_ncells(s);
    double *cs = malloc(3 * n * sizeof *cs);
    for (int conv = 0; conv < 2; conv++) {
        vmr_sim_cell_stress(s, conv, cs);
        double m[3] = {0}, atot = 0;
        for (int c = 0; c < n; c++) {
            double a = vmr_sim_cell_area(s, c);
            atot += a;
            for (int k = 0; k < 3; k++)
                m[k] += a * cs[3 * c + k];
        }
        double g[3];
        vmr_sim_stress(s, conv, g);
        for (int k = 0; k < 3; k++)
            assert_true(fabs(m[k] / atot - g[k]) < 1e-12 * (fabs(g[k]) + 1e-3));
    }
    free(cs);
    vmr_sim_free(&s);
}


static void test_hexagon_energy(void **state)
{
    const double p0s[] = {3.5, 3.65, 3.72, 3.75, 3.9, 4.1};
    const double a = 1.1; /* cell area sqrt(3)/2 a^2 = 1.0479, off the target */
    for (size_t i = 0; i < sizeof p0s / sizeof p0s[0]; i++) {
        vmr_sim *s = vmr_test_hex_tissue(p0s[i], 6, 6, a);
        assert_non_null(s);
        assert_int_equal(vmr_sim_check(s), 0);
        double A = sqrt(3.0) / 2 * a * a;
        double P = sqrt(8 * sqrt(3.0) * A); /* = 6 a / sqrt(3) */
        double expect = 36 * ((A - 1) * (A - 1) + (P - p0s[i]) * (P - p0s[i]));
        double E = vmr_sim_energy(s);
        print_message("p0 %.2f: E %.15g analytic %.15g, max|F| %.2g\n", p0s[i], E, expect, vmr_sim_max_force(s));
        assert_true(fabs(E - expect) < 1e-10 * (expect + 1));
        /* the regular tiling is a force-balanced state */
        assert_true(vmr_sim_max_force(s) < 1e-10);
        for (int c = 0; c < 36; c++)
            assert_true(fabs(vmr_sim_cell_perimeter(s, c) - P) < 1e-12);
        vmr_sim_free(&s);
    }
}

/* Moving a vertex by one periodic image (with the Lees-Edwards offset in x
 * for the vertical image) leaves energy and forces unchanged. */
static void test_periodic_image(void **state)
{
    vmr_sim *s = vmr_test_sim(64, 3.85, 21);
    vmr_sim_affine_shear(s, 0.23);
    double Lx, Ly, off;
    vmr_sim_box(s, &Lx, &Ly, &off);
    int nv = vmr_sim_nverts(s);
    double *fx0 = malloc(nv * sizeof(double)), *fy0 = malloc(nv * sizeof(double));
    double *fx1 = malloc(nv * sizeof(double)), *fy1 = malloc(nv * sizeof(double));
    vmr_sim_forces(s, fx0, fy0);
    double e0 = vmr_sim_energy(s);
    const int moves[][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}, {1, 1}, {-2, 1}};
    for (size_t k = 0; k < 6; k++) {
        int v = (int)(7 * k + 3) % nv;
        vmr_box_move_image(&s->m, v, moves[k][0], moves[k][1]);
        double e1 = vmr_sim_energy(s);
        vmr_sim_forces(s, fx1, fy1);
        assert_true(fabs(e1 - e0) < 1e-12 * e0);
        for (int u = 0; u < nv; u++) {
            assert_true(fabs(fx1[u] - fx0[u]) < 1e-10);
            assert_true(fabs(fy1[u] - fy0[u]) < 1e-10);
        }
        vmr_box_wrap_vertex(&s->m, v); /* and back into the box */
        assert_true(fabs(vmr_sim_energy(s) - e0) < 1e-12 * e0);
        assert_int_equal(vmr_sim_check(s), 0);
    }
    free(fx0);
    free(fy0);
    free(fx1);
    free(fy1);
    vmr_sim_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_forces_unsheared), cmocka_unit_test(test_forces_sheared),
        cmocka_unit_test(test_stress_virial_fd), cmocka_unit_test(test_cell_stress_mean),
        cmocka_unit_test(test_hexagon_energy),   cmocka_unit_test(test_periodic_image),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
