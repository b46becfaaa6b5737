/* A small flow curve from C: three shear rates ramped up then down, each
 * point continuing from the previous one; print sigma against the rate.
 * Running it again over the same DIR finds every point done.
 * Build: cc flowcurve.c $(pkg-config --cflags --libs vmrheo)
 * Usage: flowcurve [DIR]   (default: a new directory vmr_*_XXXXXX here) */
#define _DEFAULT_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include "vmrheo/vmrheo.h"

int main(int argc, char **argv)
{
    char tmpl[] = "vmr_flowcurve_XXXXXX";
    const char *dir = argc > 1 ? argv[1] : mkdtemp(tmpl);
    vmr_params p;
    vmr_params_default(&p);
    p.N = 36;
    p.p0 = 4.2;
    p.T = 2e-2;
    vmr_prepare_opts po;
    vmr_prepare_opts_default(&po);
    po.time_hot = 2.0;
    vmr_sim *start = NULL;
    if (!dir || vmr_prepare(&p, &po, &start, NULL) != 0) {
        fprintf(stderr, "preparation: %s\n", vmr_error_detail());
        return 1;
    }
    static const double rates[3] = {5e-3, 1e-2, 2e-2};
    vmr_flowcurve_opts o;
    vmr_flowcurve_opts_default(&o);
    o.values = rates;
    o.n_values = 3;
    o.ramp = VMR_FLOWCURVE_UPDOWN;
    o.point.segment.strain = 0.5;
    o.point.segment.output_every = 20;
    o.point.steady.transient_strain = 0.1;
    o.point.steady.min_blocks = 4;
    vmr_point_result res[5];
    int state[5];
    double order[5];
    int n = vmr_flowcurve_values(&o, order, NULL, 5);
    int st = vmr_flowcurve_run(start, dir, &o, res, state, n);
    if (st) {
        fprintf(stderr, "flow curve: %s\n", vmr_error_detail());
        return 1;
    }
    printf("# point direction gdot sigma sigma_err (in %s/points)\n", dir);
    for (int i = 0; i < n; i++)
        printf("%d %s %.4g %.5g %.2g\n", i, vmr_point_direction_name(res[i].direction), res[i].gdot, res[i].sigma,
               res[i].sigma_err);
    vmr_sim_free(&start);
    return 0;
}
