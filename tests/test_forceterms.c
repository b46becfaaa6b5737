/* The tests every force term must pass, written once and run over every
 * registered term (the built-in ones and one registered here from outside
 * the library through the public API): forces against central finite
 * differences of the term's own energy, the tissue virial against
 * (1/A) dH/d(strain) of affine deformations, and the per-cell stresses
 * summing (area-weighted) to the tissue stress in both conventions; then
 * the term list itself: chosen by name, recorded in the state file, an
 * unknown name refused (and likewise the integrator). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>
#include "testutil.h"
#include "core.h"

/* A term from outside the library, written against vmrheo/force.h only:
 * harmonic edge springs E = k/2 sum_e l_e^2 (tension T_e = k l_e). */
#define SPRING_K 0.29
static void spring_forces(vmr_sim *s)
{
    vmr_geometry g;
    vmr_sim_geometry(s, &g);
    for (int e = 0; e < g.ne; e++) { /* dE/dr_eb = k l, dE/dr_ea = -k l */
        g.fx[g.ea[e]] += SPRING_K * g.ex[e];
        g.fy[g.ea[e]] += SPRING_K * g.ey[e];
        g.fx[g.eb[e]] -= SPRING_K * g.ex[e];
        g.fy[g.eb[e]] -= SPRING_K * g.ey[e];
    }
}
static double spring_energy(vmr_sim *s)
{
    vmr_geometry g;
    vmr_sim_geometry(s, &g);
    double sum = 0;
    for (int e = 0; e < g.ne; e++)
        sum += g.el[e] * g.el[e];
    return 0.5 * SPRING_K * sum;
}
static void spring_virial(vmr_sim *s, int shear_only, double vir_t[3], double *vir_p)
{
    (void)shear_only;
    (void)vir_p;
    vmr_geometry g;
    vmr_sim_geometry(s, &g);
    for (int e = 0; e < g.ne; e++) {
        vir_t[0] += SPRING_K * g.ex[e] * g.ex[e];
        vir_t[1] += SPRING_K * g.ex[e] * g.ey[e];
        vir_t[2] += SPRING_K * g.ey[e] * g.ey[e];
    }
}
static void spring_cell_stress(vmr_sim *s, int convention, double *sigma)
{
    vmr_geometry g;
    vmr_sim_geometry(s, &g);
    double t = convention == VMR_STRESS_VIRIAL ? SPRING_K : 0.5 * SPRING_K;
    for (int c = 0; c < g.nc; c++)
        for (int k = 0; k < g.cn[c]; k++) {
            int e = g.cse[c * VMR_MAX_SIDES + k];
            double f = 0.5 * t / g.area[c];
            sigma[3 * c + 0] += f * g.ex[e] * g.ex[e];
            sigma[3 * c + 1] += f * g.ex[e] * g.ey[e];
            sigma[3 * c + 2] += f * g.ey[e] * g.ey[e];
        }
}
static const vmr_force_term spring = {"test_spring", spring_forces, spring_energy, spring_virial,
                                      spring_cell_stress, NULL, NULL};

/* The active term (src/active.c) is not conservative: it has no energy,
 * and the active force enters no stress (docs/physics.md "Active tissues"),
 * so the energy-based tests below (forces and virial against derivatives of
 * the energy, cell stresses) do not apply to it and skip it by name; at the
 * default active.model = none it adds nothing anyway. tests/test_active.c
 * tests it against the analytic results of free active vertices. */
static int skip_nonconservative(const char *name)
{
    if (strcmp(name, "active") != 0)
        return 0;
    print_message("%-16s not conservative: skipped here (tests/test_active.c)\n", name);
    return 1;
}

/* A disordered tissue sheared with every term on (every parameter slot
 * nonzero), then given a large Lees-Edwards offset, with only `name` active. */
static vmr_sim *term_state(const char *name)
{
    vmr_sim *s = vmr_test_sim(64, 3.8, 11);
    assert_non_null(s);
    vmr_params p = *vmr_sim_params(s);
    p.rate = 0.05;
    p.T = 1e-3;
    for (int i = 0; i < VMR_MAX_FORCE_PARAMS; i++)
        p.force_param[i] = 0.37;
    assert_int_equal(vmr_sim_set_params(s, &p), 0);
    assert_int_equal(vmr_sim_run(s, 300), 0);
    vmr_sim_affine_shear(s, 0.37);
    double off;
    vmr_sim_box(s, NULL, NULL, &off);
    assert_true(off > 0.1);
    assert_int_equal(vmr_sim_set_force_terms(s, name), 0);
    return s;
}


static void test_forces_fd(void **state)
{
    (void)state;
    for (int i = 0; i < vmr_force_term_count(); i++) {
        const char *name = vmr_force_term_at(i)->name;
        if (skip_nonconservative(name))
            continue;
        vmr_sim *s = term_state(name);
        double err = vmr_test_force_fd_error(s, 1e-6);
        print_message("%-16s force FD relative error %.3g\n", name, err);
        assert_true(err < 1e-6);
        vmr_sim_free(&s);
    }
}

/* energy after an affine deformation of a copy: shear dg, or stretch (ex, ey) */
static double deformed_energy(const vmr_sim *s, double dg, double ex, double ey)
{
    vmr_sim *c;
    assert_int_equal(vmr_sim_copy(s, &c), 0);
    if (dg != 0)
        vmr_sim_affine_shear(c, dg);
    else
        vmr_sim_affine_stretch(c, ex, ey);
    double e = vmr_sim_energy(c);
    vmr_sim_free(&c);
    return e;
}

static void test_virial_fd(void **state)
{
    (void)state;
    const double h = 1e-6;
    for (int i = 0; i < vmr_force_term_count(); i++) {
        const char *name = vmr_force_term_at(i)->name;
        if (skip_nonconservative(name))
            continue;
        vmr_sim *s = term_state(name);
        double Lx, Ly, sv[3], sp[3];
        vmr_sim_box(s, &Lx, &Ly, NULL);
        double A = Lx * Ly;
        vmr_sim_stress(s, VMR_STRESS_VIRIAL, sv);
        vmr_sim_stress(s, VMR_STRESS_PAPER, sp);
        double fd[3] = {(deformed_energy(s, 0, h, 0) - deformed_energy(s, 0, -h, 0)) / (2 * h) / A,
                        (deformed_energy(s, h, 0, 0) - deformed_energy(s, -h, 0, 0)) / (2 * h) / A,
                        (deformed_energy(s, 0, 0, h) - deformed_energy(s, 0, 0, -h)) / (2 * h) / A};
        for (int k = 0; k < 3; k++) {
            print_message("%-16s sigma_%s virial %.10g, (1/A) dH/d(strain) %.10g\n", name,
                          k == 0 ? "xx" : k == 1 ? "xy" : "yy", sv[k], fd[k]);
            assert_true(fabs(sv[k] - fd[k]) < 1e-6 * (fabs(fd[k]) + 1e-3));
        }
        /* the paper convention halves the tension part, so the shear part too */
        assert_true(fabs(sp[1] - 0.5 * sv[1]) <= 1e-13 * (fabs(sv[1]) + 1e-12));
        vmr_sim_free(&s);
    }
}

static void test_cell_stress_sum(void **state)
{
    (void)state;
    for (int i = 0; i < vmr_force_term_count(); i++) {
        const char *name = vmr_force_term_at(i)->name;
        if (skip_nonconservative(name))
            continue;
        vmr_sim *s = term_state(name);
        int n = vmr_sim_ncells(s);
        double *cs = malloc(3 * n * sizeof *cs);
        for (int conv = 0; conv < 2; conv++) {
            double tissue[3], mean[3] = {0, 0, 0}, atot = 0;
            vmr_sim_stress(s, conv, tissue);
            vmr_sim_cell_stress(s, conv, cs);
            for (int c = 0; c < n; c++) {
                double a = vmr_sim_cell_area(s, c);
                atot += a;
                for (int k = 0; k < 3; k++)
                    mean[k] += a * cs[3 * c + k];
            }
            for (int k = 0; k < 3; k++) {
                mean[k] /= atot;
                assert_true(fabs(mean[k] - tissue[k]) <= 1e-12 * (fabs(tissue[k]) + 1e-6));
            }
            print_message("%-16s %s: area-weighted cell stress xy %.12g, tissue %.12g\n", name,
                          conv ? "virial" : "paper", mean[1], tissue[1]);
        }
        free(cs);
        vmr_sim_free(&s);
    }
}

/* All registered terms together are the sum of the terms alone (energy and forces). */
static void test_terms_add(void **state)
{
    (void)state;
    char list[VMR_MAX_FORCE_TERMS * (VMR_FORCE_NAME_MAX + 1) + 1] = "";
    for (int i = 0; i < vmr_force_term_count(); i++) {
        if (i)
            strcat(list, ",");
        strcat(list, vmr_force_term_at(i)->name);
    }
    print_message("all terms: %s\n", list);
    assert_true(vmr_force_term_count() >= 5); /* four built in, test_spring */
    vmr_sim *all = term_state(list);
    int nv = vmr_sim_nverts(all);
    double *fx = malloc(nv * sizeof *fx), *fy = malloc(nv * sizeof *fy);
    double *gx = calloc(nv, sizeof *gx), *gy = calloc(nv, sizeof *gy);
    vmr_sim_forces(all, fx, fy);
    double e = vmr_sim_energy(all), esum = 0;
    for (int i = 0; i < vmr_force_term_count(); i++) {
        assert_int_equal(vmr_sim_set_force_terms(all, vmr_force_term_at(i)->name), 0);
        esum += vmr_sim_energy(all);
        double *hx = malloc(nv * sizeof *hx), *hy = malloc(nv * sizeof *hy);
        vmr_sim_forces(all, hx, hy);
        for (int v = 0; v < nv; v++) {
            gx[v] += hx[v];
            gy[v] += hy[v];
        }
        free(hx);
        free(hy);
    }
    assert_true(fabs(e - esum) <= 1e-12 * fabs(e));
    for (int v = 0; v < nv; v++)
        assert_true(fabs(fx[v] - gx[v]) < 1e-12 && fabs(fy[v] - gy[v]) < 1e-12);
    free(fx), free(fy), free(gx), free(gy);
    vmr_sim_free(&all);
}

/* The default list follows the parameters; names are checked. */
static void test_term_list(void **state)
{
    (void)state;
    char buf[256];
    vmr_sim *s = vmr_test_sim(16, 3.8, 2);
    vmr_sim_force_terms(s, buf, sizeof buf);
    assert_string_equal(buf, "area_perimeter");
    vmr_params p = *vmr_sim_params(s);
    p.force_param[0] = 0.1; /* tissue.line_tension */
    assert_int_equal(vmr_sim_set_params(s, &p), 0);
    vmr_sim_force_terms(s, buf, sizeof buf);
    assert_string_equal(buf, "area_perimeter,line_tension");
    assert_int_equal(vmr_sim_set_force_terms(s, "area_perimeter, test_spring"), 0);
    vmr_sim_force_terms(s, buf, sizeof buf);
    assert_string_equal(buf, "area_perimeter,test_spring");
    p.force_param[0] = 0.0; /* a term chosen by name stays, a switched one follows its parameter */
    assert_int_equal(vmr_sim_set_params(s, &p), 0);
    vmr_sim_force_terms(s, buf, sizeof buf);
    assert_string_equal(buf, "area_perimeter,test_spring");
    assert_int_equal(vmr_sim_set_force_terms(s, "area_perimeter,no_such_term"), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "unknown force term 'no_such_term'"));
    assert_non_null(strstr(vmr_error_detail(), "line_tension"));
    assert_int_equal(vmr_sim_set_force_terms(s, "line_tension,line_tension"), VMR_ERR_INVALID);
    assert_int_equal(vmr_sim_set_force_terms(s, ""), VMR_ERR_INVALID);
    vmr_sim_force_terms(s, buf, sizeof buf); /* refused lists change nothing */
    assert_string_equal(buf, "area_perimeter,test_spring");
    assert_int_equal(vmr_force_term_register(&spring), VMR_ERR_INVALID); /* twice */
    p.force_param[0] = NAN;
    assert_int_equal(vmr_sim_set_params(s, &p), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "tissue.line_tension"));
    vmr_sim_free(&s);
}

/* The state file records the terms; a name the library lacks is refused;
 * a state from before the record loads with the default list. */
static void test_state_terms(void **state)
{
    (void)state;
    char buf[256];
    vmr_sim *s = term_state("area_perimeter,test_spring,line_tension"), *t;
    unsigned char *b;
    size_t len;
    assert_int_equal(vmr_sim_serialize(s, &b, &len), 0);
    assert_int_equal(vmr_sim_deserialize(b, len, &t), 0);
    vmr_sim_force_terms(t, buf, sizeof buf);
    assert_string_equal(buf, "area_perimeter,test_spring,line_tension");
    assert_true(vmr_sim_params(t)->force_param[0] == 0.37);
    assert_true(vmr_sim_energy(t) == vmr_sim_energy(s));
    vmr_sim_free(&t);
    /* rename test_spring to test_sprinG, checksum fixed: refused by name */
    unsigned char *hit = NULL;
    for (size_t i = 0; i + 11 <= len && !hit; i++)
        if (memcmp(b + i, "test_spring", 11) == 0)
            hit = b + i;
    assert_non_null(hit);
    hit[10] = 'G';
    uint32_t crc = (uint32_t)crc32(0L, b, (uInt)(len - 4));
    memcpy(b + len - 4, &crc, 4);
    assert_int_equal(vmr_sim_deserialize(b, len, &t), VMR_ERR_FORMAT);
    print_message("refused: %s\n", vmr_error_detail());
    assert_non_null(strstr(vmr_error_detail(), "unknown force term 'test_sprinG'"));
    free(b);
    /* the integrator is recorded by name too, and checked */
    assert_string_equal(vmr_sim_integrator_name(s), "euler_maruyama");
    assert_int_equal(vmr_sim_set_integrator(s, "leapfrog"), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "unknown integrator 'leapfrog' (known: euler_maruyama)"));
    assert_int_equal(vmr_sim_serialize(s, &b, &len), 0);
    hit = NULL;
    for (size_t i = 0; i + 14 <= len && !hit; i++)
        if (memcmp(b + i, "euler_maruyama", 14) == 0)
            hit = b + i;
    assert_non_null(hit);
    hit[0] = 'E';
    crc = (uint32_t)crc32(0L, b, (uInt)(len - 4));
    memcpy(b + len - 4, &crc, 4);
    assert_int_equal(vmr_sim_deserialize(b, len, &t), VMR_ERR_FORMAT);
    assert_non_null(strstr(vmr_error_detail(), "unknown integrator 'Euler_maruyama'"));
    free(b);
    vmr_sim_free(&s);
    /* committed state written before the records existed */
    assert_int_equal(vmr_sim_load(VMR_SOURCE_DIR "/tests/data/good.state", &t), 0);
    vmr_sim_force_terms(t, buf, sizeof buf);
    assert_string_equal(buf, "area_perimeter");
    assert_string_equal(vmr_sim_integrator_name(t), "euler_maruyama");
    vmr_sim_free(&t);
}

static int setup(void **state)
{
    (void)state;
    return vmr_force_term_register(&spring);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_forces_fd),   cmocka_unit_test(test_virial_fd), cmocka_unit_test(test_cell_stress_sum),
        cmocka_unit_test(test_terms_add),   cmocka_unit_test(test_term_list), cmocka_unit_test(test_state_terms),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
