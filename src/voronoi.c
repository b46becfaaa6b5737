/* Disordered initial state: periodic Voronoi tessellation through qhull.
 *
 * The N points are replicated over 3x3 periodic images and triangulated
 * (Delaunay, qhull "d Qbb Qt"). Each Voronoi vertex is the circumcentre of a
 * triangle; the triangles whose circumcentre falls in the central box are the
 * 2N distinct vertices. Every triangle is named by its three points as
 * (original index, image) relative to the image of its circumcentre, an exact
 * integer key, so images of the same vertex are identified without comparing
 * floating-point positions. Circumcentres are computed from differences of
 * the original coordinates so that all images of a triangle give bitwise the
 * same relative centre and land in the central box exactly once.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <libqhull_r/qhull_ra.h>
#include "core.h"

typedef struct {
    int k[3];
    int id;
} tri_key;

static int key_cmp(const void *pa, const void *pb)
{
    const tri_key *a = pa, *b = pb;
    for (int i = 0; i < 3; i++)
        if (a->k[i] != b->k[i])
            return a->k[i] < b->k[i] ? -1 : 1;
    return 0;
}

typedef struct {
    int n;
    const double *px, *py;
    double Lx, Ly;
} vor_ctx;

/* Relative circumcentre of triangle t and its image (ix, iy); fills the key. */
static int tri_info(const vor_ctx *c, const int *pid, tri_key *key, double *cx, double *cy,
                    int *ix, int *iy)
{
    int o[3], dx[3], dy[3];
    for (int k = 0; k < 3; k++) {
        o[k] = pid[k] % c->n;
        int img = pid[k] / c->n;
        dx[k] = img / 3 - 1;
        dy[k] = img % 3 - 1;
    }
    int A = 0;
    for (int k = 1; k < 3; k++)
        if (o[k] < o[A] || (o[k] == o[A] && (dx[k] < dx[A] || (dx[k] == dx[A] && dy[k] < dy[A]))))
            A = k;
    int B = (A + 1) % 3, C = (A + 2) % 3;
    double bx = (c->px[o[B]] - c->px[o[A]]) + (dx[B] - dx[A]) * c->Lx;
    double by = (c->py[o[B]] - c->py[o[A]]) + (dy[B] - dy[A]) * c->Ly;
    double qx = (c->px[o[C]] - c->px[o[A]]) + (dx[C] - dx[A]) * c->Lx;
    double qy = (c->py[o[C]] - c->py[o[A]]) + (dy[C] - dy[A]) * c->Ly;
    double d = 2.0 * (bx * qy - by * qx);
    if (d == 0.0)
        return -1;
    double b2 = bx * bx + by * by, q2 = qx * qx + qy * qy;
    double ux = (qy * b2 - by * q2) / d, uy = (bx * q2 - qx * b2) / d;
    double wx = c->px[o[A]] + ux, wy = c->py[o[A]] + uy;
    double fx = floor(wx / c->Lx), fy = floor(wy / c->Ly);
    *ix = (int)fx + dx[A];
    *iy = (int)fy + dy[A];
    *cx = wx - fx * c->Lx; /* position of the central-image copy */
    *cy = wy - fy * c->Ly;
    for (int k = 0; k < 3; k++) {
        int ddx = dx[k] - *ix, ddy = dy[k] - *iy;
        if (ddx < -2 || ddx > 2 || ddy < -2 || ddy > 2)
            return -1;
        key->k[k] = o[k] * 25 + (ddx + 2) * 5 + (ddy + 2);
    }
    /* sort the three codes */
    for (int i = 0; i < 2; i++)
        for (int j = i + 1; j < 3; j++)
            if (key->k[j] < key->k[i]) {
                int t = key->k[i];
                key->k[i] = key->k[j];
                key->k[j] = t;
            }
    return 0;
}

typedef struct {
    int cell, u, w; /* cell: slot c * VMR_MS + side once numbered */
    double dx, dy;
    int lo, hi;
} half_edge;

static int he_cmp(const void *pa, const void *pb)
{
    const half_edge *a = pa, *b = pb;
    if (a->lo != b->lo)
        return a->lo < b->lo ? -1 : 1;
    if (a->hi != b->hi)
        return a->hi < b->hi ? -1 : 1;
    if (a->cell != b->cell)
        return a->cell < b->cell ? -1 : 1;
    return 0;
}

typedef struct {
    double ang, rx, ry;
    int vid;
} corner;

static int corner_cmp(const void *pa, const void *pb)
{
    const corner *a = pa, *b = pb;
    return (a->ang > b->ang) - (a->ang < b->ang);
}

static int run_qhull(int npts, double *coords, int **tri_out, int *ntri_out)
{
    char *errbuf = NULL;
    size_t errlen = 0;
    FILE *errf = open_memstream(&errbuf, &errlen);
    if (!errf)
        return vmr_fail(VMR_ERR_NOMEM, "qhull: cannot open an error stream");
    qhT qh_qh;
    qhT *qh = &qh_qh;
    qh_zero(qh, errf);
    char opts[] = "qhull d Qbb Qt";
    int code = qh_new_qhull(qh, 2, npts, coords, False, opts, NULL, errf);
    int st = VMR_OK;
    int ntri = 0, *tri = NULL;
    if (code) {
        fflush(errf);
        st = vmr_fail(VMR_ERR_GEOMETRY, "qhull failed (code %d): %.300s", code, errbuf ? errbuf : "");
    } else {
        facetT *facet;
        vertexT *vertex, **vertexp;
        FORALLfacets if (!facet->upperdelaunay) ntri++;
        tri = malloc((size_t)3 * (size_t)(ntri > 0 ? ntri : 1) * sizeof *tri);
        if (!tri) {
            st = vmr_fail(VMR_ERR_NOMEM, "qhull triangles");
        } else {
            int t = 0;
            FORALLfacets
            {
                if (facet->upperdelaunay)
                    continue;
                int k = 0;
                FOREACHvertex_(facet->vertices)
                {
                    if (k < 3)
                        tri[3 * t + k] = qh_pointid(qh, vertex->point);
                    k++;
                }
                if (k != 3) {
                    st = vmr_fail(VMR_ERR_GEOMETRY, "qhull returned a facet with %d vertices", k);
                    break;
                }
                t++;
            }
        }
    }
    int curlong, totlong;
    qh_freeqhull(qh, !qh_ALL);
    qh_memfreeshort(qh, &curlong, &totlong);
    fclose(errf);
    free(errbuf);
    if (st) {
        free(tri);
        return st;
    }
    *tri_out = tri;
    *ntri_out = ntri;
    return VMR_OK;
}

int vmr_voronoi_build(vmr_mesh *m, int n, const double *px, const double *py, double Lx, double Ly)
{
    if (n < 4)
        return vmr_fail(VMR_ERR_INVALID, "tissue.N = %d is too small for a periodic tessellation", n);
    int npts = 9 * n, st = VMR_OK;
    double *coords = malloc((size_t)2 * npts * sizeof *coords);
    int *tri = NULL, ntri = 0;
    tri_key *keys = NULL;
    int *tri_vid = NULL, *cell_cnt = NULL, *cell_tris = NULL;
    half_edge *hes = NULL;
    double *vx = NULL, *vy = NULL;
    memset(m, 0, sizeof *m);
    if (!coords)
        return vmr_fail(VMR_ERR_NOMEM, "tessellation of %d points", n);
    for (int img = 0; img < 9; img++) {
        int dx = img / 3 - 1, dy = img % 3 - 1;
        for (int i = 0; i < n; i++) {
            coords[2 * (img * n + i)] = px[i] + dx * Lx;
            coords[2 * (img * n + i) + 1] = py[i] + dy * Ly;
        }
    }
    st = run_qhull(npts, coords, &tri, &ntri);
    if (st)
        goto done;
    vor_ctx ctx = {n, px, py, Lx, Ly};
    keys = malloc((size_t)ntri * sizeof *keys);
    tri_vid = malloc((size_t)ntri * sizeof *tri_vid);
    vx = malloc((size_t)ntri * sizeof *vx);
    vy = malloc((size_t)ntri * sizeof *vy);
    if (!keys || !tri_vid || !vx || !vy) {
        st = vmr_fail(VMR_ERR_NOMEM, "tessellation");
        goto done;
    }
    int nv = 0;
    for (int t = 0; t < ntri; t++) {
        tri_key k;
        double cx, cy;
        int ix, iy;
        tri_vid[t] = -1;
        if (tri_info(&ctx, tri + 3 * t, &k, &cx, &cy, &ix, &iy) == 0 && ix == 0 && iy == 0) {
            k.id = nv;
            keys[nv] = k;
            vx[nv] = cx;
            vy[nv] = cy;
            nv++;
        }
    }
    if (nv != 2 * n) {
        st = vmr_fail(VMR_ERR_GEOMETRY, "periodic tessellation of %d points has %d vertices (need %d); "
                      "points may be degenerate", n, nv, 2 * n);
        goto done;
    }
    qsort(keys, (size_t)nv, sizeof *keys, key_cmp);
    for (int i = 1; i < nv; i++)
        if (key_cmp(keys + i - 1, keys + i) == 0) {
            st = vmr_fail(VMR_ERR_GEOMETRY, "two tessellation vertices share a key");
            goto done;
        }
    /* corners of each central cell, from the triangles around its point */
    cell_cnt = calloc((size_t)n, sizeof *cell_cnt);
    cell_tris = malloc((size_t)n * VMR_MS * sizeof *cell_tris);
    if (!cell_cnt || !cell_tris) {
        st = vmr_fail(VMR_ERR_NOMEM, "tessellation");
        goto done;
    }
    for (int t = 0; t < ntri; t++)
        for (int k = 0; k < 3; k++) {
            int pid = tri[3 * t + k];
            if (pid / n != 4)
                continue;
            int c = pid % n;
            if (cell_cnt[c] >= VMR_MS) {
                st = vmr_fail(VMR_ERR_GEOMETRY, "cell %d has more than %d sides", c, VMR_MS);
                goto done;
            }
            cell_tris[c * VMR_MS + cell_cnt[c]++] = t;
        }
    st = vmr_mesh_alloc(m, nv, 3 * n, n);
    if (st)
        goto done;
    m->Lx = Lx;
    m->Ly = Ly;
    m->off = 0.0;
    for (int v = 0; v < nv; v++) {
        m->x[v] = vx[v];
        m->y[v] = vy[v];
    }
    hes = malloc((size_t)n * VMR_MS * sizeof *hes);
    if (!hes) {
        st = vmr_fail(VMR_ERR_NOMEM, "tessellation");
        goto done;
    }
    int nhe = 0;
    for (int c = 0; c < n; c++) {
        corner cr[VMR_MS];
        int cnt = cell_cnt[c];
        if (cnt < 3) {
            st = vmr_fail(VMR_ERR_GEOMETRY, "cell %d has %d corners", c, cnt);
            goto done;
        }
        for (int j = 0; j < cnt; j++) {
            int t = cell_tris[c * VMR_MS + j];
            tri_key k;
            double cx, cy;
            int ix, iy;
            if (tri_info(&ctx, tri + 3 * t, &k, &cx, &cy, &ix, &iy)) {
                st = vmr_fail(VMR_ERR_GEOMETRY, "degenerate triangle around cell %d", c);
                goto done;
            }
            tri_key *f = bsearch(&k, keys, (size_t)nv, sizeof *keys, key_cmp);
            if (!f) {
                st = vmr_fail(VMR_ERR_GEOMETRY, "corner of cell %d has no central image", c);
                goto done;
            }
            cr[j].vid = f->id;
            cr[j].rx = cx + ix * Lx - px[c];
            cr[j].ry = cy + iy * Ly - py[c];
            cr[j].ang = atan2(cr[j].ry, cr[j].rx);
        }
        qsort(cr, (size_t)cnt, sizeof *cr, corner_cmp);
        m->cn[c] = cnt;
        for (int j = 0; j < cnt; j++) {
            const corner *a = cr + j, *b = cr + (j + 1) % cnt;
            half_edge *h = hes + nhe++;
            h->cell = c;
            h->u = a->vid;
            h->w = b->vid;
            h->dx = b->rx - a->rx;
            h->dy = b->ry - a->ry;
            h->lo = h->u < h->w ? h->u : h->w;
            h->hi = h->u < h->w ? h->w : h->u;
        }
    }
    if (nhe != 6 * n) {
        st = vmr_fail(VMR_ERR_GEOMETRY, "tessellation has %d half-edges (need %d)", nhe, 6 * n);
        goto done;
    }
    /* remember each half-edge's slot (cell * VMR_MS + side) before sorting */
    {
        int i = 0;
        for (int c = 0; c < n; c++)
            for (int j = 0; j < m->cn[c]; j++, i++)
                hes[i].cell = c * VMR_MS + j; /* encode slot */
    }
    qsort(hes, (size_t)nhe, sizeof *hes, he_cmp);
    char *used = calloc((size_t)nhe, 1);
    int *vdeg = calloc((size_t)nv, sizeof *vdeg);
    int ne = 0;
    if (!used || !vdeg) {
        st = vmr_fail(VMR_ERR_NOMEM, "tessellation");
        goto he_done;
    }
    for (int i = 0; i < nhe && !st; i++) {
        if (used[i])
            continue;
        int j = -1;
        for (int k = i + 1; k < nhe && hes[k].lo == hes[i].lo && hes[k].hi == hes[i].hi; k++)
            if (!used[k] && hes[k].u == hes[i].w && hes[k].w == hes[i].u &&
                fabs(hes[k].dx + hes[i].dx) < 1e-8 && fabs(hes[k].dy + hes[i].dy) < 1e-8) {
                j = k;
                break;
            }
        if (j < 0) {
            st = vmr_fail(VMR_ERR_GEOMETRY, "edge %d-%d has no twin", hes[i].u, hes[i].w);
            break;
        }
        used[i] = used[j] = 1;
        int e = ne++;
        m->ea[e] = hes[i].u;
        m->eb[e] = hes[i].w;
        m->ecl[e] = hes[i].cell / VMR_MS;
        m->ecr[e] = hes[j].cell / VMR_MS;
        m->che[hes[i].cell] = 2 * e;
        m->che[hes[j].cell] = 2 * e + 1;
        vmr_box_set_shift(m, e, hes[i].dx, hes[i].dy);
        int ends[2] = {hes[i].u, hes[i].w};
        for (int k = 0; k < 2; k++) {
            int v = ends[k];
            if (vdeg[v] >= 3) {
                st = vmr_fail(VMR_ERR_GEOMETRY, "vertex %d has more than 3 edges", v);
                break;
            }
            m->ve[3 * v + vdeg[v]++] = e;
        }
    }
    if (!st && ne != 3 * n)
        st = vmr_fail(VMR_ERR_GEOMETRY, "tessellation has %d edges (need %d)", ne, 3 * n);
    if (!st)
        st = vmr_mesh_check_links(m);
    if (!st)
        st = vmr_mesh_renumber(m);
    if (!st)
        st = vmr_mesh_order_all(m);
he_done:
    free(used);
    free(vdeg);
done:
    if (st)
        vmr_mesh_release(m);
    free(coords);
    free(tri);
    free(keys);
    free(tri_vid);
    free(cell_cnt);
    free(cell_tris);
    free(hes);
    free(vx);
    free(vy);
    return st;
}
