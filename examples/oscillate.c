/* Oscillatory shear from C (vmrheo/oscillate.h): one small-amplitude point
 * of a regular hexagonal tissue at T = 0 against its analytic modulus, then
 * an amplitude sweep of a disordered tissue with its table.
 * Build: cc oscillate.c $(pkg-config --cflags --libs vmrheo)
 * Usage: oscillate [DIR]   (default: a new directory vmr_osc_XXXXXX here) */
#define _DEFAULT_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include "vmrheo/vmrheo.h"

int main(int argc, char **argv)
{
    char tmpl[] = "vmr_osc_XXXXXX";
    const char *dir = argc > 1 ? argv[1] : mkdtemp(tmpl);
    if (!dir)
        return 1;
    char path[4096];

    /* 1. the hexagonal reference: G = KP p6 (p6 - p0) / 2 (virial convention) */
    vmr_params p;
    vmr_params_default(&p);
    p.initial = VMR_INITIAL_HEXAGONAL;
    p.N = 36;
    p.n_species = 1;
    p.A0[0] = 1.0;
    p.p0 = 3.6;
    p.T = 0;
    p.stress_convention = VMR_STRESS_VIRIAL;
    vmr_sim *s = NULL;
    if (vmr_sim_create(&p, &s) != 0) {
        fprintf(stderr, "hexagonal tissue: %s\n", vmr_error_detail());
        return 1;
    }
    vmr_oscillate_opts o;
    vmr_oscillate_opts_default(&o);
    o.amplitude = 0.01; /* gamma0 */
    o.omega = 0.02;
    o.cycles = 3;
    o.transient_cycles = 1;
    vmr_oscillate_result r;
    snprintf(path, sizeof path, "%s/hexagonal", dir);
    if (vmr_oscillate_run(&s, path, &o, 0, &r) != 0) {
        fprintf(stderr, "oscillation: %s\n", vmr_error_detail());
        return 1;
    }
    double G = vmr_hexagonal_shear_modulus(&p, VMR_STRESS_VIRIAL);
    printf("hexagonal: G' %.6g (G = %.6g), G'' %.3g, I3/I1 %.2g, %d cycles\n", r.h.G_storage, G, r.h.G_loss,
           r.h.I3_I1, r.h.cycles);
    vmr_harmonics_result_free(&r.h);
    vmr_sim_free(&s);

    /* 2. an amplitude sweep of a disordered solid (each point from the prepared state) */
    vmr_params_default(&p);
    p.N = 36;
    p.p0 = 3.7;
    p.T = 1e-4;
    vmr_prepare_opts po;
    vmr_prepare_opts_default(&po);
    po.time_hot = 5.0;
    if (vmr_prepare(&p, &po, &s, NULL) != 0 || vmr_prepare_start_run(s, &p) != 0) {
        fprintf(stderr, "preparation: %s\n", vmr_error_detail());
        return 1;
    }
    double amps[3] = {0.01, 0.1, 1.0}, omegas[3] = {0.05, 0.05, 0.05};
    vmr_oscillate_result res[3];
    int state[3];
    o.cycles = 4;
    snprintf(path, sizeof path, "%s/sweep", dir);
    if (vmr_oscillate_sweep(s, path, &o, amps, omegas, 3, NULL, res, state) != 0) {
        fprintf(stderr, "sweep: %s\n", vmr_error_detail());
        return 1;
    }
    for (int i = 0; i < 3; i++)
        printf("gamma0 %-5g G' %.4g +- %.2g  G'' %.4g +- %.2g  tan delta %.3g  I3/I1 %.3g\n", amps[i],
               res[i].h.G_storage, res[i].h.G_storage_err, res[i].h.G_loss, res[i].h.G_loss_err, res[i].h.tan_delta,
               res[i].h.I3_I1);
    snprintf(path, sizeof path, "%s/sweep/oscillate.csv", dir);
    if (vmr_oscillate_csv(path, res, 3) != 0) {
        fprintf(stderr, "table: %s\n", vmr_error_detail());
        return 1;
    }
    printf("table %s\n", path);
    vmr_sim_free(&s);
    return 0;
}
