/* Active tissues (src/active.c, docs/physics.md "Active tissues"): free
 * active vertices against the analytic mean-squared displacements and
 * correlations, the passive limits bit for bit, and bitwise resume.
 *
 * Free vertices: KA = KP = 0 (no passive force), no shear, no T1
 * (t1.threshold = 0). Each vertex then moves only by its active (and
 * thermal) displacement, and the displacements are unwrapped step by step
 * (minimum image of the per-step move, far below half the box).
 * Statistical tolerances: a mean over seeds is compared with the theory
 * within 4 standard errors, the error taken from the scatter of the
 * per-seed means (the vertices of one tissue share cells and are not
 * independent); cells are independent, so the polarity correlation's error
 * is the sample standard deviation over all cells and seeds / sqrt(n).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "testutil.h"
#include "vmrheo/force.h"

#define NSEED 32
#define NT 4

static vmr_params free_params(uint64_t seed)
{
    vmr_params p;
    vmr_params_default(&p);
    p.N = 256;
    p.KA = 0.0;
    p.KP = 0.0;
    p.T = 0.0;
    p.rate = 0.0;
    p.t1_threshold = 0.0;
    p.seed = seed;
    return p;
}

/* Run s for the steps in at[] (increasing), recording at each the mean over
 * vertices of the unwrapped squared displacement (msd[k]) and, for ABP, the
 * mean over cells of cos(theta(t) - theta(0)) (and its square) in pol[k], pol2[k]. */
static void run_free(vmr_sim *s, const long *at, int nt, double *msd, double *pol, double *pol2)
{
    int nv = vmr_sim_nverts(s), nc = vmr_sim_ncells(s);
    double L, Ly;
    vmr_sim_box(s, &L, &Ly, NULL);
    double *dx = calloc(nv, sizeof *dx), *dy = calloc(nv, sizeof *dy);
    double *px = malloc(nv * sizeof *px), *py = malloc(nv * sizeof *py), *th0 = NULL;
    memcpy(px, vmr_sim_x(s), nv * sizeof *px);
    memcpy(py, vmr_sim_y(s), nv * sizeof *py);
    if (vmr_sim_polarity(s)) {
        th0 = malloc(nc * sizeof *th0);
        memcpy(th0, vmr_sim_polarity(s), nc * sizeof *th0);
    }
    long step = 0;
    for (int k = 0; k < nt; k++) {
        for (; step < at[k]; step++) {
            assert_int_equal(vmr_sim_step(s), 0);
            const double *x = vmr_sim_x(s), *y = vmr_sim_y(s);
            for (int v = 0; v < nv; v++) {
                double ddx = x[v] - px[v], ddy = y[v] - py[v];
                ddx -= L * round(ddx / L);
                ddy -= Ly * round(ddy / Ly);
                dx[v] += ddx;
                dy[v] += ddy;
                px[v] = x[v];
                py[v] = y[v];
            }
        }
        double m = 0;
        for (int v = 0; v < nv; v++)
            m += dx[v] * dx[v] + dy[v] * dy[v];
        msd[k] = m / nv;
        if (th0 && pol) {
            const double *th = vmr_sim_polarity(s);
            double c1 = 0, c2 = 0;
            for (int c = 0; c < nc; c++) {
                double cc = cos(th[c] - th0[c]);
                c1 += cc;
                c2 += cc * cc;
            }
            pol[k] = c1;
            pol2[k] = c2;
        }
    }
    free(dx);
    free(dy);
    free(px);
    free(py);
    free(th0);
}

/* mean and standard error of n numbers */
static void mean_se(const double *a, int n, double *mean, double *se)
{
    double m = 0, v = 0;
    for (int i = 0; i < n; i++)
        m += a[i];
    m /= n;
    for (int i = 0; i < n; i++)
        v += (a[i] - m) * (a[i] - m);
    *mean = m;
    *se = sqrt(v / (n - 1) / n);
}

/* ABP, cellGPU distribution: the discrete-time MSD of K steps is exactly
 * dt^2 (v0^2/3) [K + 2 sum_{m<K} (K - m) rho^m] + 4 (T/xi) K dt, rho = e^{-Dr dt}
 * (the polarity of step k drives step k; its three cells are independent);
 * it tends to the continuum (2 v0^2/3)[t/Dr - (1 - e^{-Dr t})/Dr^2] + 4 T t / xi
 * within O(Dr dt). */
static void abp_case(double v0, double Dr, double T, double xi)
{
    const double dt = 0.01;
    const long at[NT] = {25, 100, 200, 400};
    double msd[NSEED][NT], pol[NT] = {0}, pol2[NT] = {0};
    long ncells = 0;
    for (int sd = 0; sd < NSEED; sd++) {
        vmr_params p = free_params(100 + sd);
        p.dt = dt;
        p.xi = xi;
        p.T = T;
        p.active_model = VMR_ACTIVE_ABP;
        p.active_v0 = v0;
        p.active_Dr = Dr;
        vmr_sim *s;
        assert_int_equal(vmr_sim_create(&p, &s), 0);
        double c1[NT], c2[NT];
        run_free(s, at, NT, msd[sd], c1, c2);
        for (int k = 0; k < NT; k++) {
            pol[k] += c1[k];
            pol2[k] += c2[k];
        }
        ncells += vmr_sim_ncells(s);
        vmr_sim_free(&s);
    }
    double rho = exp(-Dr * dt);
    for (int k = 0; k < NT; k++) {
        long K = at[k];
        double sum = K;
        for (long m = 1; m < K; m++)
            sum += 2.0 * (double)(K - m) * pow(rho, (double)m);
        double t = K * dt;
        double disc = dt * dt * v0 * v0 / 3.0 * sum + 4.0 * T / xi * t;
        double cont = 2.0 * v0 * v0 / 3.0 * (t / Dr - (1.0 - exp(-Dr * t)) / (Dr * Dr)) + 4.0 * T / xi * t;
        double a[NSEED], mean, se;
        for (int sd = 0; sd < NSEED; sd++)
            a[sd] = msd[sd][k];
        mean_se(a, NSEED, &mean, &se);
        print_message("ABP v0=%g Dr=%g T=%g xi=%g t=%g: MSD %.5g +- %.2g, discrete theory %.5g (ratio %.4f), "
                      "continuum %.5g (ratio %.4f)\n", v0, Dr, T, xi, t, mean, se, disc, mean / disc, cont,
                      mean / cont);
        assert_true(fabs(mean - disc) < 4.0 * se);
        assert_true(se < 0.05 * disc); /* the test can see a 20 % error */
        assert_true(fabs(disc / cont - 1.0) < Dr * dt);
        /* polarity autocorrelation <n(t).n(0)> = e^{-Dr t}, exact at the steps */
        double pm = pol[k] / ncells, pse = sqrt((pol2[k] / ncells - pm * pm) / ncells);
        print_message("    <n(t).n(0)> = %.4f +- %.4f, e^{-Dr t} = %.4f\n", pm, pse, exp(-Dr * t));
        assert_true(fabs(pm - exp(-Dr * t)) < 4.0 * pse + 1e-12);
    }
}

static void test_abp_free_msd(void **state)
{
    (void)state;
    abp_case(0.1, 1.0, 0.0, 1.0);
    /* thermal noise on top, and a friction: the propulsion speed is v0 whatever xi */
    abp_case(0.1, 2.0, 1e-3, 2.0);
}

/* s's parameters with ABP cells of speed v0 and Dr = 1, no thermal noise,
 * no shear. */
static vmr_params still_abp(const vmr_sim *s, double v0)
{
    vmr_params p = *vmr_sim_params(s);
    p.T = 0.0;
    p.rate = 0.0;
    p.active_model = VMR_ACTIVE_ABP;
    p.active_v0 = v0;
    p.active_Dr = 1.0;
    return p;
}

/* The length distribution on regular hexagons: w_ci = 2l / (12 * 3l) = 1/18 for
 * every cell, so the active force is 1/6 of the cellGPU one (whose weights
 * are 1/3), vertex by vertex. */
static void test_abp_length_hexagons(void **state)
{
    (void)state;
    vmr_sim *a = vmr_test_hex_tissue(3.72, 6, 6, 1.0), *b = vmr_test_hex_tissue(3.72, 6, 6, 1.0);
    assert_non_null(a);
    assert_non_null(b);
    vmr_params p = still_abp(a, 0.3);
    p.KA = p.KP = 0.0;
    assert_int_equal(vmr_sim_set_params(a, &p), 0);
    p.active_distribution = VMR_ACTIVE_LENGTH;
    assert_int_equal(vmr_sim_set_params(b, &p), 0);
    int nv = vmr_sim_nverts(a);
    assert_memory_equal(vmr_sim_polarity(a), vmr_sim_polarity(b), vmr_sim_ncells(a) * sizeof(double));
    double *fa = malloc(4 * nv * sizeof *fa), *fb = fa + 2 * nv;
    vmr_sim_forces(a, fa, fa + nv);
    vmr_sim_forces(b, fb, fb + nv);
    double err = 0, fbig = 0;
    for (int i = 0; i < 2 * nv; i++) {
        err = fmax(err, fabs(fb[i] - fa[i] / 6.0));
        fbig = fmax(fbig, fabs(fa[i]));
    }
    print_message("length / cells on hexagons: max |F_length - F_cells/6| = %.3g (max |F_cells| %.3g)\n", err, fbig);
    assert_true(fbig > 0.1 * 0.3);
    assert_true(err < 1e-12 * fbig);
    /* no energy, no stress: the active term is left out of both */
    vmr_params q = p;
    q.active_model = VMR_ACTIVE_NONE;
    vmr_sim *c = vmr_test_hex_tissue(3.72, 6, 6, 1.0);
    assert_int_equal(vmr_sim_set_params(c, &q), 0);
    double sb[3], sc[3];
    vmr_sim_stress(b, VMR_STRESS_VIRIAL, sb);
    vmr_sim_stress(c, VMR_STRESS_VIRIAL, sc);
    assert_memory_equal(sb, sc, sizeof sb);
    assert_true(vmr_sim_energy(b) == vmr_sim_energy(c));
    free(fa);
    vmr_sim_free(&a);
    vmr_sim_free(&b);
    vmr_sim_free(&c);
}

/* AOUP: the step adds the exact mean of eta over the step, so a free vertex
 * follows the continuous process at every dt: MSD(t) = 4 (T_a/xi) [t - tau (1 - e^{-t/tau})],
 * and the stationary variance of each component of eta is xi T_a / tau. */
static void aoup_case(double Ta, double tau, double xi, double dt, const long *at)
{
    double msd[NSEED][NT], var[NSEED];
    for (int sd = 0; sd < NSEED; sd++) {
        vmr_params p = free_params(300 + sd);
        p.dt = dt;
        p.xi = xi;
        p.active_model = VMR_ACTIVE_AOUP;
        p.active_T = Ta;
        p.active_tau = tau;
        vmr_sim *s;
        assert_int_equal(vmr_sim_create(&p, &s), 0);
        run_free(s, at, NT, msd[sd], NULL, NULL);
        int nv = vmr_sim_nverts(s);
        const double *eta = vmr_sim_active_eta(s);
        assert_non_null(eta);
        double v = 0;
        for (int i = 0; i < 2 * nv; i++)
            v += eta[i] * eta[i];
        var[sd] = v / (2 * nv);
        vmr_sim_free(&s);
    }
    for (int k = 0; k < NT; k++) {
        double t = at[k] * dt;
        double th = 4.0 * Ta / xi * (t - tau * (1.0 - exp(-t / tau)));
        double a[NSEED], mean, se;
        for (int sd = 0; sd < NSEED; sd++)
            a[sd] = msd[sd][k];
        mean_se(a, NSEED, &mean, &se);
        print_message("AOUP T_a=%g tau=%g xi=%g dt=%g t=%g: MSD %.5g +- %.2g, theory %.5g (ratio %.4f)\n", Ta, tau,
                      xi, dt, t, mean, se, th, mean / th);
        assert_true(fabs(mean - th) < 4.0 * se);
        assert_true(se < 0.05 * th);
    }
    if (tau > 0) {
        double mean, se;
        mean_se(var, NSEED, &mean, &se);
        print_message("AOUP stationary <eta_x^2> %.5g +- %.2g, xi T_a / tau = %.5g (ratio %.4f)\n", mean, se,
                      xi * Ta / tau, mean / (xi * Ta / tau));
        assert_true(fabs(mean - xi * Ta / tau) < 4.0 * se);
    }
}

static void test_aoup_free_msd(void **state)
{
    (void)state;
    const long at[NT] = {5, 20, 60, 200};
    aoup_case(1e-3, 1.0, 1.0, 0.05, at);
    /* a friction, and dt against tau the other way round */
    aoup_case(2e-3, 0.3, 2.0, 0.1, at);
    /* tau_p -> 0 (tau = dt / 100): the thermal MSD 4 T_a t / xi (the formula's limit) */
    aoup_case(1e-3, 1e-4, 1.0, 0.01, at);
}

/* A driven tissue: sheared, hot, T1s. */
static vmr_sim *driven(uint64_t seed, void (*set)(vmr_params *))
{
    vmr_sim *s = vmr_test_sim(64, 3.85, seed);
    assert_non_null(s);
    vmr_params p = *vmr_sim_params(s);
    p.rate = 0.05;
    p.T = 1e-3;
    if (set)
        set(&p);
    assert_int_equal(vmr_sim_set_params(s, &p), 0);
    return s;
}

static void set_abp_v0_zero(vmr_params *p)
{
    p->active_model = VMR_ACTIVE_ABP;
    p->active_v0 = 0.0;
    p->active_Dr = 1.0;
}
static void set_aoup_Ta_zero(vmr_params *p)
{
    p->active_model = VMR_ACTIVE_AOUP;
    p->active_T = 0.0;
    p->active_tau = 1.0;
}
static void set_aoup_white(vmr_params *p)
{
    p->active_model = VMR_ACTIVE_AOUP;
    p->active_T = p->T;
    p->active_tau = 0.0;
    p->T = 0.0;
}
static void set_abp(vmr_params *p)
{
    p->active_model = VMR_ACTIVE_ABP;
    p->active_v0 = 0.05;
    p->active_Dr = 1.0;
    p->active_distribution = VMR_ACTIVE_LENGTH;
}
static void set_aoup(vmr_params *p)
{
    p->active_model = VMR_ACTIVE_AOUP;
    p->active_T = 1e-3;
    p->active_tau = 2.0;
}

static void assert_same_tissue(vmr_sim *a, vmr_sim *b)
{
    int nv = vmr_sim_nverts(a);
    assert_int_equal(vmr_sim_step_count(a), vmr_sim_step_count(b));
    assert_memory_equal(vmr_sim_x(a), vmr_sim_x(b), nv * sizeof(double));
    assert_memory_equal(vmr_sim_y(a), vmr_sim_y(b), nv * sizeof(double));
    assert_int_equal(vmr_sim_t1_count(a), vmr_sim_t1_count(b));
    double sa[3], sb[3];
    vmr_sim_stress(a, VMR_STRESS_PAPER, sa);
    vmr_sim_stress(b, VMR_STRESS_PAPER, sb);
    assert_memory_equal(sa, sb, sizeof sa);
}

/* model = none and the active models at zero strength give today's trajectories bit for bit;
 * AOUP with tau_p = 0 is the thermal noise of temperature T_a, bit for bit. */
static void test_passive_limits_bitwise(void **state)
{
    (void)state;
    void (*sets[])(vmr_params *) = {set_abp_v0_zero, set_aoup_Ta_zero, set_aoup_white};
    const char *names[] = {"abp, v0 = 0", "aoup, T_a = 0", "aoup, tau_p = 0, T_a = T (dynamics.T = 0)"};
    vmr_sim *ref = driven(21, NULL);
    assert_null(vmr_sim_polarity(ref));
    assert_int_equal(vmr_sim_run(ref, 600), 0);
    assert_true(vmr_sim_t1_count(ref) > 0);
    for (int i = 0; i < 3; i++) {
        vmr_sim *s = driven(21, sets[i]);
        assert_int_equal(vmr_sim_run(s, 600), 0);
        assert_same_tissue(ref, s);
        print_message("%s: bitwise the passive run (%ld T1s)\n", names[i], vmr_sim_t1_count(s));
        vmr_sim_free(&s);
    }
    vmr_sim_free(&ref);
}

/* A run split by a state file (and by a copy) is bitwise the straight run,
 * polarities and active forces included. */
static void resume_case(void (*set)(vmr_params *), const char *name)
{
    vmr_sim *a = driven(5, set), *b = driven(5, set);
    assert_int_equal(vmr_sim_run(a, 500), 0);
    assert_int_equal(vmr_sim_run(b, 250), 0);
    unsigned char *buf;
    size_t len;
    assert_int_equal(vmr_sim_serialize(b, &buf, &len), 0);
    vmr_sim *r, *c;
    assert_int_equal(vmr_sim_deserialize(buf, len, &r), 0);
    assert_int_equal(vmr_sim_copy(b, &c), 0);
    free(buf);
    assert_int_equal(vmr_sim_run(r, 250), 0);
    assert_int_equal(vmr_sim_run(c, 250), 0);
    assert_same_tissue(a, r);
    assert_same_tissue(a, c);
    int nc = vmr_sim_ncells(a), nv = vmr_sim_nverts(a);
    if (vmr_sim_polarity(a)) {
        assert_memory_equal(vmr_sim_polarity(a), vmr_sim_polarity(r), nc * sizeof(double));
        assert_memory_equal(vmr_sim_polarity(a), vmr_sim_polarity(c), nc * sizeof(double));
    } else {
        assert_non_null(vmr_sim_active_eta(a));
        assert_memory_equal(vmr_sim_active_eta(a), vmr_sim_active_eta(r), 2 * nv * sizeof(double));
        assert_memory_equal(vmr_sim_active_eta(a), vmr_sim_active_eta(c), 2 * nv * sizeof(double));
    }
    /* and the activity did move the tissue: not the passive run */
    vmr_sim *p = driven(5, NULL);
    assert_int_equal(vmr_sim_run(p, 500), 0);
    assert_true(memcmp(vmr_sim_x(a), vmr_sim_x(p), nv * sizeof(double)) != 0);
    print_message("%s: resumed and copied runs bitwise the straight one (%ld T1s)\n", name, vmr_sim_t1_count(a));
    vmr_sim_free(&p);
    vmr_sim_free(&a);
    vmr_sim_free(&b);
    vmr_sim_free(&r);
    vmr_sim_free(&c);
}

/* The public views of the active state (vmr_sim_polarity, vmr_sim_active_eta;
 * the Python extension's zero-copy polarity) stay readable when the model
 * changes: a view taken under ABP still holds the last polarities after the
 * model became AOUP (whose arrays are allocated then) and none, and ABP coming
 * back uses the same memory. Before, the memory was freed (ASan: heap use
 * after free; here its bytes had been reused). */
static void test_views_survive_model_change(void **state)
{
    (void)state;
    vmr_sim *s = vmr_test_hex_tissue(3.72, 6, 6, 1.0);
    assert_non_null(s);
    vmr_params p = still_abp(s, 0.1);
    assert_int_equal(vmr_sim_set_params(s, &p), 0);
    assert_int_equal(vmr_sim_run(s, 5), 0);
    int nc = vmr_sim_ncells(s), nv = vmr_sim_nverts(s);
    const double *th = vmr_sim_polarity(s);
    assert_non_null(th);
    double *last = malloc(nc * sizeof *last);
    memcpy(last, th, nc * sizeof *last);
    p.active_model = VMR_ACTIVE_AOUP;
    p.active_T = 1e-3;
    p.active_tau = 1.0;
    assert_int_equal(vmr_sim_set_params(s, &p), 0);
    assert_null(vmr_sim_polarity(s));
    const double *eta = vmr_sim_active_eta(s);
    assert_non_null(eta);
    assert_int_equal(vmr_sim_run(s, 3), 0);
    assert_memory_equal(th, last, nc * sizeof *last);
    double e0 = eta[0], e1 = eta[2 * nv - 1];
    p.active_model = VMR_ACTIVE_NONE;
    assert_int_equal(vmr_sim_set_params(s, &p), 0);
    assert_null(vmr_sim_active_eta(s));
    assert_true(eta[0] == e0 && eta[2 * nv - 1] == e1);
    assert_memory_equal(th, last, nc * sizeof *last);
    p.active_model = VMR_ACTIVE_ABP;
    assert_int_equal(vmr_sim_set_params(s, &p), 0);
    assert_ptr_equal(vmr_sim_polarity(s), th);
    free(last);
    vmr_sim_free(&s);
}

static void test_resume_bitwise(void **state)
{
    (void)state;
    resume_case(set_abp, "abp (length distribution)");
    resume_case(set_aoup, "aoup");
}

/* The propulsion's cos and sin are the library's own polynomials (the same bits on every
 * machine and SIMD level): the sum of the cells-distribution forces, xi (v0/3) sum_c
 * (sides of c) n_c, against libm's cos and sin, for angles spread over |theta| ~ 100
 * (Dr = 1e4). */
static void test_polarity_trig(void **state)
{
    (void)state;
    vmr_params p = free_params(9);
    p.active_model = VMR_ACTIVE_ABP;
    p.active_v0 = 0.3;
    p.active_Dr = 1e4;
    p.xi = 2.0;
    vmr_sim *s;
    assert_int_equal(vmr_sim_create(&p, &s), 0);
    int nv = vmr_sim_nverts(s), nc = vmr_sim_ncells(s);
    double *f = malloc(2 * nv * sizeof *f), px[64], py[64];
    for (int round = 0; round < 3; round++) {
        vmr_sim_forces(s, f, f + nv);
        double fx = 0, fy = 0, ex = 0, ey = 0, mx = 0;
        for (int v = 0; v < nv; v++) {
            fx += f[v];
            fy += f[nv + v];
        }
        const double *th = vmr_sim_polarity(s);
        for (int c = 0; c < nc; c++) {
            int k = vmr_sim_cell_polygon(s, c, px, py, 64);
            ex += k * cos(th[c]);
            ey += k * sin(th[c]);
            mx = fmax(mx, fabs(th[c]));
        }
        ex *= p.xi * p.active_v0 / 3.0;
        ey *= p.xi * p.active_v0 / 3.0;
        double scale = p.xi * p.active_v0 * nv;
        print_message("max |theta| %.4g: sum F = (%.15g, %.15g), libm (%.15g, %.15g)\n", mx, fx, fy, ex, ey);
        assert_true(fabs(fx - ex) < 1e-13 * scale && fabs(fy - ey) < 1e-13 * scale);
        assert_int_equal(vmr_sim_run(s, 50), 0);
    }
    free(f);
    vmr_sim_free(&s);
}

/* active.align = 1 turns the polarities with the imposed flow's rotation rate -gdot/2
 * (Dr = 0: nothing else turns them); align = 0 leaves them. */
static void test_align(void **state)
{
    (void)state;
    for (int on = 0; on < 2; on++) {
        vmr_params p = free_params(7);
        p.N = 36;
        p.rate = 0.2;
        p.active_model = VMR_ACTIVE_ABP;
        p.active_v0 = 0.05;
        p.active_Dr = 0.0;
        p.active_align = on ? 1.0 : 0.0;
        vmr_sim *s;
        assert_int_equal(vmr_sim_create(&p, &s), 0);
        int nc = vmr_sim_ncells(s);
        double *th0 = malloc(nc * sizeof *th0);
        memcpy(th0, vmr_sim_polarity(s), nc * sizeof *th0);
        assert_int_equal(vmr_sim_run(s, 500), 0);
        double expect = on ? -0.5 * p.rate * 500 * p.dt : 0.0, err = 0;
        for (int c = 0; c < nc; c++)
            err = fmax(err, fabs(vmr_sim_polarity(s)[c] - th0[c] - expect));
        print_message("align %d: polarity turned by %.12g (expected %g), max error %.3g\n", on,
                      vmr_sim_polarity(s)[0] - th0[0], expect, err);
        assert_true(err < 1e-11); /* 500 roundings of theta */
        free(th0);
        vmr_sim_free(&s);
    }
}

/* tau_p -> 0 (here tau_p = dt / 1000, the AOUP's own draws, no thermal noise)
 * reproduces the thermal steady state at T = T_a: the mean shear stress and
 * energy of a sheared tissue agree with the thermal run's within 4 combined
 * standard errors (8 seeds each, error from the scatter of the per-seed
 * time means). */
static void steady_means(int aoup, uint64_t seed, double *sig, double *en)
{
    vmr_sim *s = vmr_test_sim(64, 3.9, seed);
    assert_non_null(s);
    vmr_params p = *vmr_sim_params(s);
    p.rate = 0.05;
    p.T = 5e-3;
    if (aoup) {
        p.active_model = VMR_ACTIVE_AOUP;
        p.active_T = p.T;
        p.active_tau = p.dt / 1000.0;
        p.T = 0.0;
    }
    assert_int_equal(vmr_sim_set_params(s, &p), 0);
    assert_int_equal(vmr_sim_run(s, 10000), 0);
    double ss = 0, se = 0;
    int n = 0;
    for (int k = 0; k < 500; k++) {
        assert_int_equal(vmr_sim_run(s, 100), 0);
        vmr_observables o;
        vmr_sim_observe(s, &o);
        ss += o.sigma_xy;
        se += o.energy;
        n++;
    }
    *sig = ss / n;
    *en = se / n;
    vmr_sim_free(&s);
}

static void test_tau0_steady_stress(void **state)
{
    (void)state;
    enum { NS = 8 };
    double sig[2][NS], en[2][NS];
    for (int a = 0; a < 2; a++)
        for (int k = 0; k < NS; k++)
            steady_means(a, 40 + k, &sig[a][k], &en[a][k]);
    double ms[2], ses[2], me[2], see[2];
    for (int a = 0; a < 2; a++) {
        mean_se(sig[a], NS, &ms[a], &ses[a]);
        mean_se(en[a], NS, &me[a], &see[a]);
    }
    double es = sqrt(ses[0] * ses[0] + ses[1] * ses[1]), ee = sqrt(see[0] * see[0] + see[1] * see[1]);
    print_message("steady sigma_xy: thermal %.5g +- %.2g, aoup tau_p = dt/1000 %.5g +- %.2g (difference %.2g sigma)\n",
                  ms[0], ses[0], ms[1], ses[1], fabs(ms[1] - ms[0]) / es);
    print_message("steady energy:   thermal %.5g +- %.2g, aoup tau_p = dt/1000 %.5g +- %.2g (difference %.2g sigma)\n",
                  me[0], see[0], me[1], see[1], fabs(me[1] - me[0]) / ee);
    assert_true(fabs(ms[1] - ms[0]) < 4.0 * es);
    assert_true(fabs(me[1] - me[0]) < 4.0 * ee);
    assert_true(es < 0.1 * fabs(ms[0])); /* resolving a 40 % difference */
}

/* active.stress = swim (docs/physics.md "Stress of an active tissue") on
 * free vertices: the stress is then the swim stress alone, whose mean is the
 * swim pressure of free active particles, -sigma = (N_v / A) T_s I with
 * T_s = xi v0^2 / (6 Dr) (ABP, cells: <f_x^2> = xi^2 v0^2 / 6) and T_s = T_a
 * (AOUP, any tau_p; tau_p = 0: exactly), no shear part on average; passive
 * is zero, and the trajectory does not depend on the choice under rate control. */
static void swim_case(int aoup, double tau)
{
    enum { NS = 8, NSAMP = 40 };
    double prs[NS], sxy[NS], ts = 0.0, na = 0.0;
    for (int k = 0; k < NS; k++) {
        vmr_params p = free_params(700 + k);
        if (aoup) {
            p.active_model = VMR_ACTIVE_AOUP;
            p.active_T = 2e-3;
            p.active_tau = tau;
            ts = p.active_T;
        } else {
            p.active_model = VMR_ACTIVE_ABP;
            p.active_v0 = 0.2;
            p.active_Dr = 2.0;
            ts = p.xi * p.active_v0 * p.active_v0 / (6.0 * p.active_Dr);
        }
        p.active_stress = VMR_ACTIVE_STRESS_SWIM;
        vmr_sim *s = NULL, *q = NULL;
        assert_int_equal(vmr_sim_create(&p, &s), 0);
        vmr_params pp = p;
        pp.active_stress = VMR_ACTIVE_STRESS_PASSIVE;
        assert_int_equal(vmr_sim_create(&pp, &q), 0);
        double Lx, Ly;
        vmr_sim_box(s, &Lx, &Ly, NULL);
        na = vmr_sim_nverts(s) / (Lx * Ly);
        double sp = 0.0, sx = 0.0;
        for (int j = 0; j < NSAMP; j++) {
            assert_int_equal(vmr_sim_run(s, 50), 0);
            assert_int_equal(vmr_sim_run(q, 50), 0);
            double sg[3], sq[3];
            vmr_sim_stress(s, VMR_STRESS_PAPER, sg);
            vmr_sim_stress(q, VMR_STRESS_PAPER, sq);
            for (int c = 0; c < 3; c++)
                assert_true(sq[c] == 0.0); /* KA = KP = 0: no passive stress */
            if (aoup && tau == 0.0) {
                assert_true(fabs(sg[0] + na * ts) <= 1e-12 * na * ts);
                assert_true(sg[1] == 0.0);
            }
            sp += -0.5 * (sg[0] + sg[2]);
            sx += sg[1];
        }
        assert_memory_equal(vmr_sim_x(s), vmr_sim_x(q), vmr_sim_nverts(s) * sizeof(double));
        prs[k] = sp / NSAMP;
        sxy[k] = sx / NSAMP;
        vmr_sim_free(&s);
        vmr_sim_free(&q);
    }
    double mp, sep, mx, sex;
    mean_se(prs, NS, &mp, &sep);
    mean_se(sxy, NS, &mx, &sex);
    print_message("swim pressure %s tau %g: %.5g +- %.2g, theory n T_s = %.5g (ratio %.4f); sigma_xy %.2g +- %.2g\n",
                  aoup ? "aoup" : "abp", tau, mp, sep, na * ts, mp / (na * ts), mx, sex);
    if (!(aoup && tau == 0.0)) {
        assert_true(fabs(mp - na * ts) < 4.0 * sep + 1e-12);
        assert_true(sep < 0.05 * na * ts);
        assert_true(fabs(mx) < 4.0 * sex + 1e-12);
    }
}

static void test_swim_stress(void **state)
{
    (void)state;
    swim_case(0, 0.0);
    swim_case(1, 0.5);
    swim_case(1, 0.0);
    /* self-propelled cells without rotational diffusion have no swim stress */
    vmr_params p = free_params(1);
    p.active_model = VMR_ACTIVE_ABP;
    p.active_v0 = 0.1;
    p.active_stress = VMR_ACTIVE_STRESS_SWIM;
    assert_int_not_equal(vmr_params_check(&p), 0);
    print_message("refused: %s\n", vmr_error_detail());
}

/* The keys: a chosen force list must name the term; the noise stream keeps clear of the active streams. */
static void test_keys(void **state)
{
    (void)state;
    vmr_params p;
    vmr_params_default(&p);
    assert_int_equal(vmr_params_set(&p, "active.model", "abp"), 0);
    assert_int_equal(p.active_model, VMR_ACTIVE_ABP);
    assert_int_equal(vmr_params_set(&p, "active.distribution", "length"), 0);
    assert_int_equal(p.active_distribution, VMR_ACTIVE_LENGTH);
    assert_int_not_equal(vmr_params_set(&p, "active.model", "rtp"), 0);
    assert_int_not_equal(vmr_params_set(&p, "active.tau", "-1"), 0);
    assert_int_equal(vmr_params_set(&p, "tissue.forces", "area_perimeter"), 0);
    assert_int_not_equal(vmr_params_check(&p), 0);
    print_message("refused: %s\n", vmr_error_detail());
    assert_int_equal(vmr_params_set(&p, "tissue.forces", "area_perimeter,active"), 0);
    assert_int_equal(vmr_params_check(&p), 0);
    vmr_sim *s = vmr_test_sim(16, 3.85, 1);
    assert_int_not_equal(vmr_sim_set_noise_stream(s, VMR_STREAM_POLARITY | 5), 0);
    /* vmr_sim_set_force_terms refuses a list without the term for an active model too */
    vmr_params q = *vmr_sim_params(s);
    q.active_model = VMR_ACTIVE_AOUP;
    assert_int_equal(vmr_sim_set_params(s, &q), 0);
    char list[256];
    vmr_sim_force_terms(s, list, sizeof list);
    assert_string_equal(list, "area_perimeter,active");
    assert_int_not_equal(vmr_sim_set_force_terms(s, "area_perimeter"), 0);
    vmr_sim_force_terms(s, list, sizeof list);
    assert_string_equal(list, "area_perimeter,active");
    assert_int_equal(vmr_sim_set_force_terms(s, "active,area_perimeter"), 0);
    vmr_sim_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_keys),
        cmocka_unit_test(test_abp_length_hexagons),
        cmocka_unit_test(test_align),
        cmocka_unit_test(test_polarity_trig),
        cmocka_unit_test(test_passive_limits_bitwise),
        cmocka_unit_test(test_resume_bitwise),
        cmocka_unit_test(test_views_survive_model_change),
        cmocka_unit_test(test_abp_free_msd),
        cmocka_unit_test(test_aoup_free_msd),
        cmocka_unit_test(test_tau0_steady_stress),
        cmocka_unit_test(test_swim_stress),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
