/* Start-up tests as points of a sweep from C (vmrheo/rheometer.h, the
 * runners behind `vmrheo sweep` with sweep.protocol = startup): two p0 x
 * three shear rates, each point from the tissue prepared once per (p0, seed)
 * (rheometer_sweep_out/prepared/) with its own noise stream, in
 * rheometer_sweep_out/points/ptNNNN; then the table sweep.csv. Running it
 * again skips the finished points (their result.json) and continues a
 * stopped one from its checkpoint. The creep and step-strain runners
 * (vmr_creep_sweep_point_run, vmr_step_strain_sweep_point_run) are called the
 * same way. Build: cc rheometer_sweep.c $(pkg-config --cflags --libs vmrheo) */
#include <stdio.h>
#include <string.h>
#include "vmrheo/prepare.h"
#include "vmrheo/rheometer.h"
#include "vmrheo/status.h"

int main(void)
{
    const char *dir = "rheometer_sweep_out";
    vmr_sweep_opts so;
    memset(&so, 0, sizeof so);
    vmr_params_default(&so.params);
    so.params.N = 36;
    vmr_prepare_opts_default(&so.prepare);
    so.prepare.time_hot = 2;

    vmr_startup_opts uo;
    vmr_startup_opts_default(&uo);
    uo.strain = 0.5;
    uo.segment.output_every = 20;

    const double p0[2] = {3.7, 3.9}, rates[3] = {0.01, 0.03, 0.1};
    vmr_sweep_point pt[6];
    vmr_startup_result r[6];
    int n = 0;
    for (int a = 0; a < 2; a++)
        for (int b = 0; b < 3; b++, n++) {
            vmr_sweep_point x = {n, p0[a], 2e-4, rates[b], 1};
            pt[n] = x;
            /* done before: read its result; else run it */
            if (vmr_startup_sweep_point_done(dir, n, NULL, &r[n]))
                continue;
            int st = vmr_startup_sweep_point_run(dir, &pt[n], &so, &uo, &r[n]);
            if (st) {
                fprintf(stderr, "rheometer_sweep: point %d: %s: %s\n", n, vmr_strerror(st), vmr_error_detail());
                return 1;
            }
        }
    for (int i = 0; i < n; i++)
        printf("p0 %.2f rate %-5g: peak %.4g at strain %.3g, steady %.4g, overshoot %.3g\n", pt[i].p0, pt[i].value,
               r[i].peak_stress, r[i].peak_strain, r[i].steady_stress, r[i].overshoot);
    int st = vmr_startup_sweep_csv("rheometer_sweep_out/sweep.csv", pt, r, n, NULL, NULL);
    if (st) {
        fprintf(stderr, "rheometer_sweep: sweep.csv: %s: %s\n", vmr_strerror(st), vmr_error_detail());
        return 1;
    }
    printf("table: rheometer_sweep_out/sweep.csv\n");
    return 0;
}
