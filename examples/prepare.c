/* The preparation protocol from C: tessellate 36 cells, run them hot, quench
 * and minimise; print what the preparation did.
 * Build: cc prepare.c $(pkg-config --cflags --libs vmrheo) */
#include <stdio.h>
#include "vmrheo/vmrheo.h"

int main(void)
{
    vmr_params p;
    vmr_params_default(&p); /* the paper's tissue: p0 = 3.9, KA = KP = 1 */
    p.N = 36;
    vmr_prepare_opts o;
    vmr_prepare_opts_default(&o);
    o.time_hot = 5.0; /* a short hot run */
    vmr_sim *s = NULL;
    vmr_prepare_stats st;
    int rc = vmr_prepare(&p, &o, &s, &st);
    if (rc) {
        fprintf(stderr, "%s: %s: %s\n", st.phase, vmr_strerror(rc), vmr_error_detail());
        return 1;
    }
    printf("hot_steps %ld\n", st.hot_steps);
    printf("fire_iterations %ld\n", st.fire_iterations);
    printf("converged %d\n", st.converged);
    printf("max_force %.3g\n", st.max_force);
    printf("energy %.10g\n", st.energy);
    printf("t1_events %ld\n", st.t1_events);
    printf("noise_stream %u\n", (unsigned)vmr_sim_noise_stream(s));
    vmr_sim_free(&s);
    return 0;
}
