/* Periodic box with Lees-Edwards offset: image counts, wrapping (the edge
 * vector is vmr_box_edge_vector in src/core.h). */
#include <math.h>
#include "core.h"

/* A periodic image count that fits: |c| <= VMR_BOX_MAX_COUNT, so that sums
 * of a few of them never overflow an int. */
static int count_ok(long long c) { return c >= -VMR_BOX_MAX_COUNT && c <= VMR_BOX_MAX_COUNT; }

/* Choose the image counts of edge e so that its vector is (dx, dy). A vector
 * that needs counts beyond VMR_BOX_MAX_COUNT (a blown-up vertex) leaves them
 * unchanged, so that the conversion to int stays defined; returns -1 then. */
int vmr_box_set_shift(vmr_mesh *m, int e, double dx, double dy)
{
    int a = m->ea[e], b = m->eb[e];
    double sy = nearbyint((dy - (m->y[b] - m->y[a])) / m->Ly);
    double sx = nearbyint((dx - (m->x[b] - m->x[a]) - sy * m->off) / m->Lx);
    if (!(fabs(sx) <= (double)VMR_BOX_MAX_COUNT && fabs(sy) <= (double)VMR_BOX_MAX_COUNT))
        return -1;
    m->esx[e] = (int)sx;
    m->esy[e] = (int)sy;
    return 0;
}

/* Store vertex v at its periodic image (ix, iy): x += ix Lx + iy off,
 * y += iy Ly. The image counts of its edges change so that every edge vector,
 * and so the physics, is unchanged. The counts are summed in 64 bits: a move
 * that would take one beyond VMR_BOX_MAX_COUNT is not made (returns -1). */
int vmr_box_move_image(vmr_mesh *m, int v, int ix, int iy)
{
    if (ix == 0 && iy == 0)
        return 0;
    for (int k = 0; k < 3; k++) {
        int e = m->ve[3 * v + k];
        long long sx = m->esx[e], sy = m->esy[e];
        if (m->ea[e] == v) {
            sx += ix;
            sy += iy;
        }
        if (m->eb[e] == v) {
            sx -= ix;
            sy -= iy;
        }
        if (!count_ok(sx) || !count_ok(sy))
            return -1;
    }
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
    return 0;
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

int vmr_box_wrap_vertex(vmr_mesh *m, int v)
{
    double x = m->x[v], y = m->y[v];
    /* a blown-up vertex is left as it is (-1): vmr_sim_step and the
     * invariant check report it */
    if (!isfinite(x) || !isfinite(y) || fabs(x) > VMR_BOX_MAX_IMAGES * m->Lx || fabs(y) > VMR_BOX_MAX_IMAGES * m->Ly)
        return -1;
    int iy = reduce(&y, m->Ly);
    x -= iy * m->off;
    if (!(fabs(x) <= 2 * VMR_BOX_MAX_IMAGES * m->Lx))
        return -1;
    int ix = reduce(&x, m->Lx);
    if (vmr_box_move_image(m, v, -ix, -iy) != 0)
        return -1;
    m->x[v] = x; /* exact wrapped values, not the recomputed ones */
    m->y[v] = y;
    return 0;
}

int vmr_box_wrap_all(vmr_mesh *m) { return vmr_box_wrap_range(m, 0, m->nv); }

int vmr_box_wrap_range(vmr_mesh *m, int lo, int hi)
{
    const double Lx = m->Lx, Ly = m->Ly;
    int bad = 0;
    for (int v = lo; v < hi; v++) {
        double x = m->x[v], y = m->y[v];
        if ((y < 0.0 || y >= Ly || x < 0.0 || x >= Lx || !(x == x && y == y)) && vmr_box_wrap_vertex(m, v) != 0 &&
            !bad)
            bad = v + 1;
    }
    return bad;
}

/* Advance the Lees-Edwards offset, keeping it in [0, Lx): when it wraps by
 * Lx, edges crossing the top/bottom change their x image count. */
int vmr_box_add_offset(vmr_mesh *m, double doff)
{
    double off = m->off + doff;
    /* a blown-up rate (absurd dt or gain) would overflow the int of reduce()
     * or the image counts: keep the offset as it was and return -1, the
     * caller reports the blow-up */
    if (!isfinite(off) || fabs(off) > VMR_BOX_MAX_IMAGES * m->Lx)
        return -1;
    double o = off;
    int k = reduce(&o, m->Lx);
    /* sx Lx + sy off must be unchanged with off' = off - k Lx */
    if (k != 0) {
        for (int e = 0; e < m->ne; e++)
            if (!count_ok((long long)m->esx[e] + (long long)k * m->esy[e]))
                return -1;
        for (int e = 0; e < m->ne; e++)
            m->esx[e] += k * m->esy[e];
    }
    m->off = o;
    return 0;
}
