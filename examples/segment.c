/* A checkpointed run segment from C: shear a prepared tissue for 2000
 * steps in a directory, stop it half way (as a signal handler would, through
 * the stop callback), resume it from its checkpoint and print where it ended.
 * Build: cc segment.c $(pkg-config --cflags --libs vmrheo)
 * Usage: segment [DIR]   (default: a new directory vmr_*_XXXXXX here) */
#define _DEFAULT_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include "vmrheo/vmrheo.h"

static long polls;
static int stop_half_way(void *user)
{
    (void)user;
    return ++polls > 1000;
}

int main(int argc, char **argv)
{
    char tmpl[] = "vmr_segment_XXXXXX";
    const char *dir = argc > 1 ? argv[1] : mkdtemp(tmpl);
    vmr_params p;
    vmr_params_default(&p);
    p.N = 36;
    p.rate = 1e-2;
    vmr_prepare_opts po;
    vmr_prepare_opts_default(&po);
    po.time_hot = 2.0;
    vmr_sim *s = NULL;
    if (!dir || vmr_prepare(&p, &po, &s, NULL) != 0) {
        fprintf(stderr, "preparation: %s\n", vmr_error_detail());
        return 1;
    }
    vmr_segment_opts o;
    vmr_segment_opts_default(&o);
    o.steps = 2000;
    o.output_every = 100;
    o.stop = stop_half_way;
    vmr_segment_result r;
    int st = vmr_segment_run(&s, dir, &o, 0, NULL, &r);
    printf("first invocation: %s after %ld steps, checkpoint %d\n", vmr_strerror(st), r.steps,
           vmr_segment_has_checkpoint(dir));
    vmr_segment_result_free(&r);
    vmr_sim_free(&s); /* the checkpoint holds everything */
    o.stop = NULL;
    st = vmr_segment_run(&s, dir, &o, 1, NULL, &r);
    if (st) {
        fprintf(stderr, "resume: %s\n", vmr_error_detail());
        return 1;
    }
    printf("resumed: %ld more steps, %d rows in %s/timeseries.csv\n", r.steps, r.n, dir);
    printf("strain %.6g sigma_xy %.6g t1_events %ld\n", vmr_sim_strain(s), r.last.sigma_xy, vmr_sim_t1_count(s));
    vmr_segment_result_free(&r);
    vmr_sim_free(&s);
    return 0;
}
