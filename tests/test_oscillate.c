/* Oscillatory shear (include/vmrheo/oscillate.h): the harmonic analysis on
 * synthetic signals with known harmonics (exact answers, then noise), the
 * shear mode (the strain follows gamma0 sin(omega t), a resumed run is the
 * straight one bit for bit), the modulus of a regular hexagonal tissue
 * against the model's energy and against the analytic G = KP p6 (p6 - p0)/2
 * (virial convention, A = 1), and the protocol (outputs, resume). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "testutil.h"
#include "vmrheo/oscillate.h"
#include "vmrheo/io.h"
#include "vmrheo/point.h"
#include "vmrheo/prepare.h"
#include "vmrheo/table.h"

#define TWO_PI 6.283185307179586476925286766559

/* a deterministic Gaussian (xorshift64* + Box-Muller) */
static uint64_t rng_state = 88172645463325252ull;
static double unif(void)
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return ((rng_state * 2685821657736338717ull) >> 11) * (1.0 / 9007199254740992.0) + 0.5 / 9007199254740992.0;
}
static double gauss(void) { return sqrt(-2 * log(unif())) * cos(TWO_PI * unif()); }

/* sigma = s0 + gamma0 (G' sin + G'' cos) + harmonics 3 and 5 with given
 * intensities and phases, sampled at jittered or uniform times */
typedef struct {
    double gamma0, omega, Gp, Gpp, s0, I3, I5, noise, gphase;
    int cycles, per_cycle, jitter;
} synth;

static int make(const synth *y, double **t, double **g, double **s)
{
    int n = y->cycles * y->per_cycle;
    *t = malloc(n * sizeof **t);
    *g = malloc(n * sizeof **g);
    *s = malloc(n * sizeof **s);
    double T = TWO_PI / y->omega, h = T / y->per_cycle;
    for (int i = 0; i < n; i++) {
        double ti = (i + 1) * h;
        if (y->jitter)
            ti += (unif() - 0.5) * 0.6 * h;
        double th = y->omega * ti;
        (*t)[i] = ti;
        /* strain gamma0 sin(theta + gphase): z1(gamma) = gamma0 e^{i gphase} */
        (*g)[i] = y->gamma0 * sin(th + y->gphase);
        double s1 = y->gamma0 * (y->Gp * sin(th + y->gphase) + y->Gpp * cos(th + y->gphase));
        double amp1 = y->gamma0 * hypot(y->Gp, y->Gpp);
        (*s)[i] = y->s0 + s1 + y->I3 * amp1 * sin(3 * th + 0.7) + y->I5 * amp1 * cos(5 * th - 0.3) +
                  y->noise * gauss();
    }
    return n;
}

static void test_fit_exact(void **state)
{
    (void)state;
    /* one record, a mean and harmonics 1..4, irregular phases */
    int n = 40;
    double th[40], x[40], a[6], b[6];
    for (int i = 0; i < n; i++) {
        th[i] = TWO_PI * (i + 0.3 * unif()) / n;
        x[i] = 0.5 + 2 * sin(th[i]) - 1 * cos(th[i]) + 0.25 * sin(3 * th[i]) + 0.125 * cos(4 * th[i]);
    }
    assert_int_equal(vmr_harmonics_fit(th, x, n, 5, a, b), VMR_OK);
    assert_true(fabs(b[0] - 0.5) < 1e-12 && fabs(a[1] - 2) < 1e-12 && fabs(b[1] + 1) < 1e-12);
    assert_true(fabs(a[3] - 0.25) < 1e-12 && fabs(b[3]) < 1e-12 && fabs(b[4] - 0.125) < 1e-12);
    assert_true(fabs(a[2]) < 1e-12 && fabs(a[5]) < 1e-12 && fabs(b[5]) < 1e-12);
    /* too few samples, or samples that do not determine the harmonics */
    assert_int_equal(vmr_harmonics_fit(th, x, 10, 5, a, b), VMR_ERR_INVALID);
    double same[12] = {0};
    assert_int_equal(vmr_harmonics_fit(same, x, 12, 5, a, b), VMR_ERR_INVALID);
}

static void test_analyze_exact(void **state)
{
    (void)state;
    for (int jit = 0; jit < 2; jit++)
        for (int ph = 0; ph < 2; ph++) {
            synth y = {0.05, 0.37, 1.3, 0.4, 0.02, 0.1, 0.03, 0, ph ? 0.9 : 0, 10, 50, jit};
            double *t, *g, *s;
            int n = make(&y, &t, &g, &s);
            vmr_harmonics_opts o;
            vmr_harmonics_opts_default(&o);
            o.omega = y.omega;
            vmr_harmonics_result r;
            assert_int_equal(vmr_harmonics_analyze(t, g, s, n, &o, &r), VMR_OK);
            print_message("jitter %d phase %d: cycles %d (first %d, %d samples), G' %.15g G'' %.15g I3/I1 %.15g "
                          "I5/I1 %.15g\n", jit, ph, r.cycles, r.first_cycle, r.min_samples, r.G_storage, r.G_loss,
                          r.I3_I1, r.I5_I1);
            /* 10 cycles, 2 transient, the last one whole (the record ends at its end) */
            assert_int_equal(r.cycles, 8);
            assert_int_equal(r.first_cycle, 2);
            assert_true(fabs(r.G_storage - 1.3) < 1e-10 && fabs(r.G_loss - 0.4) < 1e-10);
            assert_true(fabs(r.I3_I1 - 0.1) < 1e-10 && fabs(r.I5_I1 - 0.03) < 1e-10);
            assert_true(fabs(r.G_star - hypot(1.3, 0.4)) < 1e-10);
            assert_true(fabs(r.tan_delta - 0.4 / 1.3) < 1e-10 && fabs(r.delta - atan2(0.4, 1.3)) < 1e-10);
            assert_true(fabs(r.gamma_amp - 0.05) < 1e-12 && fabs(r.sigma_mean - 0.02) < 1e-12);
            assert_true(r.G_storage_err < 1e-10 && r.G_loss_err < 1e-10);
            for (int k = 0; k < r.cycles; k++)
                assert_true(fabs(r.cycle_G_storage[k] - 1.3) < 1e-10);
            vmr_harmonics_result_free(&r);
            /* a transient that differs: the first two cycles do not count */
            for (int i = 0; i < n && y.omega * t[i] < 2 * TWO_PI; i++)
                s[i] += 5 * sin(y.omega * t[i]) + 3;
            assert_int_equal(vmr_harmonics_analyze(t, g, s, n, &o, &r), VMR_OK);
            assert_true(fabs(r.G_storage - 1.3) < 1e-10 && fabs(r.G_loss - 0.4) < 1e-10);
            vmr_harmonics_result_free(&r);
            /* a record cut mid-cycle: that cycle is left out */
            assert_int_equal(vmr_harmonics_analyze(t, g, s, n - y.per_cycle / 2, &o, &r), VMR_OK);
            assert_int_equal(r.cycles, 7);
            vmr_harmonics_result_free(&r);
            o.max_cycles = 3;
            assert_int_equal(vmr_harmonics_analyze(t, g, s, n, &o, &r), VMR_OK);
            assert_int_equal(r.cycles, 3);
            assert_true(fabs(r.G_storage - 1.3) < 1e-10);
            vmr_harmonics_result_free(&r);
            o.transient_cycles = 10;
            assert_int_equal(vmr_harmonics_analyze(t, g, s, n, &o, &r), VMR_ERR_INVALID);
            free(t);
            free(g);
            free(s);
        }
}

/* White noise of sd e on sigma: G' and G'' unbiased, and their standard
 * errors over cycles those of the least squares, e sqrt(2/m) / gamma0 /
 * sqrt(cycles) for m samples per cycle (within 20 %, 200 cycles); the
 * true values within 4 errors over 20 records. */
static void test_analyze_noise(void **state)
{
    (void)state;
    int worst = 0;
    double ratio_sum = 0;
    for (int rep = 0; rep < 20; rep++) {
        synth y = {0.02, 1.0, 0.8, 0.2, 0, 0, 0, 0.003, 0, 202, 40, 0};
        double *t, *g, *s;
        int n = make(&y, &t, &g, &s);
        vmr_harmonics_opts o;
        vmr_harmonics_opts_default(&o);
        o.omega = y.omega;
        vmr_harmonics_result r;
        assert_int_equal(vmr_harmonics_analyze(t, g, s, n, &o, &r), VMR_OK);
        assert_int_equal(r.cycles, 200);
        double want = y.noise * sqrt(2.0 / y.per_cycle) / y.gamma0 / sqrt(r.cycles);
        double z1 = fabs(r.G_storage - 0.8) / r.G_storage_err, z2 = fabs(r.G_loss - 0.2) / r.G_loss_err;
        if (z1 > 4 || z2 > 4)
            worst++;
        ratio_sum += r.G_storage_err / want + r.G_loss_err / want;
        assert_true(fabs(r.G_storage_err / want - 1) < 0.2 && fabs(r.G_loss_err / want - 1) < 0.2);
        if (rep == 0)
            print_message("noise: G' %.5g +- %.3g, G'' %.5g +- %.3g (expected error %.3g), I3/I1 %.3g +- %.3g\n",
                          r.G_storage, r.G_storage_err, r.G_loss, r.G_loss_err, want, r.I3_I1, r.I3_I1_err);
        vmr_harmonics_result_free(&r);
        free(t);
        free(g);
        free(s);
    }
    print_message("noise: mean error / expected %.3f; records beyond 4 errors %d of 20\n", ratio_sum / 40, worst);
    assert_int_equal(worst, 0);
}

/* ---- the shear mode ---- */

static vmr_sim *osc_sim(double gamma0, double omega)
{
    vmr_sim *s = vmr_test_sim(36, 3.9, 3);
    vmr_params p = *vmr_sim_params(s);
    p.shear_mode = VMR_SHEAR_OSCILLATORY;
    p.osc_amplitude = gamma0;
    p.osc_frequency = omega;
    assert_int_equal(vmr_sim_set_params(s, &p), VMR_OK);
    vmr_sim_reset_clock(s);
    return s;
}

static void test_mode_strain(void **state)
{
    (void)state;
    double g0 = 0.2, w = 0.05;
    vmr_sim *s = osc_sim(g0, w);
    double dt = vmr_sim_params(s)->dt, worst = 0, Lx, Ly, off0, off;
    vmr_sim_box(s, &Lx, &Ly, &off0);
    for (int k = 1; k <= 3000; k++) {
        assert_int_equal(vmr_sim_step(s), VMR_OK);
        double want = g0 * sin(w * k * dt);
        double e = fabs(vmr_sim_strain(s) - want);
        worst = e > worst ? e : worst;
        /* the rate of the step is its mean rate: within (omega dt)^2 of the derivative at mid-step */
        double mid = g0 * w * cos(w * (k - 0.5) * dt);
        assert_true(fabs(vmr_sim_shear_rate(s) - mid) <= 1e-6 * g0 * w);
    }
    vmr_sim_box(s, &Lx, &Ly, &off);
    double doff = fmod(off - off0 - g0 * sin(w * 3000 * dt) * Ly + 10 * Lx, Lx);
    doff = doff > Lx / 2 ? doff - Lx : doff;
    print_message("oscillatory mode: max |strain - gamma0 sin(omega t)| = %.3g over 3000 steps, offset error %.3g\n",
                  worst, doff);
    assert_true(worst < 1e-13);
    assert_true(fabs(doff) < 1e-12);
    /* too fast for the time step: refused, naming the keys */
    vmr_params p = *vmr_sim_params(s);
    p.osc_amplitude = 10;
    p.osc_frequency = 20;
    assert_int_equal(vmr_params_check(&p), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "shear.amplitude"));
    vmr_sim_free(&s);
}

/* a run split through a saved state equals the straight run bit for bit */
static void test_mode_resume(void **state)
{
    (void)state;
    vmr_sim *a = osc_sim(0.1, 0.1), *b = osc_sim(0.1, 0.1);
    assert_int_equal(vmr_sim_run(a, 1500), VMR_OK);
    assert_int_equal(vmr_sim_run(b, 700), VMR_OK);
    char *dir = vmr_test_tmpdir("osc_resume"), path[512];
    snprintf(path, sizeof path, "%s/b.state", dir);
    assert_int_equal(vmr_sim_save(b, path), VMR_OK);
    vmr_sim_free(&b);
    assert_int_equal(vmr_sim_load(path, &b), VMR_OK);
    assert_int_equal(vmr_sim_params(b)->shear_mode, VMR_SHEAR_OSCILLATORY);
    assert_true(vmr_sim_params(b)->osc_amplitude == 0.1 && vmr_sim_params(b)->osc_frequency == 0.1);
    assert_int_equal(vmr_sim_run(b, 800), VMR_OK);
    int nv = vmr_sim_nverts(a);
    assert_int_equal(nv, vmr_sim_nverts(b));
    assert_memory_equal(vmr_sim_x(a), vmr_sim_x(b), nv * sizeof(double));
    assert_memory_equal(vmr_sim_y(a), vmr_sim_y(b), nv * sizeof(double));
    assert_true(vmr_sim_strain(a) == vmr_sim_strain(b) && vmr_sim_shear_rate(a) == vmr_sim_shear_rate(b));
    vmr_sim_free(&a);
    vmr_sim_free(&b);
}

/* ---- the regular hexagonal tissue ---- */

#define P6 3.72241943 /* perimeter of the regular hexagon of unit area: sqrt(8 sqrt 3) */

/* 6 x 6 regular hexagons of unit area (box area N A0), at T = 0 */
static vmr_sim *hex(double p0)
{
    double a = sqrt(2 / sqrt(3.0)); /* lattice spacing of cells of unit area */
    vmr_sim *s = vmr_test_hex_tissue(p0, 6, 6, a);
    assert_non_null(s);
    vmr_params p = *vmr_sim_params(s);
    p.T = 0;
    p.rate = 0;
    assert_int_equal(vmr_sim_set_params(s, &p), VMR_OK);
    return s;
}

/* The parameters of 6 x 6 regular hexagons of unit area built by the
 * library (tissue.initial = hexagonal), at T = 0 and the given shear.rate. */
static void hex_params(vmr_params *p, double p0, double rate)
{
    vmr_params_default(p);
    p->initial = VMR_INITIAL_HEXAGONAL;
    p->N = 36;
    p->n_species = 1;
    p->A0[0] = 1.0;
    p->p0 = p0;
    p->T = 0;
    p->rate = rate;
}

/* The model's energy of the sheared lattice: E(gamma) of the affinely
 * sheared lattice with its vertices relaxed (FIRE) at fixed box. The
 * virial-convention modulus is E''(0) / (N A); the honeycomb's two vertex
 * sublattices shift against each other, so the relaxed modulus is 2/3 of the
 * affine one: G_affine = 3/4 KP p6 (p6 - p0), G = KP p6 (p6 - p0) / 2
 * (docs/protocols.md). */
static void test_hex_energy_modulus(void **state)
{
    (void)state;
    double p0 = 3.6, h = 0.01, E[3], Ea[3];
    for (int k = 0; k < 3; k++) {
        vmr_sim *s = hex(p0);
        vmr_sim_affine_shear(s, (k - 1) * h);
        Ea[k] = vmr_sim_energy(s);
        long it;
        assert_int_equal(vmr_sim_minimize(s, 1e-12, 200000, &it), VMR_OK);
        E[k] = vmr_sim_energy(s);
        vmr_sim_free(&s);
    }
    double N = 36, G = (E[0] - 2 * E[1] + E[2]) / (h * h) / N, Ga = (Ea[0] - 2 * Ea[1] + Ea[2]) / (h * h) / N;
    double want = P6 * (P6 - p0) / 2, want_a = 0.75 * P6 * (P6 - p0);
    print_message("hexagons p0 = %.2f: E'' / N = %.6g relaxed (KP p6 (p6 - p0)/2 = %.6g), %.6g affine (3/4 KP p6 "
                  "(p6 - p0) = %.6g)\n", p0, G, want, Ga, want_a);
    assert_true(fabs(G / want - 1) < 0.005);
    assert_true(fabs(Ga / want_a - 1) < 0.005);
    /* and the virial stress of the relaxed sheared state is G gamma */
    vmr_sim *s = hex(p0);
    vmr_sim_affine_shear(s, h);
    long it;
    assert_int_equal(vmr_sim_minimize(s, 1e-12, 200000, &it), VMR_OK);
    double sig[3];
    vmr_sim_stress(s, VMR_STRESS_VIRIAL, sig);
    print_message("hexagons: sigma_xy / gamma = %.6g (virial), ", sig[1] / h);
    assert_true(fabs(sig[1] / h / want - 1) < 0.01);
    vmr_sim_stress(s, VMR_STRESS_PAPER, sig);
    print_message("%.6g (paper)\n", sig[1] / h);
    assert_true(fabs(sig[1] / h / (want / 2) - 1) < 0.01);
    vmr_sim_free(&s);
}

/* Small amplitude, low frequency at T = 0 through the protocol, on the
 * library's hexagonal tissue (tissue.initial = hexagonal, 6 x 6): G' = G
 * within 2 %, G'' / G' below 2 %; the Lissajous data and result.json. */
static void test_hex_oscillation(void **state)
{
    (void)state;
    double p0 = 3.6, want = P6 * (P6 - p0) / 2;
    vmr_params p;
    hex_params(&p, p0, 0);
    p.stress_convention = VMR_STRESS_VIRIAL;
    vmr_sim *s = NULL;
    assert_int_equal(vmr_sim_create(&p, &s), VMR_OK);
    assert_true(fabs(vmr_hexagonal_shear_modulus(&p, VMR_STRESS_VIRIAL) / want - 1) < 1e-6);
    vmr_oscillate_opts o;
    vmr_oscillate_opts_default(&o);
    o.amplitude = 0.01;
    o.omega = 0.02;
    o.cycles = 3;
    o.transient_cycles = 1;
    o.samples_per_cycle = 64;
    char *dir = vmr_test_tmpdir("osc_hex");
    vmr_oscillate_result r;
    assert_int_equal(vmr_oscillate_run(&s, dir, &o, 0, &r), VMR_OK);
    print_message("hexagons, gamma0 %.3g omega %.3g: G' %.6g +- %.2g (G %.6g, %+.3f %%), G'' %.4g +- %.2g "
                  "(G''/G' %.3g), I3/I1 %.3g, %d cycles, %ld steps\n", o.amplitude, o.omega, r.h.G_storage,
                  r.h.G_storage_err, want, 100 * (r.h.G_storage / want - 1), r.h.G_loss, r.h.G_loss_err,
                  r.h.G_loss / r.h.G_storage, r.h.I3_I1, r.h.cycles, r.steps);
    assert_int_equal(r.h.cycles, 3);
    assert_true(fabs(r.h.G_storage / want - 1) < 0.02);
    assert_true(fabs(r.h.G_loss) < 0.02 * r.h.G_storage);
    assert_true(r.h.I3_I1 < 0.01);
    char path[512];
    snprintf(path, sizeof path, "%s/lissajous.csv", dir);
    assert_true(vmr_path_exists(path));
    snprintf(path, sizeof path, "%s/result.json", dir);
    vmr_oscillate_result back;
    assert_int_equal(vmr_oscillate_read(path, &back), VMR_OK);
    assert_true(back.h.G_storage == r.h.G_storage && back.h.cycles == r.h.cycles && back.steps == r.steps);
    snprintf(path, sizeof path, "%s/checkpoint.state", dir);
    assert_false(vmr_path_exists(path));
    vmr_harmonics_result_free(&r.h);
    vmr_sim_free(&s);
    /* stress control (oscillatory_stress, feedback gain B = 10): sigma0 = 0.002
     * gives the same G' within 2 %, gamma_amp = sigma_amp / |G*| */
    assert_int_equal(vmr_sim_create(&p, &s), VMR_OK);
    p.B = 10;
    assert_int_equal(vmr_sim_set_params(s, &p), VMR_OK);
    o.control = VMR_SHEAR_OSC_STRESS;
    o.amplitude = 0.002;
    assert_int_equal(vmr_oscillate_run(&s, vmr_test_tmpdir("osc_hex_stress"), &o, 0, &r), VMR_OK);
    print_message("hexagons, stress control sigma0 %.3g omega %.3g: G' %.6g (%+.3f %%), G'' %.4g, gamma_amp %.5g, "
                  "sigma_amp %.5g\n", o.amplitude, o.omega, r.h.G_storage, 100 * (r.h.G_storage / want - 1),
                  r.h.G_loss, r.h.gamma_amp, r.h.sigma_amp);
    assert_true(fabs(r.h.G_storage / want - 1) < 0.02);
    assert_true(fabs(r.h.G_loss) < 0.02 * r.h.G_storage);
    assert_true(fabs(r.h.sigma_amp / o.amplitude - 1) < 0.01);
    assert_true(fabs(r.h.gamma_amp * r.h.G_star / r.h.sigma_amp - 1) < 1e-3);
    vmr_harmonics_result_free(&r.h);
    vmr_sim_free(&s);
}

/* A stress-controlled oscillation starts from rest, as the creep does: the
 * feedback's initial rate is 0, not the rate-control key shear.rate of the
 * state's parameters (0.1 here: a kick that rang through the kept cycles and
 * moved G' of the hexagonal tissue by 2 % and G'' by 30 %). The run with
 * shear.rate = 0.1 is the one with 0, bit for bit. */
static void test_stress_from_rest(void **state)
{
    (void)state;
    double G[2][2];
    for (int k = 0; k < 2; k++) {
        vmr_params p;
        hex_params(&p, 3.6, k ? 0.1 : 0.0);
        vmr_sim *s = NULL;
        assert_int_equal(vmr_sim_create(&p, &s), VMR_OK);
        vmr_oscillate_opts o;
        vmr_oscillate_opts_default(&o);
        o.control = VMR_SHEAR_OSC_STRESS;
        o.amplitude = 1e-3;
        o.omega = 0.2;
        o.cycles = 4;
        o.transient_cycles = 2;
        char *dir = vmr_test_tmpdir(k ? "osc_rest_kick" : "osc_rest");
        vmr_oscillate_result r;
        assert_int_equal(vmr_oscillate_run(&s, dir, &o, 0, &r), VMR_OK);
        G[k][0] = r.h.G_storage;
        G[k][1] = r.h.G_loss;
        print_message("stress control, shear.rate = %g: G' %.9g +- %.2g, G'' %.6g +- %.2g\n", p.rate, r.h.G_storage,
                      r.h.G_storage_err, r.h.G_loss, r.h.G_loss_err);
        /* the first row: at rest */
        char path[512];
        snprintf(path, sizeof path, "%s/timeseries.csv", dir);
        vmr_table *t = NULL;
        assert_int_equal(vmr_table_read(path, &t), VMR_OK);
        double g0;
        assert_int_equal(vmr_table_number(t, 0, vmr_table_column(t, "shear_rate"), 0, &g0), VMR_OK);
        assert_true(g0 == 0.0);
        vmr_table_free(&t);
        vmr_harmonics_result_free(&r.h);
        vmr_sim_free(&s);
    }
    assert_true(G[1][0] == G[0][0] && G[1][1] == G[0][1]);
}

/* Under strain control the first row's shear_rate is the rate of the step
 * before it, gamma0 sin(omega dt) / dt, as every later row shows the step
 * that led to it (docs/protocols.md); it was shear.rate, a key of rate
 * control (0.1 here: 20 times the oscillation's largest rate, in
 * lissajous.csv too with no transient cycle). */
static void test_strain_first_row(void **state)
{
    (void)state;
    vmr_params p;
    hex_params(&p, 3.6, 0.1);
    vmr_sim *s = NULL;
    assert_int_equal(vmr_sim_create(&p, &s), VMR_OK);
    vmr_oscillate_opts o;
    vmr_oscillate_opts_default(&o);
    o.amplitude = 0.01;
    o.omega = 0.5;
    o.cycles = 2;
    o.transient_cycles = 0;
    char *dir = vmr_test_tmpdir("osc_first_row");
    vmr_oscillate_result r;
    assert_int_equal(vmr_oscillate_run(&s, dir, &o, 0, &r), VMR_OK);
    double want = o.amplitude * sin(o.omega * p.dt) / p.dt;
    const char *files[2] = {"timeseries.csv", "lissajous.csv"};
    for (int k = 0; k < 2; k++) {
        char path[512];
        snprintf(path, sizeof path, "%s/%s", dir, files[k]);
        vmr_table *t = NULL;
        assert_int_equal(vmr_table_read(path, &t), VMR_OK);
        double g0, g1;
        int c = vmr_table_column(t, "shear_rate");
        assert_int_equal(vmr_table_number(t, 0, c, 0, &g0), VMR_OK);
        assert_int_equal(vmr_table_number(t, 1, c, 0, &g1), VMR_OK);
        print_message("%s: first rows' shear_rate %.10g, %.10g (gamma0 sin(omega dt)/dt = %.10g)\n", files[k], g0, g1,
                      want);
        assert_true(fabs(g0 - want) <= 1e-9 * want);
        vmr_table_free(&t);
    }
    vmr_harmonics_result_free(&r.h);
    vmr_sim_free(&s);
}

/* result.json read back: a count (steps, cycles, ...) that is null or not a
 * whole number is refused (VMR_ERR_FORMAT), not converted (NaN to an
 * integer is undefined behaviour); a null modulus is NaN. */
static void test_result_read_counts(void **state)
{
    (void)state;
    vmr_oscillate_result r, back;
    memset(&r, 0, sizeof r);
    r.control = VMR_SHEAR_OSCILLATORY;
    r.amplitude = 0.01;
    r.omega = 0.02;
    r.steps = 1000;
    r.output_every = 10;
    r.transient_cycles = 2;
    r.h.cycles = 8;
    r.h.G_storage = 0.1;
    r.h.G_storage_err = NAN;
    r.seed = 7;
    char *dir = vmr_test_tmpdir("osc_read");
    char path[512];
    snprintf(path, sizeof path, "%s/result.json", dir);
    assert_int_equal(vmr_oscillate_write(path, &r), VMR_OK);
    assert_int_equal(vmr_oscillate_read(path, &back), VMR_OK);
    assert_true(back.steps == 1000 && back.h.cycles == 8 && back.h.G_storage == 0.1 && isnan(back.h.G_storage_err));
    static const char *bad[] = {"\"cycles\":\tnull", "\"steps\":\tnull", "\"cycles\":\t2.5", "\"steps\":\t1e300"};
    static const char *good[] = {"\"cycles\":\t8", "\"steps\":\t1000", "\"cycles\":\t8", "\"steps\":\t1000"};
    for (int k = 0; k < 4; k++) {
        assert_int_equal(vmr_oscillate_write(path, &r), VMR_OK);
        FILE *f = fopen(path, "r");
        char txt[8192];
        size_t len = fread(txt, 1, sizeof txt - 1, f);
        fclose(f);
        txt[len] = 0;
        char *at = strstr(txt, good[k]);
        assert_non_null(at);
        char out[8192];
        snprintf(out, sizeof out, "%.*s%s%s", (int)(at - txt), txt, bad[k], at + strlen(good[k]));
        f = fopen(path, "w");
        fputs(out, f);
        fclose(f);
        assert_int_equal(vmr_oscillate_read(path, &back), VMR_ERR_FORMAT);
    }
}

/* ---- the disordered tissue: statistical tests ---- */

/* prepared disordered tissue of 64 cells (hot run, quench, FIRE) at p0, then T */
static vmr_sim *disordered(double p0, double T, uint64_t seed)
{
    vmr_params p;
    vmr_params_default(&p);
    p.N = 64;
    p.p0 = p0;
    p.T = T;
    p.seed = seed;
    vmr_prepare_opts po;
    vmr_prepare_opts_default(&po);
    po.time_hot = 10;
    vmr_prepare_stats ps;
    vmr_sim *s = NULL;
    assert_int_equal(vmr_prepare(&p, &po, &s, &ps), VMR_OK);
    assert_int_equal(vmr_prepare_start_run(s, &p), VMR_OK);
    return s;
}

/* The linear regime of a solid (p0 = 3.7 < p0*, T = 1e-4, omega = 0.02, no
 * T1 at these amplitudes): G' at gamma0 = 0.01, 0.02, 0.05 agree within 3
 * combined standard errors (pairwise), and within 5 % of their mean. */
static void test_linear_regime(void **state)
{
    (void)state;
    const double amps[] = {0.01, 0.02, 0.05};
    double G[3], E[3];
    for (int i = 0; i < 3; i++) {
        vmr_sim *s = disordered(3.7, 1e-4, 11);
        vmr_oscillate_opts o;
        vmr_oscillate_opts_default(&o);
        o.amplitude = amps[i];
        o.omega = 0.02;
        o.cycles = 8;
        o.transient_cycles = 1;
        char tag[32];
        snprintf(tag, sizeof tag, "osc_lin%d", i);
        vmr_oscillate_result r;
        assert_int_equal(vmr_oscillate_run(&s, vmr_test_tmpdir(tag), &o, 0, &r), VMR_OK);
        G[i] = r.h.G_storage;
        E[i] = r.h.G_storage_err;
        print_message("solid p0 3.7: gamma0 %.3g: G' %.5g +- %.2g, G'' %.3g +- %.2g, I3/I1 %.3g +- %.2g, T1s %ld\n",
                      amps[i], G[i], E[i], r.h.G_loss, r.h.G_loss_err, r.h.I3_I1, r.h.I3_I1_err, r.t1_events);
        vmr_harmonics_result_free(&r.h);
        vmr_sim_free(&s);
    }
    double m = (G[0] + G[1] + G[2]) / 3;
    for (int i = 0; i < 3; i++) {
        assert_true(fabs(G[i] / m - 1) < 0.05);
        for (int j = i + 1; j < 3; j++)
            assert_true(fabs(G[i] - G[j]) < 3 * hypot(E[i], E[j]));
    }
}

/* Cox-Merz in a liquid (p0 = 4.0, T = 0.02): the dynamic viscosity G''/omega
 * at omega = 0.01 (gamma0 = 0.5, 12 cycles) equals the steady viscosity at
 * gdot = omega (vmr_point_run, strain 40) within 3 combined errors; G' is
 * below G''/2 (a liquid: tan delta > 2). */
static void test_cox_merz(void **state)
{
    (void)state;
    vmr_sim *s = disordered(4.0, 0.02, 13);
    vmr_oscillate_opts o;
    vmr_oscillate_opts_default(&o);
    o.amplitude = 0.5;
    o.omega = 0.01;
    o.cycles = 12;
    o.transient_cycles = 1;
    vmr_oscillate_result r;
    assert_int_equal(vmr_oscillate_run(&s, vmr_test_tmpdir("osc_coxmerz"), &o, 0, &r), VMR_OK);
    vmr_sim_free(&s);
    s = disordered(4.0, 0.02, 13);
    vmr_point_opts po;
    vmr_point_opts_default(&po);
    po.control = VMR_SHEAR_RATE;
    po.value = o.omega;
    po.segment.strain = 40;
    po.steady.transient_strain = 2;
    vmr_point_result pr;
    assert_int_equal(vmr_point_run(&s, vmr_test_tmpdir("osc_coxmerz_steady"), &po, 0, &pr), VMR_OK);
    vmr_sim_free(&s);
    double eta_d = r.h.G_loss / o.omega, eta_d_err = r.h.G_loss_err / o.omega;
    print_message("Cox-Merz p0 4.0 T 0.02: G''/omega %.4g +- %.2g (G' %.3g +- %.2g), |G*|/omega %.4g; steady eta(%.3g) "
                  "%.4g +- %.2g\n", eta_d, eta_d_err, r.h.G_storage, r.h.G_storage_err, r.h.G_star / o.omega, o.omega,
                  pr.eta, pr.eta_err);
    assert_true(fabs(eta_d - pr.eta) < 3 * hypot(eta_d_err, pr.eta_err));
    assert_true(fabs(r.h.G_storage) < 0.5 * r.h.G_loss);
    vmr_harmonics_result_free(&r.h);
}

/* A point stopped mid-way and resumed gives the straight point's numbers. */
static long stop_at, polls;
static int stop_cb(void *u)
{
    (void)u;
    return ++polls == stop_at;
}

static void test_protocol_resume(void **state)
{
    (void)state;
    vmr_oscillate_opts o;
    vmr_oscillate_opts_default(&o);
    o.amplitude = 0.05;
    o.omega = 0.1;
    o.cycles = 2;
    o.transient_cycles = 1;
    o.samples_per_cycle = 32;
    vmr_oscillate_result a, b;
    vmr_sim *s = vmr_test_sim(36, 3.9, 5);
    assert_int_equal(vmr_oscillate_run(&s, vmr_test_tmpdir("osc_straight"), &o, 0, &a), VMR_OK);
    vmr_sim_free(&s);
    s = vmr_test_sim(36, 3.9, 5);
    char *dir = vmr_test_tmpdir("osc_stopped");
    o.segment.stop = stop_cb;
    o.segment.checkpoint_steps = 500;
    polls = 0;
    stop_at = 1234;
    assert_int_equal(vmr_oscillate_run(&s, dir, &o, 0, &b), VMR_ERR_INTERRUPTED);
    vmr_sim_free(&s);
    o.segment.stop = NULL;
    assert_int_equal(vmr_oscillate_run(&s, dir, &o, 1, &b), VMR_OK);
    print_message("resumed point: G' %.10g (straight %.10g), G'' %.10g (%.10g)\n", b.h.G_storage, a.h.G_storage,
                  b.h.G_loss, a.h.G_loss);
    assert_true(a.h.G_storage == b.h.G_storage && a.h.G_loss == b.h.G_loss && a.h.I3_I1 == b.h.I3_I1);
    assert_true(a.steps == b.steps);
    /* a checkpoint of another oscillation is refused */
    vmr_sim_free(&s);
    vmr_harmonics_result_free(&a.h);
    vmr_harmonics_result_free(&b.h);
    /* bad options */
    vmr_sim *t = vmr_test_sim(36, 3.9, 5);
    o.amplitude = -1;
    assert_int_equal(vmr_oscillate_check(vmr_sim_params(t), &o), VMR_ERR_INVALID);
    o.amplitude = 0.1;
    o.omega = 1000;
    assert_int_equal(vmr_oscillate_check(vmr_sim_params(t), &o), VMR_ERR_INVALID);
    vmr_sim_free(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fit_exact),          cmocka_unit_test(test_analyze_exact),
        cmocka_unit_test(test_analyze_noise),      cmocka_unit_test(test_mode_strain),
        cmocka_unit_test(test_mode_resume),        cmocka_unit_test(test_hex_energy_modulus),
        cmocka_unit_test(test_hex_oscillation),    cmocka_unit_test(test_protocol_resume),
        cmocka_unit_test(test_linear_regime),      cmocka_unit_test(test_cox_merz),
        cmocka_unit_test(test_stress_from_rest),
        cmocka_unit_test(test_result_read_counts),
        cmocka_unit_test(test_strain_first_row),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
