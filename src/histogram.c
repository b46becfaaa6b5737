/* Histograms of per-cell quantities and of the major-axis orientation
 * (vmrheo/histogram.h), over GSL's histogram struct.
 */
#include "vmrheo/histogram.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_histogram.h>

#include "buf.h"
#include "internal.h"

static const double vmr_hist_pi = 3.14159265358979323846;

/* The gsl_histogram struct is filled by hand rather than by
 * gsl_histogram_alloc: GSL reports allocation failures through its error
 * handler (abort by default), and the library must not exit. The range
 * array carries one spare +inf slot because GSL's uniform-bin shortcut may
 * look at range[n + 1] for an x that rounds onto the last edge. */
static int ghist_init(gsl_histogram *g, int nbins, double lo, double hi)
{
    g->n = (size_t)nbins;
    g->range = malloc(((size_t)nbins + 2) * sizeof *g->range);
    g->bin = calloc((size_t)nbins, sizeof *g->bin);
    if (!g->range || !g->bin) {
        free(g->range);
        free(g->bin);
        g->range = g->bin = NULL;
        return vmr_fail(VMR_ERR_NOMEM, "histogram of %d bins", nbins);
    }
    gsl_histogram_set_ranges_uniform(g, lo, hi);
    g->range[nbins + 1] = INFINITY;
    return VMR_OK;
}

static void ghist_release(gsl_histogram *g)
{
    free(g->range);
    free(g->bin);
    g->range = g->bin = NULL;
}

struct vmr_hist {
    gsl_histogram g;
    double under, over, total;
    long n;
};

int vmr_hist_create(int nbins, double lo, double hi, vmr_hist **out)
{
    if (!out)
        return vmr_fail(VMR_ERR_INVALID, "vmr_hist_create: NULL output");
    *out = NULL;
    if (nbins < 1)
        return vmr_fail(VMR_ERR_INVALID, "histogram: nbins = %d must be >= 1", nbins);
    if (!isfinite(lo) || !isfinite(hi) || !(lo < hi))
        return vmr_fail(VMR_ERR_INVALID, "histogram: range [%g, %g) must be finite with lo < hi",
                        lo, hi);
    vmr_hist *h = calloc(1, sizeof *h);
    if (!h)
        return vmr_fail(VMR_ERR_NOMEM, "histogram");
    int st = ghist_init(&h->g, nbins, lo, hi);
    if (st) {
        free(h);
        return st;
    }
    *out = h;
    return VMR_OK;
}

void vmr_hist_free(vmr_hist **h)
{
    if (!h || !*h)
        return;
    ghist_release(&(*h)->g);
    free(*h);
    *h = NULL;
}

void vmr_hist_reset(vmr_hist *h)
{
    if (!h)
        return;
    gsl_histogram_reset(&h->g);
    h->under = h->over = h->total = 0;
    h->n = 0;
}

int vmr_hist_add(vmr_hist *h, double x, double weight)
{
    if (!h)
        return vmr_fail(VMR_ERR_INVALID, "vmr_hist_add: NULL histogram");
    /* A NaN would reach an undefined float-to-size_t conversion inside GSL. */
    if (!isfinite(x))
        return vmr_fail(VMR_ERR_INVALID, "histogram sample %g is not finite", x);
    if (!isfinite(weight) || !(weight >= 0))
        return vmr_fail(VMR_ERR_INVALID, "histogram weight %g must be finite and >= 0", weight);
    size_t nb = h->g.n;
    if (x < h->g.range[0])
        h->under += weight;
    else if (x >= h->g.range[nb])
        h->over += weight;
    else
        gsl_histogram_accumulate(&h->g, x, weight);
    h->total += weight;
    h->n++;
    return VMR_OK;
}

int vmr_hist_add_values(vmr_hist *h, const double *x, int n)
{
    if (!h || (n > 0 && !x))
        return vmr_fail(VMR_ERR_INVALID, "vmr_hist_add_values: NULL argument");
    if (n < 0)
        return vmr_fail(VMR_ERR_INVALID, "vmr_hist_add_values: n = %d", n);
    /* All or nothing: a bad value must not leave half of a snapshot behind. */
    for (int i = 0; i < n; i++)
        if (!isfinite(x[i]))
            return vmr_fail(VMR_ERR_INVALID, "histogram sample %d = %g is not finite", i, x[i]);
    for (int i = 0; i < n; i++)
        vmr_hist_add(h, x[i], 1.0);
    return VMR_OK;
}

int vmr_hist_add_cell_field(vmr_hist *h, vmr_sim *s, const char *name, const vmr_class_opts *o)
{
    if (!h || !s)
        return vmr_fail(VMR_ERR_INVALID, "vmr_hist_add_cell_field: NULL argument");
    int nc = vmr_sim_ncells(s);
    double *v = malloc((size_t)nc * sizeof *v);
    if (!v)
        return vmr_fail(VMR_ERR_NOMEM, "field of %d cells", nc);
    int st = vmr_sim_cell_field(s, name, o, v);
    if (!st)
        st = vmr_hist_add_values(h, v, nc);
    free(v);
    return st;
}

int vmr_hist_nbins(const vmr_hist *h) { return h ? (int)h->g.n : 0; }

int vmr_hist_bin_range(const vmr_hist *h, int i, double *lo, double *hi)
{
    if (!h || i < 0 || (size_t)i >= h->g.n)
        return vmr_fail(VMR_ERR_INVALID, "histogram bin %d out of range", i);
    if (lo)
        *lo = h->g.range[i];
    if (hi)
        *hi = h->g.range[i + 1];
    return VMR_OK;
}

double vmr_hist_count(const vmr_hist *h, int i)
{
    if (!h || i < 0 || (size_t)i >= h->g.n)
        return NAN;
    return h->g.bin[i];
}

double vmr_hist_density(const vmr_hist *h, int i)
{
    if (!h || i < 0 || (size_t)i >= h->g.n)
        return NAN;
    if (h->total <= 0)
        return 0.0;
    return h->g.bin[i] / (h->total * (h->g.range[i + 1] - h->g.range[i]));
}

double vmr_hist_underflow(const vmr_hist *h) { return h ? h->under : NAN; }
double vmr_hist_overflow(const vmr_hist *h) { return h ? h->over : NAN; }
double vmr_hist_total_weight(const vmr_hist *h) { return h ? h->total : NAN; }
long vmr_hist_nsamples(const vmr_hist *h) { return h ? h->n : 0; }

/* Write the formatted buffer atomically and free it. */
static int tb_write(vmr_buf *b, const char *path)
{
    int st;
    if (b->failed)
        st = vmr_fail(VMR_ERR_NOMEM, "formatting %s", path);
    else
        st = vmr_write_file_atomic(path, b->data, b->len);
    vmr_buf_free(b);
    return st;
}

/* Bin edges are printed with 17 digits so that a reader recovers them
 * exactly; a count is an exact integer whenever all weights are 1. */
int vmr_hist_write_csv(const vmr_hist *h, const char *path)
{
    if (!h || !path)
        return vmr_fail(VMR_ERR_INVALID, "vmr_hist_write_csv: NULL argument");
    vmr_buf b = {0};
    vmr_buf_printf(&b, "bin_lo,bin_hi,center,count,density\n");
    for (size_t i = 0; i < h->g.n; i++) {
        double lo = h->g.range[i], hi = h->g.range[i + 1];
        vmr_buf_printf(&b, "%.17g,%.17g,%.17g,%.17g,%.17g\n", lo, hi, 0.5 * (lo + hi), h->g.bin[i],
                  vmr_hist_density(h, (int)i));
    }
    return tb_write(&b, path);
}

/* ----------------------------------------------------- orientation histogram */

struct vmr_orient_hist {
    gsl_histogram cnt; /* number of axes per bin */
    gsl_histogram ars; /* summed aspect ratio per bin */
    long n;
    long skipped; /* self-intersecting cells left out (no axis) */
};

int vmr_orient_hist_create(int nbins, vmr_orient_hist **out)
{
    if (!out)
        return vmr_fail(VMR_ERR_INVALID, "vmr_orient_hist_create: NULL output");
    *out = NULL;
    if (nbins < 1)
        return vmr_fail(VMR_ERR_INVALID, "orientation histogram: nbins = %d must be >= 1", nbins);
    vmr_orient_hist *h = calloc(1, sizeof *h);
    if (!h)
        return vmr_fail(VMR_ERR_NOMEM, "orientation histogram");
    int st = ghist_init(&h->cnt, nbins, -90.0, 90.0);
    if (!st) {
        st = ghist_init(&h->ars, nbins, -90.0, 90.0);
        if (st)
            ghist_release(&h->cnt);
    }
    if (st) {
        free(h);
        return st;
    }
    *out = h;
    return VMR_OK;
}

void vmr_orient_hist_free(vmr_orient_hist **h)
{
    if (!h || !*h)
        return;
    ghist_release(&(*h)->cnt);
    ghist_release(&(*h)->ars);
    free(*h);
    *h = NULL;
}

void vmr_orient_hist_reset(vmr_orient_hist *h)
{
    if (!h)
        return;
    gsl_histogram_reset(&h->cnt);
    gsl_histogram_reset(&h->ars);
    h->n = 0;
    h->skipped = 0;
}

/* An axis has period 180 degrees: fold into [-90, 90). */
static double fold_degrees(double rad)
{
    double d = fmod(rad * (180.0 / vmr_hist_pi) + 90.0, 180.0);
    if (d < 0)
        d += 180.0;
    /* -tiny + 180 may round to 180 itself */
    if (d >= 180.0)
        d -= 180.0;
    return d - 90.0;
}

int vmr_orient_hist_add(vmr_orient_hist *h, double angle, double aspect_ratio)
{
    if (!h)
        return vmr_fail(VMR_ERR_INVALID, "vmr_orient_hist_add: NULL histogram");
    if (!isfinite(angle))
        return vmr_fail(VMR_ERR_INVALID, "orientation angle %g is not finite", angle);
    if (!isfinite(aspect_ratio) || !(aspect_ratio > 0))
        return vmr_fail(VMR_ERR_INVALID, "aspect ratio %g must be finite and > 0", aspect_ratio);
    double d = fold_degrees(angle);
    gsl_histogram_accumulate(&h->cnt, d, 1.0);
    gsl_histogram_accumulate(&h->ars, d, aspect_ratio);
    h->n++;
    return VMR_OK;
}

/* the mark vmr_sim_cell_shapes leaves on a self-intersecting cell */
static int bowtie(const vmr_cell_shape *c) { return isnan(c->angle) && isnan(c->aspect_ratio); }

long vmr_orient_hist_nskipped(const vmr_orient_hist *h) { return h ? h->skipped : 0; }

int vmr_orient_hist_set_skipped(vmr_orient_hist *h, long n)
{
    if (!h || n < 0)
        return vmr_fail(VMR_ERR_INVALID, "vmr_orient_hist_set_skipped: %s", h ? "negative count" : "NULL histogram");
    h->skipped = n;
    return VMR_OK;
}

int vmr_orient_hist_add_shapes(vmr_orient_hist *h, const vmr_cell_shape *sh, int n)
{
    if (!h || (n > 0 && !sh))
        return vmr_fail(VMR_ERR_INVALID, "vmr_orient_hist_add_shapes: NULL argument");
    if (n < 0)
        return vmr_fail(VMR_ERR_INVALID, "vmr_orient_hist_add_shapes: n = %d", n);
    for (int i = 0; i < n; i++)
        if (!bowtie(&sh[i]) &&
            (!isfinite(sh[i].angle) || !isfinite(sh[i].aspect_ratio) || !(sh[i].aspect_ratio > 0)))
            return vmr_fail(VMR_ERR_INVALID, "shape %d: angle %g, aspect ratio %g", i,
                            sh[i].angle, sh[i].aspect_ratio);
    for (int i = 0; i < n; i++) {
        if (bowtie(&sh[i]))
            h->skipped++;
        else
            vmr_orient_hist_add(h, sh[i].angle, sh[i].aspect_ratio);
    }
    return VMR_OK;
}

int vmr_orient_hist_add_sim(vmr_orient_hist *h, vmr_sim *s)
{
    if (!h || !s)
        return vmr_fail(VMR_ERR_INVALID, "vmr_orient_hist_add_sim: NULL argument");
    int nc = vmr_sim_ncells(s);
    vmr_cell_shape *sh = malloc((size_t)nc * sizeof *sh);
    if (!sh)
        return vmr_fail(VMR_ERR_NOMEM, "shapes of %d cells", nc);
    int st = vmr_sim_cell_shapes(s, sh);
    if (!st)
        st = vmr_orient_hist_add_shapes(h, sh, nc);
    free(sh);
    return st;
}

int vmr_orient_hist_nbins(const vmr_orient_hist *h) { return h ? (int)h->cnt.n : 0; }

int vmr_orient_hist_bin_range(const vmr_orient_hist *h, int i, double *lo, double *hi)
{
    if (!h || i < 0 || (size_t)i >= h->cnt.n)
        return vmr_fail(VMR_ERR_INVALID, "orientation bin %d out of range", i);
    if (lo)
        *lo = h->cnt.range[i];
    if (hi)
        *hi = h->cnt.range[i + 1];
    return VMR_OK;
}

long vmr_orient_hist_count(const vmr_orient_hist *h, int i)
{
    if (!h || i < 0 || (size_t)i >= h->cnt.n)
        return -1;
    return (long)h->cnt.bin[i];
}

double vmr_orient_hist_mean_aspect_ratio(const vmr_orient_hist *h, int i)
{
    if (!h || i < 0 || (size_t)i >= h->cnt.n || !(h->cnt.bin[i] > 0))
        return NAN;
    return h->ars.bin[i] / h->cnt.bin[i];
}

long vmr_orient_hist_nsamples(const vmr_orient_hist *h) { return h ? h->n : 0; }

int vmr_orient_hist_write_csv(const vmr_orient_hist *h, const char *path)
{
    if (!h || !path)
        return vmr_fail(VMR_ERR_INVALID, "vmr_orient_hist_write_csv: NULL argument");
    vmr_buf b = {0};
    vmr_buf_printf(&b, "angle_lo,angle_hi,angle_center,count,fraction,mean_aspect_ratio\n");
    for (size_t i = 0; i < h->cnt.n; i++) {
        double lo = h->cnt.range[i], hi = h->cnt.range[i + 1];
        long k = (long)h->cnt.bin[i];
        double frac = h->n > 0 ? (double)k / (double)h->n : 0.0;
        vmr_buf_printf(&b, "%.17g,%.17g,%.17g,%ld,%.17g,", lo, hi, 0.5 * (lo + hi), k, frac);
        if (k > 0)
            vmr_buf_printf(&b, "%.17g\n", h->ars.bin[i] / h->cnt.bin[i]);
        else
            vmr_buf_printf(&b, "nan\n");
    }
    return tb_write(&b, path);
}

/* Exact state of the accumulators, so that a checkpointed run can resume
 * them bit for bit. */
int vmr_hist_get_state(const vmr_hist *h, double *bins, double *under, double *over, double *total, long *n)
{
    if (!h || !bins || !under || !over || !total || !n)
        return vmr_fail(VMR_ERR_INVALID, "vmr_hist_get_state: NULL argument");
    for (size_t i = 0; i < h->g.n; i++)
        bins[i] = h->g.bin[i];
    *under = h->under;
    *over = h->over;
    *total = h->total;
    *n = h->n;
    return VMR_OK;
}

int vmr_hist_set_state(vmr_hist *h, const double *bins, double under, double over, double total, long n)
{
    if (!h || !bins)
        return vmr_fail(VMR_ERR_INVALID, "vmr_hist_set_state: NULL argument");
    for (size_t i = 0; i < h->g.n; i++)
        h->g.bin[i] = bins[i];
    h->under = under;
    h->over = over;
    h->total = total;
    h->n = n;
    return VMR_OK;
}

int vmr_orient_hist_get_state(const vmr_orient_hist *h, double *counts, double *ar_sums, long *n)
{
    if (!h || !counts || !ar_sums || !n)
        return vmr_fail(VMR_ERR_INVALID, "vmr_orient_hist_get_state: NULL argument");
    for (size_t i = 0; i < h->cnt.n; i++) {
        counts[i] = h->cnt.bin[i];
        ar_sums[i] = h->ars.bin[i];
    }
    *n = h->n;
    return VMR_OK;
}

int vmr_orient_hist_set_state(vmr_orient_hist *h, const double *counts, const double *ar_sums, long n)
{
    if (!h || !counts || !ar_sums)
        return vmr_fail(VMR_ERR_INVALID, "vmr_orient_hist_set_state: NULL argument");
    for (size_t i = 0; i < h->cnt.n; i++) {
        h->cnt.bin[i] = counts[i];
        h->ars.bin[i] = ar_sums[i];
    }
    h->n = n;
    return VMR_OK;
}
