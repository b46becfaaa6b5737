/* The hexagonal initial state (tissue.initial = hexagonal) and the analytic
 * shear modulus of the regular hexagonal tissue (docs/protocols.md
 * "Hexagonal reference"). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "testutil.h"
#include "vmrheo/prepare.h"

#define P6 3.7224194364083982

static void hex_params(vmr_params *p, int N, double p0)
{
    vmr_params_default(p);
    p->initial = VMR_INITIAL_HEXAGONAL;
    p->n_species = 1;
    p->A0[0] = 1.0;
    p->N = N;
    p->p0 = p0;
    p->T = 0.0;
}

/* The lattice sizes: derived (closest to square, ny even) and chosen; refusals name the keys. */
static void test_lattice_size(void **state)
{
    (void)state;
    vmr_params p;
    hex_params(&p, 100, 3.6);
    int nx, ny;
    double Lx, Ly;
    assert_int_equal(vmr_hexagonal_lattice(&p, &nx, &ny, &Lx, &Ly), 0);
    assert_int_equal(nx, 10);
    assert_int_equal(ny, 10);
    assert_true(fabs(Lx * Ly - 100.0) < 1e-12);
    hex_params(&p, 48, 3.6);
    assert_int_equal(vmr_hexagonal_lattice(&p, &nx, &ny, NULL, NULL), 0);
    assert_int_equal(nx * ny, 48);
    assert_int_equal(ny % 2, 0);
    print_message("N = 48: %d x %d\n", nx, ny);
    p.hex_nx = 4;
    assert_int_equal(vmr_hexagonal_lattice(&p, &nx, &ny, NULL, NULL), 0);
    assert_int_equal(ny, 12);
    p.hex_nx = 16; /* 3 rows: odd */
    assert_int_equal(vmr_params_check(&p), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "tissue.hex_nx"));
    hex_params(&p, 49, 3.6); /* no even factor */
    vmr_sim *s = NULL;
    assert_int_equal(vmr_sim_create(&p, &s), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "tissue.N"));
    assert_null(s);
}

/* Every cell a regular hexagon of area A0; energy, forces and stress at
 * T = 0 against the analytic values; zero stress at p0 = p6. */
static void test_regular_lattice(void **state)
{
    (void)state;
    const double p0s[] = {3.5, 3.65, P6, 3.8};
    for (size_t k = 0; k < sizeof p0s / sizeof p0s[0]; k++) {
        vmr_params p;
        hex_params(&p, 60, p0s[k]);
        p.A0[0] = 1.3; /* not the unit, to see it scale */
        vmr_sim *s = NULL;
        assert_int_equal(vmr_sim_create(&p, &s), 0);
        assert_int_equal(vmr_sim_check(s), 0);
        int N = vmr_sim_ncells(s);
        assert_int_equal(N, 60);
        double A0 = 1.3, side = sqrt(2.0 * A0 / (3.0 * sqrt(3.0))), P = 6 * side;
        for (int c = 0; c < N; c++) {
            double px[VMR_MAX_SIDES], py[VMR_MAX_SIDES];
            assert_int_equal(vmr_sim_cell_polygon(s, c, px, py, VMR_MAX_SIDES), 6);
            assert_true(fabs(vmr_sim_cell_area(s, c) - A0) < 1e-12);
            assert_true(fabs(vmr_sim_cell_perimeter(s, c) - P) < 1e-12);
            for (int j = 0; j < 6; j++) {
                int i2 = (j + 1) % 6, i3 = (j + 2) % 6;
                double l = hypot(px[i2] - px[j], py[i2] - py[j]);
                assert_true(fabs(l - side) < 1e-12);
                /* interior angle 120 degrees */
                double ax = px[j] - px[i2], ay = py[j] - py[i2], bx = px[i3] - px[i2], by = py[i3] - py[i2];
                double cosang = (ax * bx + ay * by) / (hypot(ax, ay) * hypot(bx, by));
                assert_true(fabs(cosang + 0.5) < 1e-12);
            }
        }
        double dP = P - p0s[k] * sqrt(A0);
        double E = vmr_sim_energy(s), expect = N * p.KP * dP * dP;
        assert_true(fabs(E - expect) < 1e-12 * (expect + 1));
        assert_true(vmr_sim_max_force(s) < 1e-12);
        double sv[3], sp[3];
        vmr_sim_stress(s, VMR_STRESS_VIRIAL, sv);
        vmr_sim_stress(s, VMR_STRESS_PAPER, sp);
        /* isotropic: the edge tensions 4 KP (P - P0) over three edges of length
         * P/6 at 120 degrees give sigma = KP P (P - P0) / A0 I (virial) */
        double iso = p.KP * P * dP / A0;
        print_message("p0 %.4f: E %.6g (analytic %.6g), sigma_virial %.3g %.3g %.3g (analytic %.6g)\n", p0s[k], E,
                      expect, sv[0], sv[1], sv[2], iso);
        assert_true(fabs(sv[1]) < 1e-12 && fabs(sp[1]) < 1e-12);
        assert_true(fabs(sv[0] - iso) < 1e-12 && fabs(sv[2] - iso) < 1e-12);
        if (p0s[k] == P6)
            for (int i = 0; i < 3; i++)
                assert_true(fabs(sv[i]) < 1e-13 && fabs(sp[i]) < 1e-13);
        vmr_sim_free(&s);
    }
}

/* G = KP p6 (p6 - p0) / 2 (virial), half in the paper's convention, against
 * the model: affine shear of the lattice, then the minimiser relaxes the two
 * vertex sublattices; and the finite-strain stress of the closed form. */
static void test_shear_modulus(void **state)
{
    (void)state;
    const double p0s[] = {3.4, 3.6, 3.7};
    for (size_t k = 0; k < sizeof p0s / sizeof p0s[0]; k++) {
        vmr_params p;
        hex_params(&p, 36, p0s[k]);
        p.KP = 0.7;
        double Gv = vmr_hexagonal_shear_modulus(&p, VMR_STRESS_VIRIAL);
        double Gp = vmr_hexagonal_shear_modulus(&p, VMR_STRESS_PAPER);
        assert_true(fabs(Gv - 0.7 * P6 * (P6 - p0s[k]) / 2) < 1e-15);
        assert_true(fabs(Gp - Gv / 2) < 1e-15);
        vmr_sim *s = NULL;
        assert_int_equal(vmr_sim_create(&p, &s), 0);
        const double gs[] = {1e-3, 0.05, 0.2};
        for (size_t j = 0; j < 3; j++) {
            vmr_sim *c = NULL;
            assert_int_equal(vmr_sim_copy(s, &c), 0);
            vmr_sim_affine_shear(c, gs[j]);
            double sa[3];
            vmr_sim_stress(c, VMR_STRESS_VIRIAL, sa);
            long it;
            assert_int_equal(vmr_sim_minimize(c, 1e-12, 100000, &it), 0);
            assert_int_equal(vmr_sim_t1_count(c), 0);
            double sv[3], sp[3];
            vmr_sim_stress(c, VMR_STRESS_VIRIAL, sv);
            vmr_sim_stress(c, VMR_STRESS_PAPER, sp);
            double av = vmr_hexagonal_shear_stress(&p, VMR_STRESS_VIRIAL, gs[j]);
            double ap = vmr_hexagonal_shear_stress(&p, VMR_STRESS_PAPER, gs[j]);
            print_message("p0 %.2f gamma %.3g: sigma_xy affine %.8g relaxed %.10g analytic %.10g (G gamma %.10g); "
                          "paper %.10g / %.10g\n", p0s[k], gs[j], sa[1], sv[1], av, Gv * gs[j], sp[1], ap);
            assert_true(fabs(sv[1] - av) < 1e-9 * fabs(av));
            assert_true(fabs(sp[1] - ap) < 1e-9 * fabs(ap));
            if (gs[j] < 0.01)
                assert_true(fabs(sv[1] / gs[j] - Gv) < 1e-4 * Gv); /* the cubic term: p0 gamma^2 / (8 (p6 - p0)) */
            /* the affine (unrelaxed) response is stiffer: the relaxation matters */
            assert_true(sa[1] > 1.2 * sv[1]);
            vmr_sim_free(&c);
        }
        vmr_sim_free(&s);
    }
    vmr_params p;
    hex_params(&p, 36, 3.9);
    assert_true(vmr_hexagonal_shear_modulus(&p, VMR_STRESS_VIRIAL) == 0.0);
    p.p0 = 3.6;
    p.force_param[0] = 0.1; /* line tension: not the reference */
    assert_true(isnan(vmr_hexagonal_shear_modulus(&p, VMR_STRESS_VIRIAL)));
    hex_params(&p, 36, 3.6);
    p.n_species = 2;
    p.A0[0] = 0.8;
    p.A0[1] = 1.2;
    assert_true(isnan(vmr_hexagonal_shear_modulus(&p, VMR_STRESS_VIRIAL)));
}

/* The binary mixture laid on the lattice (species alternate), through the
 * preparation (no hot run; the minimisation relaxes it); and a Lees-Edwards
 * run of the monodisperse lattice keeps the invariants. */
static void test_mixture_and_prepare(void **state)
{
    (void)state;
    vmr_params p;
    vmr_params_default(&p);
    p.initial = VMR_INITIAL_HEXAGONAL;
    p.N = 64;
    vmr_sim *s = NULL;
    vmr_prepare_stats st;
    assert_int_equal(vmr_prepare(&p, NULL, &s, &st), 0);
    assert_int_equal(st.hot_steps, 0);
    assert_true(st.converged);
    assert_int_equal(vmr_sim_check(s), 0);
    int n0 = 0;
    for (int c = 0; c < 64; c++)
        n0 += vmr_sim_cell_species(s, c) == 0;
    assert_int_equal(n0, 32);
    vmr_sim_free(&s);
    hex_params(&p, 64, 3.6);
    p.T = 1e-4;
    p.rate = 1e-2;
    assert_int_equal(vmr_prepare(&p, NULL, &s, &st), 0);
    assert_true(st.fire_iterations <= 1);
    assert_int_equal(vmr_sim_run(s, 2000), 0);
    assert_int_equal(vmr_sim_check(s), 0);
    assert_true(fabs(vmr_sim_strain(s) - 0.2) < 1e-9);
    vmr_sim_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lattice_size),
        cmocka_unit_test(test_regular_lattice),
        cmocka_unit_test(test_shear_modulus),
        cmocka_unit_test(test_mixture_and_prepare),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
