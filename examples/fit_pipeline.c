/* A fit pipeline from C: the solid-branch step (Herschel-Bulkley per curve,
 * pooled B and n, the yield lines with their common C, pstar) on a tiny
 * synthetic table of rate-controlled flow curves made from known constants,
 * then the constants it recovered.
 * Build: cc fit_pipeline.c $(pkg-config --cflags --libs vmrheo) */
#include <math.h>
#include <stdio.h>
#include "vmrheo/vmrheo.h"

int main(void)
{
    /* the truth: sigma = C (pstar - p0) + B gdot^n at T = 1e-3 */
    const double C = 0.52, pstar = 4.05, B = 0.16, n = 0.33, T = 1e-3;
    vmr_fit_data d = {0};
    for (int k = 0; k < 4; k++) {
        double p0 = 3.90 + 0.03 * k;
        for (int i = 0; i < 8; i++) {
            double gdot = pow(10.0, -4.0 + 0.4 * i);
            /* rates off by +-1 %, as a measurement would be */
            double sigma = C * (pstar - p0) + B * pow(gdot * (i % 2 ? 1.01 : 0.99), n);
            vmr_fit_row row = {p0, T, sigma, 0.01 * sigma, gdot, NAN, VMR_FIT_RATE, 1};
            if (vmr_fit_data_add(&d, &row) != VMR_OK)
                return 1;
        }
    }
    vmr_model_params p, err;
    vmr_model_params_default(&p); /* the constants the step does not fit */
    vmr_fit_errors_clear(&err);
    vmr_fit_hb_opts o;
    vmr_fit_hb_opts_default(&o);
    vmr_fit_hb_result r;
    int st = vmr_fit_hb_run(&d, &o, &p, &err, &r);
    if (st) {
        fprintf(stderr, "%s: %s\n", vmr_strerror(st), vmr_error_detail());
        vmr_fit_hb_result_free(&r);
        vmr_fit_data_free(&d);
        return 1;
    }
    for (size_t k = 0; k < r.ncurves; k++)
        printf("curve p0=%g: sigma_y=%.4f B=%.4f n=%.4f\n", r.curve[k].p0,
               r.curve[k].fit.par[VMR_HB_SIGMA_Y], r.curve[k].fit.par[VMR_HB_B],
               r.curve[k].fit.par[VMR_HB_N]);
    printf("B     = %.4f +- %.2g (true %.4f)\n", p.B, err.B, B);
    printf("n     = %.4f +- %.2g (true %.4f)\n", p.n, err.n, n);
    printf("C     = %.4f +- %.2g (true %.4f)\n", p.C, err.C, C);
    printf("pstar = %.4f +- %.2g (true %.4f)\n", p.pstar, err.pstar, pstar);
    vmr_fit_hb_result_free(&r);
    vmr_fit_data_free(&d);
    return 0;
}
