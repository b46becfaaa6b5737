/* Periodic box with Lees-Edwards offset: edge vectors, image counts, wrapping. */
#include <math.h>
#include "core.h"

void vmr_box_edge_vector(const vmr_mesh *m, int e, double *dx, double *dy)
{
    int a = m->ea[e], b = m->eb[e];
    *dx = m->x[b] - m->x[a] + m->esx[e] * m->Lx + m->esy[e] * m->off;
    *dy = m->y[b] - m->y[a] + m->esy[e] * m->Ly;
}

/* Choose the image counts of edge e so that its vector is (dx, dy). */
void vmr_box_set_shift(vmr_mesh *m, int e, double dx, double dy)
{
    int a = m->ea[e], b = m->eb[e];
    double sy = nearbyint((dy - (m->y[b] - m->y[a])) / m->Ly);
    double sx = nearbyint((dx - (m->x[b] - m->x[a]) - sy * m->off) / m->Lx);
    m->esx[e] = (int)sx;
    m->esy[e] = (int)sy;
}

/* Store vertex v at its periodic image (ix, iy): x += ix Lx + iy off,
 * y += iy Ly. The image counts of its edges change so that every edge vector,
 * and so the physics, is unchanged. */
void vmr_box_move_image(vmr_mesh *m, int v, int ix, int iy)
{
    if (ix == 0 && iy == 0)
        return;
    m->x[v] += ix * m->Lx + iy * m->off;
    m->y[v] += iy * m->Ly;
    for (int k = 0; k < 3; k++) {
        int e = m->ve[3 * v + k];
        if (m->ea[e] == v) {
            m->esx[e] += ix;
            m->esy[e] += iy;
        }
        if (m->eb[e] == v) {
            m->esx[e] -= ix;
            m->esy[e] -= iy;
        }
    }
}

/* Bring vertex v back into [0,Lx) x [0,Ly). Crossing the top or bottom moves
 * it by the Lees-Edwards offset in x; the image counts of its edges absorb
 * the jump so that every edge vector is unchanged. */
/* Reduce *x into [0, L) and return the number of periods removed; the two
 * corrections catch rounding at the ends of the interval. */
static int reduce(double *x, double L)
{
    int k = (int)floor(*x / L);
    double r = *x - k * L;
    if (r >= L) {
        r -= L;
        k++;
    }
    if (r < 0.0) {
        r += L;
        k--;
    }
    *x = r;
    return k;
}

void vmr_box_wrap_vertex(vmr_mesh *m, int v)
{
    double x = m->x[v], y = m->y[v];
    /* a blown-up vertex is left as it is: the invariant check reports it */
    if (!isfinite(x) || !isfinite(y) || fabs(x) > VMR_BOX_MAX_IMAGES * m->Lx || fabs(y) > VMR_BOX_MAX_IMAGES * m->Ly)
        return;
    int iy = reduce(&y, m->Ly);
    x -= iy * m->off;
    int ix = reduce(&x, m->Lx);
    vmr_box_move_image(m, v, -ix, -iy);
    m->x[v] = x; /* exact wrapped values, not the recomputed ones */
    m->y[v] = y;
}

void vmr_box_wrap_all(vmr_mesh *m)
{
    const double Lx = m->Lx, Ly = m->Ly;
    for (int v = 0; v < m->nv; v++) {
        double x = m->x[v], y = m->y[v];
        if (y < 0.0 || y >= Ly || x < 0.0 || x >= Lx)
            vmr_box_wrap_vertex(m, v);
    }
}

/* Advance the Lees-Edwards offset, keeping it in [0, Lx): when it wraps by
 * Lx, edges crossing the top/bottom change their x image count. */
void vmr_box_add_offset(vmr_mesh *m, double doff)
{
    double off = m->off + doff;
    /* a blown-up rate (absurd dt or gain) would overflow the int of reduce():
     * keep the offset as it is, and the invariant check reports the edges */
    if (!isfinite(off) || fabs(off) > VMR_BOX_MAX_IMAGES * m->Lx) {
        m->off = off;
        return;
    }
    int k = reduce(&off, m->Lx);
    m->off = off;
    /* sx Lx + sy off must be unchanged with off' = off - k Lx */
    if (k != 0)
        for (int e = 0; e < m->ne; e++)
            m->esx[e] += k * m->esy[e];
}
