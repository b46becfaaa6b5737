/* The relaxation measurement from C: overlap Q(t), mean squared displacement
 * and relaxation time tau (Q(tau) = 1/3) of small unsheared tissues at two
 * shape indices, two independent runs each (vmrheo/relax.h; the protocol of
 * `vmrheo relax`, with the library's default preparation).
 * Build: cc relax.c $(pkg-config --cflags --libs vmrheo) */
#include <stdio.h>
#include "vmrheo/relax.h"
#include "vmrheo/sim.h"
#include "vmrheo/status.h"

static void progress(int ip0, double p0, int run, int runs, const vmr_relax_row *row, void *user)
{
    (void)ip0;
    (void)user;
    if (row)
        printf("# p0 = %.2f: tau = %.4g +- %.2g (%d of %d runs reached Q = 1/3)\n", p0, row->tau, row->tau_err,
               row->runs_reached, runs);
    else
        fprintf(stderr, "p0 = %.2f: run %d of %d\n", p0, run + 1, runs);
}

int main(void)
{
    vmr_params p;
    vmr_params_default(&p);
    p.N = 36;
    p.T = 2e-2; /* hot enough to decorrelate within the record */
    vmr_relax_opts o;
    vmr_relax_opts_default(&o);
    o.equilibrate = 5;
    o.time = 40;
    o.nlags = 12;
    o.max_origins = 8;
    const double p0[2] = {3.9, 4.2};
    vmr_relax_table t;
    int st = vmr_relax_table_run(&p, p0, 2, 2, &o, NULL, progress, NULL, &t);
    if (st) {
        fprintf(stderr, "relax: %s: %s\n", vmr_strerror(st), vmr_error_detail());
        return 1;
    }
    printf("# p0 t Q Q_err msd\n");
    for (int a = 0; a < t.nrows; a++) {
        const vmr_relax_row *w = &t.rows[a];
        for (int j = 0; j < w->n; j++)
            printf("%.2f %.4g %.4f %.2g %.4g\n", w->p0, w->t[j], w->Q[j], w->Q_err[j], w->msd[j]);
    }
    vmr_relax_table_free(&t);
    return 0;
}
