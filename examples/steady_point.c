/* One steady-state point under stress control from C: impose a shear
 * stress on a fluid tissue, average the measured stress and rate.
 * Build: cc steady_point.c $(pkg-config --cflags --libs vmrheo)
 * Usage: steady_point [DIR]   (default: a new directory vmr_*_XXXXXX here) */
#define _DEFAULT_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include "vmrheo/vmrheo.h"

int main(int argc, char **argv)
{
    char tmpl[] = "vmr_point_XXXXXX";
    const char *dir = argc > 1 ? argv[1] : mkdtemp(tmpl);
    vmr_params p;
    vmr_params_default(&p);
    p.N = 36;
    p.p0 = 4.2;  /* a fluid tissue */
    p.T = 2e-2;
    vmr_prepare_opts po;
    vmr_prepare_opts_default(&po);
    po.time_hot = 5.0;
    vmr_sim *s = NULL;
    if (!dir || vmr_prepare(&p, &po, &s, NULL) != 0) {
        fprintf(stderr, "preparation: %s\n", vmr_error_detail());
        return 1;
    }
    vmr_point_opts o;
    vmr_point_opts_default(&o);
    o.control = VMR_SHEAR_STRESS;
    o.value = 0.005;
    o.segment.steps = 40000;
    o.segment.output_every = 50;
    o.steady.transient_strain = 0.5;
    vmr_point_result r;
    if (vmr_point_run(&s, dir, &o, 0, &r) != 0) {
        fprintf(stderr, "point: %s\n", vmr_error_detail());
        return 1;
    }
    printf("imposed sigma %g\n", r.target);
    printf("measured sigma %.5g +- %.2g\n", r.sigma, r.sigma_err);
    printf("shear rate %.5g +- %.2g\n", r.gdot, r.gdot_err);
    printf("viscosity %.5g +- %.2g\n", r.eta, r.eta_err);
    printf("steady %d precise %d\n", r.steady, vmr_point_precise(&r));
    vmr_sim_free(&s);
    return 0;
}
