/* Overlap function and relaxation time. */
#include <math.h>
#include <stdlib.h>
#include "testutil.h"
#include "vmrheo/relax.h"
#include "core.h"

/* With KA = KP = 0 and no T1s the vertices are free Brownian walkers with
 * D = T/xi, so the mean of the n_i vertices of cell i moves with variance
 * 2 D t / n_i per component: P(|d_i| < a) = 1 - exp(-a^2 n_i / (4 D t)).
 * Removing the centre-of-mass drift lowers the variance by O(1/N) (cells
 * share vertices); the exact factor is computed from the cell lists. The estimates
 * average N = 400 cells over about n_eff = (t_run - t)/t + 1 independent
 * windows: the standard error of Q is sqrt(Q(1-Q)/(N n_eff)) and that of the
 * MSD (|d|^2 is exponential) MSD/sqrt(N n_eff); we allow 4 of them for Q (plus
 * 0.003) and 6 for the MSD: the N cell means are not independent (neighbours
 * share vertices), and the worst of the ~35 lags is what is checked. Over
 * seeds 1-40 the worst lag used 0.12-0.67 (noise 1) and 0.15-0.62 (noise 2) of
 * the Q tolerance and reached 4.2 (noise 1) and 4.6 (noise 2) naive MSD errors
 * (docs/validation.md, "Unit-test thresholds under noise version 2"). A
 * diffusion constant off by 3 % fails the early lags (MSD tolerance 2 % at
 * n_eff = 200). */
static void test_free_diffusion(void **state)
{
    vmr_params p;
    vmr_params_default(&p);
    p.N = 400;
    p.KA = p.KP = 0;
    p.t1_threshold = 0;
    p.rate = 0;
    p.T = 5e-3;
    vmr_sim *s;
    assert_int_equal(vmr_sim_create(&p, &s), 0);
    int ns = 1001;
    vmr_relax *r;
    assert_int_equal(vmr_relax_create(p.N, ns, VMR_CENTRE_VERTICES, &r), 0);
    /* exact variance factor of d_i - d_com: sum_v (A_iv - B_v)^2 with
     * A_iv = 1/n_i for the vertices of cell i and B_v = (1/N) sum_j A_jv */
    const vmr_mesh *m = &s->m;
    double *B = calloc(m->nv, sizeof *B), *nsides = malloc(p.N * sizeof *nsides);
    for (int c = 0; c < p.N; c++)
        for (int k = 0; k < m->cn[c]; k++)
            B[vmr_he_start(m, m->che[c * VMR_MS + k])] += 1.0 / (m->cn[c] * (double)p.N);
    for (int c = 0; c < p.N; c++) {
        double f = 0;
        for (int k = 0; k < m->cn[c]; k++) {
            int v = vmr_he_start(m, m->che[c * VMR_MS + k]);
            double d = 1.0 / m->cn[c] - B[v];
            f += d * d - B[v] * B[v]; /* replace v's B^2 by (A - B)^2 */
        }
        for (int v = 0; v < m->nv; v++)
            f += B[v] * B[v];
        nsides[c] = 1.0 / f; /* effective number of vertices: variance 2 D t / nsides */
    }
    free(B);
    for (int k = 0; k < ns; k++) {
        if (k)
            vmr_sim_run(s, 10);
        assert_int_equal(vmr_relax_sample(r, s, vmr_sim_time(s)), 0);
    }
    double t[40], Q[40], msd[40];
    int n;
    const double a = 0.3, D = p.T / p.xi;
    assert_int_equal(vmr_relax_compute(r, a, 40, 200, t, Q, msd, &n), 0);
    assert_true(n > 20);
    assert_true(t[0] == 0 && Q[0] == 1.0 && msd[0] == 0.0);
    double worst = 0;
    for (int k = 1; k < n; k++) {
        double qa = 0, ma = 0;
        for (int c = 0; c < p.N; c++) {
            qa += 1 - exp(-a * a * nsides[c] / (4 * D * t[k]));
            ma += 4 * D * t[k] / nsides[c];
        }
        qa /= p.N;
        ma /= p.N;
        double neff = fmin(200.0, (t[n - 1] - t[k]) / t[k] + 1), mm = p.N * neff;
        double e = fabs(Q[k] - qa) / (4 * sqrt(qa * (1 - qa) / mm) + 0.003);
        worst = e > worst ? e : worst;
        if (k % 8 == 0)
            print_message("t %g Q %.4f Qa %.4f msd %.4g ma %.4g\n", t[k], Q[k], qa, msd[k], ma);
        assert_true(fabs(msd[k] / ma - 1) < 6 / sqrt(mm));
    }
    print_message("free diffusion: worst |Q - Q_analytic| / tolerance = %.3f over %d lags (t up to %g)\n", worst,
                  n, t[n - 1]);
    assert_true(worst < 1);
    /* the analytic curve crosses 1/3: tau matches its crossing. At the crossing
     * (Q = 1/3, n_eff = 1.5) Q's standard error is sqrt(Q(1-Q)/(N n_eff)) = 0.019
     * and |dQ/d ln t| = x e^-x = 0.27 (x = ln 3/2), so ln tau has an error of
     * 0.07; over seeds 1-40 tau / analytic was 0.90-1.11 (sd 0.053, noise 1) and
     * 0.87-1.11 (sd 0.066, noise 2). We allow 0.25 (about 4 sd): tau goes as
     * 1/D, so a diffusion constant off by a third fails here too. */
    double tau = vmr_relax_tau(t, Q, n, 1.0 / 3.0);
    assert_true(isfinite(tau));
    double lo = 1, hi = t[n - 1];
    for (int it = 0; it < 100; it++) { /* bisection on the analytic Q */
        double m = sqrt(lo * hi), qa = 0;
        for (int c = 0; c < p.N; c++)
            qa += 1 - exp(-a * a * nsides[c] / (4 * D * m));
        qa /= p.N;
        if (qa > 1.0 / 3.0)
            lo = m;
        else
            hi = m;
    }
    print_message("tau %.2f, analytic %.2f\n", tau, lo);
    assert_true(fabs(tau / lo - 1) < 0.25);
    free(nsides);
    vmr_relax_free(&r);
    vmr_sim_free(&s);
}

static void test_tau_interpolation(void **state)
{
    const double t[] = {0, 1, 10, 100, 1000};
    const double Q[] = {1, 0.9, 0.5, 0.2, 0.1};
    /* between t = 10 (0.5) and 100 (0.2), linear in log t */
    double tau = vmr_relax_tau(t, Q, 5, 1.0 / 3.0);
    double expect = exp(log(10) + (log(100) - log(10)) * (0.5 - 1.0 / 3.0) / 0.3);
    assert_true(fabs(tau - expect) < 1e-12 * expect);
    assert_true(isnan(vmr_relax_tau(t, Q, 5, 0.05)));
    vmr_relax *r;
    assert_int_equal(vmr_relax_create(0, 10, 0, &r), VMR_ERR_INVALID);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_free_diffusion),
        cmocka_unit_test(test_tau_interpolation),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
