/* Using libvmrheo directly: build a tissue, relax it, shear it at a constant
 * rate and print the stress every 0.1 strain.
 * Build: cc shear_api.c $(pkg-config --cflags --libs vmrheo) */
#include <stdio.h>
#include "vmrheo/vmrheo.h"

int main(void)
{
    vmr_params p;
    vmr_params_default(&p); /* N = 100, p0 = 3.9, T = 2e-4, gdot = 1e-3 */
    p.rate = 1e-2;
    vmr_sim *s = NULL;
    int st = vmr_sim_create(&p, &s);
    if (st) {
        fprintf(stderr, "%s: %s\n", vmr_strerror(st), vmr_error_detail());
        return 1;
    }
    long iters;
    st = vmr_sim_minimize(s, 1e-8, 100000, &iters);
    printf("# minimised in %ld FIRE iterations (status: %s)\n", iters, vmr_strerror(st));
    vmr_sim_reset_clock(s);
    printf("# strain sigma_xy t1_events\n");
    for (int k = 0; k < 10; k++) {
        if ((st = vmr_sim_run(s, 1000)) != 0)
            break;
        double sig[3];
        vmr_sim_stress(s, VMR_STRESS_PAPER, sig);
        printf("%.3f %.6g %ld\n", vmr_sim_strain(s), sig[1], vmr_sim_t1_count(s));
    }
    vmr_sim_free(&s);
    return st ? 1 : 0;
}
