/* The rheometer's transient tests from C (vmrheo/rheometer.h): on the regular
 * hexagonal tissue at T = 0, whose relaxed shear modulus is known exactly
 * (vmr_hexagonal_shear_modulus), a step strain, a creep and recovery and a
 * start-up, each against G; then, on a prepared disordered solid, a creep
 * sweep below and above its yield stress and a shear reversal. Each test
 * writes its checkpointed segments into a directory of its own under the
 * working directory (rheometer_out/); docs/protocols.md has the definitions.
 * Build: cc rheometer.c $(pkg-config --cflags --libs vmrheo) */
#include <stdio.h>
#include "vmrheo/prepare.h"
#include "vmrheo/rheometer.h"
#include "vmrheo/sim.h"
#include "vmrheo/status.h"

static int fail(const char *what, int st)
{
    fprintf(stderr, "rheometer: %s: %s: %s\n", what, vmr_strerror(st), vmr_error_detail());
    return 1;
}

int main(void)
{
    /* the hexagonal reference: one species of A0 = 1, p0 = 3.6 < p6, T = 0 */
    vmr_params p;
    vmr_params_default(&p);
    p.initial = VMR_INITIAL_HEXAGONAL;
    p.n_species = 1;
    p.A0[0] = 1.0;
    p.N = 36;
    p.p0 = 3.6;
    p.T = 0.0;
    vmr_sim *hex = NULL;
    int st = vmr_sim_create(&p, &hex);
    if (st)
        return fail("hexagonal tissue", st);
    double G = vmr_hexagonal_shear_modulus(&p, p.stress_convention);
    printf("# hexagonal tissue, p0 = %g: G = KP p6 (p6 - p0) / 4 = %.6g (paper convention)\n", p.p0, G);

    vmr_step_strain_opts so;
    vmr_step_strain_opts_default(&so);
    so.gamma0 = 0.01;
    so.t_relax = 50;
    so.segment.output_every = 10;
    vmr_step_strain_result sr;
    if ((st = vmr_step_strain_run(hex, "rheometer_out/step", &so, 0, &sr)) != 0)
        return fail("step strain", st);
    printf("step strain 0.01: G(0+) = %.6g (affine, 3/2 G), plateau %.6g = %.5f G, tau %.3g\n", sr.G0, sr.plateau,
           sr.plateau / G, sr.tau);
    vmr_step_strain_result_free(&sr);

    vmr_creep_opts co;
    vmr_creep_opts_default(&co);
    co.sigma0 = 0.01 * G;
    co.t_creep = 100;
    co.t_recovery = 100;
    co.B = 10; /* the ringing period 2 pi / sqrt(B G) ~ 6, damped by t1 */
    vmr_creep_result cr;
    if ((st = vmr_creep_run(hex, "rheometer_out/creep_hex", &co, 0, &cr)) != 0)
        return fail("creep", st);
    printf("creep at 0.01 G: J(t1) = %.6g = %.5f / G, recovered fraction %.5f\n", cr.compliance, cr.compliance * G,
           cr.recovered_fraction);
    vmr_creep_result_free(&cr);

    vmr_startup_opts uo;
    vmr_startup_opts_default(&uo);
    uo.rate = 1e-4;
    uo.strain = 0.03;
    uo.segment.output_every = 10;
    vmr_startup_result ur;
    if ((st = vmr_startup_run(hex, "rheometer_out/startup_hex", &uo, 0, &ur)) != 0)
        return fail("start-up", st);
    printf("start-up at 1e-4: modulus %.6g = %.5f G\n", ur.modulus, ur.modulus / G);
    vmr_startup_result_free(&ur);
    vmr_sim_free(&hex);

    /* a disordered solid: p0 = 3.7, T = 2e-4, prepared */
    vmr_params_default(&p);
    p.N = 64;
    p.p0 = 3.7;
    vmr_sim *dis = NULL;
    if ((st = vmr_prepare(&p, NULL, &dis, NULL)) != 0)
        return fail("preparation", st);
    const double sigma0[3] = {0.04, 0.08, 0.4};
    vmr_creep_result cs[3];
    vmr_creep_opts_default(&co);
    co.t_creep = 200;
    co.t_recovery = 50;
    if ((st = vmr_creep_sweep(dis, "rheometer_out/creep_sweep", sigma0, 3, &co, 0, cs)) != 0)
        return fail("creep sweep", st);
    printf("# sigma0 creep_rate creep_rate_err viscosity flows\n");
    for (int i = 0; i < 3; i++) {
        printf("%g %.4g %.2g %.4g %d\n", cs[i].sigma0, cs[i].creep_rate, cs[i].creep_rate_err, cs[i].viscosity,
               cs[i].flows);
    }
    double lo, hi;
    vmr_creep_yield_bracket(cs, 3, &lo, &hi);
    printf("yield stress between %g (arrests) and %g (flows)\n", lo, hi);
    for (int i = 0; i < 3; i++)
        vmr_creep_result_free(&cs[i]);

    vmr_reversal_opts ro;
    vmr_reversal_opts_default(&ro);
    ro.rate = 0.1;
    ro.strain_forward = 3;
    ro.strain_reverse = 4;
    ro.segment.output_every = 10;
    vmr_reversal_result rr;
    if ((st = vmr_reversal_run(dis, "rheometer_out/reversal", &ro, 0, &rr)) != 0)
        return fail("reversal", st);
    printf("reversal at 0.1: sigma forward %.4g, reverse %.4g; zero after %.3g, recovered after %.3g (start-up "
           "%.3g, ratio %.3g)\n", rr.sigma_forward, rr.sigma_reverse, rr.strain_zero, rr.strain_recover,
           rr.strain_startup, rr.bauschinger_ratio);
    if (vmr_reversal_write_csv("rheometer_out/reversal.csv", &rr) != 0)
        return fail("reversal.csv", VMR_ERR_IO);
    vmr_reversal_result_free(&rr);
    vmr_sim_free(&dis);
    return 0;
}
