/* vmrheo: relaxation dynamics of an unsheared tissue: overlap function Q(t),
 * mean squared displacement and relaxation time, from cell centres. */
#ifndef VMRHEO_RELAX_H
#define VMRHEO_RELAX_H
#include "vmrheo/sim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* How a cell's centre is defined. */
enum { VMR_CENTRE_VERTICES = 0, /* mean of its vertex positions */
       VMR_CENTRE_CENTROID = 1  /* area centroid of its polygon */ };

typedef struct vmr_relax vmr_relax;

/* A recorder of unwrapped cell centres for up to max_samples samples. */
VMR_API int vmr_relax_create(int ncells, int max_samples, int centre, vmr_relax **out);
VMR_API void vmr_relax_free(vmr_relax **r);

/* Record the centres of every cell now (time t). Centres are unwrapped by
 * adding each sample's minimum-image move, so samples must be close enough
 * that no centre moves half a box between two of them. */
VMR_API int vmr_relax_sample(vmr_relax *r, vmr_sim *s, double t);
VMR_API int vmr_relax_nsamples(const vmr_relax *r);

/* Q(t) = (1/N) sum_i w(|d_i(t)|) with w = 1 below cutoff, 0 above, and the
 * mean squared displacement, for lags on a logarithmic grid of about nlags
 * points (lag 0 first), each averaged over up to max_origins time origins
 * spread over the record. d_i is cell i's displacement minus the mean
 * displacement of all cells (centre-of-mass drift removed). Arrays of
 * length nlags; *n receives the number of lags filled. */
VMR_API int vmr_relax_compute(const vmr_relax *r, double cutoff, int nlags, int max_origins, double *t,
                              double *Q, double *msd, int *n);

/* First time at which Q falls to level, by linear interpolation in log t
 * between the bracketing lags; NaN when Q stays above level. */
VMR_API double vmr_relax_tau(const double *t, const double *Q, int n, double level);

#ifdef __cplusplus
}
#endif
#endif
