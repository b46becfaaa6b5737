/* An active tissue under shear: self-propelled cells (active Brownian
 * polarities, docs/physics.md "Active tissues") in a 36-cell tissue at
 * p0 = 3.9, sheared at a constant rate, printing the (passive) shear stress
 * and the T1 count every 0.05 strain, then the same run without activity.
 * Build: cc active_abp.c $(pkg-config --cflags --libs vmrheo) */
#include <stdio.h>
#include "vmrheo/vmrheo.h"

static int run(double v0)
{
    vmr_params p;
    vmr_params_default(&p); /* p0 = 3.9, T = 2e-4 */
    p.N = 36;
    p.rate = 1e-2;
    p.active_model = VMR_ACTIVE_ABP;
    p.active_v0 = v0;
    p.active_Dr = 0.5;
    vmr_sim *s = NULL;
    int st = vmr_sim_create(&p, &s);
    if (st) {
        fprintf(stderr, "%s: %s\n", vmr_strerror(st), vmr_error_detail());
        return 1;
    }
    long iters;
    st = vmr_sim_minimize(s, 1e-8, 100000, &iters); /* the passive energy: active forces left out */
    vmr_sim_reset_clock(s);
    printf("# v0 = %g, Dr = %g (minimised in %ld FIRE iterations: %s)\n# strain sigma_xy t1_events\n", v0,
           p.active_Dr, iters, vmr_strerror(st));
    double mean = 0;
    for (int k = 0; k < 10; k++) {
        if ((st = vmr_sim_run(s, 500)) != 0)
            break;
        double sig[3];
        vmr_sim_stress(s, VMR_STRESS_PAPER, sig);
        mean += sig[1] / 10;
        printf("%.3f %.6g %ld\n", vmr_sim_strain(s), sig[1], vmr_sim_t1_count(s));
    }
    if (!st)
        printf("# mean sigma_xy %.6g\n", mean);
    else
        fprintf(stderr, "%s: %s\n", vmr_strerror(st), vmr_error_detail());
    vmr_sim_free(&s);
    return st ? 1 : 0;
}

int main(void) { return run(0.1) || run(0.0); }
