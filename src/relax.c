/* Overlap function, mean squared displacement and relaxation time. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "core.h"
#include "vmrheo/relax.h"

struct vmr_relax {
    int nc, max, n, centre;
    double *t;          /* sample times */
    double *ux, *uy;    /* unwrapped centres, n x nc */
    double *px, *py;    /* last wrapped-frame centres, to unwrap the next sample */
};

int vmr_relax_create(int ncells, int max_samples, int centre, vmr_relax **out)
{
    *out = NULL;
    if (ncells < 1 || max_samples < 2)
        return vmr_fail(VMR_ERR_INVALID, "relax: need at least 1 cell and 2 samples");
    if (centre != VMR_CENTRE_VERTICES && centre != VMR_CENTRE_CENTROID)
        return vmr_fail(VMR_ERR_INVALID, "relax: unknown centre definition %d", centre);
    vmr_relax *r = calloc(1, sizeof *r);
    if (!r)
        return vmr_fail(VMR_ERR_NOMEM, "relax recorder");
    r->nc = ncells;
    r->max = max_samples;
    r->centre = centre;
    size_t tot = (size_t)ncells * (size_t)max_samples;
    r->t = malloc((size_t)max_samples * sizeof *r->t);
    r->ux = malloc(tot * sizeof *r->ux);
    r->uy = malloc(tot * sizeof *r->uy);
    r->px = malloc((size_t)ncells * sizeof *r->px);
    r->py = malloc((size_t)ncells * sizeof *r->py);
    if (!r->t || !r->ux || !r->uy || !r->px || !r->py) {
        vmr_relax_free(&r);
        return vmr_fail(VMR_ERR_NOMEM, "relax recorder of %d cells x %d samples", ncells, max_samples);
    }
    *out = r;
    return VMR_OK;
}

void vmr_relax_free(vmr_relax **rp)
{
    if (!rp || !*rp)
        return;
    vmr_relax *r = *rp;
    free(r->t);
    free(r->ux);
    free(r->uy);
    free(r->px);
    free(r->py);
    free(r);
    *rp = NULL;
}

int vmr_relax_nsamples(const vmr_relax *r) { return r->n; }

/* Centre of cell c in the stored frame of its first vertex. */
static void cell_centre(vmr_sim *s, int c, int centre, double *cx, double *cy)
{
    double px[VMR_MAX_SIDES], py[VMR_MAX_SIDES];
    int n = vmr_sim_cell_polygon(s, c, px, py, VMR_MAX_SIDES);
    if (centre == VMR_CENTRE_VERTICES) {
        double sx = 0, sy = 0;
        for (int k = 0; k < n; k++) {
            sx += px[k];
            sy += py[k];
        }
        *cx = sx / n;
        *cy = sy / n;
        return;
    }
    double a2 = 0, mx = 0, my = 0;
    for (int k = 0; k < n; k++) {
        int j = (k + 1) % n;
        double cr = px[k] * py[j] - px[j] * py[k];
        a2 += cr;
        mx += (px[k] + px[j]) * cr;
        my += (py[k] + py[j]) * cr;
    }
    *cx = mx / (3.0 * a2);
    *cy = my / (3.0 * a2);
}

int vmr_relax_sample(vmr_relax *r, vmr_sim *s, double t)
{
    if (vmr_sim_ncells(s) != r->nc)
        return vmr_fail(VMR_ERR_INVALID, "relax: the tissue has %d cells, the recorder %d", vmr_sim_ncells(s),
                        r->nc);
    if (r->n >= r->max)
        return vmr_fail(VMR_ERR_INVALID, "relax: recorder full (%d samples)", r->max);
    double Lx, Ly, off;
    vmr_sim_box(s, &Lx, &Ly, &off);
    double *ux = r->ux + (size_t)r->n * r->nc, *uy = r->uy + (size_t)r->n * r->nc;
    for (int c = 0; c < r->nc; c++) {
        double cx, cy;
        cell_centre(s, c, r->centre, &cx, &cy);
        if (r->n == 0) {
            ux[c] = cx;
            uy[c] = cy;
        } else {
            /* minimum image of the move, with the Lees-Edwards offset */
            double dx = cx - r->px[c], dy = cy - r->py[c];
            double iy = nearbyint(dy / Ly);
            dy -= iy * Ly;
            dx -= iy * off;
            dx -= nearbyint(dx / Lx) * Lx;
            ux[c] = ux[c - r->nc] + dx;
            uy[c] = uy[c - r->nc] + dy;
        }
        r->px[c] = cx;
        r->py[c] = cy;
    }
    r->t[r->n++] = t;
    return VMR_OK;
}

int vmr_relax_compute(const vmr_relax *r, double cutoff, int nlags, int max_origins, double *t, double *Q,
                      double *msd, int *nout)
{
    *nout = 0;
    if (r->n < 2 || nlags < 2 || max_origins < 1 || !(cutoff > 0))
        return vmr_fail(VMR_ERR_INVALID, "relax: need 2 samples, 2 lags, 1 origin and a positive cutoff");
    const int nc = r->nc, ns = r->n;
    const double a2 = cutoff * cutoff;
    double *dx = malloc((size_t)nc * sizeof *dx), *dy = malloc((size_t)nc * sizeof *dy);
    if (!dx || !dy) {
        free(dx);
        free(dy);
        return vmr_fail(VMR_ERR_NOMEM, "relax");
    }
    int k = 0, last = -1;
    for (int j = 0; j < nlags && k < nlags; j++) {
        /* lag 0, then logarithmically spaced sample lags up to ns - 1 */
        int lag = j == 0 ? 0 : (int)llround(exp(log((double)(ns - 1)) * (double)(j - 1) / (double)(nlags - 2)));
        if (lag <= last)
            continue;
        last = lag;
        int span = ns - lag, stride = span > max_origins ? span / max_origins : 1;
        double qs = 0, ms = 0;
        int no = 0;
        for (int o = 0; o + lag < ns && no < max_origins; o += stride, no++) {
            const double *x0 = r->ux + (size_t)o * nc, *y0 = r->uy + (size_t)o * nc;
            const double *x1 = r->ux + (size_t)(o + lag) * nc, *y1 = r->uy + (size_t)(o + lag) * nc;
            double mx = 0, my = 0;
            for (int c = 0; c < nc; c++) {
                dx[c] = x1[c] - x0[c];
                dy[c] = y1[c] - y0[c];
                mx += dx[c];
                my += dy[c];
            }
            mx /= nc;
            my /= nc;
            int inside = 0;
            double m2 = 0;
            for (int c = 0; c < nc; c++) {
                double ex = dx[c] - mx, ey = dy[c] - my, d2 = ex * ex + ey * ey;
                inside += d2 < a2;
                m2 += d2;
            }
            qs += (double)inside / nc;
            ms += m2 / nc;
        }
        t[k] = r->t[lag] - r->t[0];
        Q[k] = qs / no;
        msd[k] = ms / no;
        k++;
    }
    free(dx);
    free(dy);
    *nout = k;
    return VMR_OK;
}

double vmr_relax_tau(const double *t, const double *Q, int n, double level)
{
    for (int k = 1; k < n; k++)
        if (Q[k] <= level && Q[k - 1] > level) {
            if (t[k - 1] <= 0)
                return t[k] * (Q[k - 1] - level) / (Q[k - 1] - Q[k]);
            double l0 = log(t[k - 1]), l1 = log(t[k]);
            return exp(l0 + (l1 - l0) * (Q[k - 1] - level) / (Q[k - 1] - Q[k]));
        }
    return NAN;
}
