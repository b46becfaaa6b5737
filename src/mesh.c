/* Vertices, edges and cells: storage, copies and the invariant check. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "core.h"

#define VMR_FIELDS_D(X) X(x, nv) X(y, nv) X(fx, nv) X(fy, nv) X(ex, ne) X(ey, ne) X(el, ne) \
    X(eil, ne) X(A0, nc) X(P0, nc) X(area, nc) X(perim, nc) X(aA, nc) X(aP, nc) \
    X(css, VMR_MS * nc) X(vhs, 3 * nv) X(kss, VMR_CELL_GROUPED(nc))
#define VMR_FIELDS_I(X) X(ea, ne) X(eb, ne) X(esx, ne) X(esy, ne) X(ecl, ne) X(ecr, ne) \
    X(ve, 3 * nv) X(vh, 3 * nv) X(vc, 3 * nv) X(cn, nc) X(che, VMR_MS * nc) X(species, nc) \
    X(cse, VMR_MS * nc) X(vhe, 3 * nv) X(kse, VMR_CELL_GROUPED(nc))

int vmr_mesh_alloc(vmr_mesh *m, int nv, int ne, int nc)
{
    memset(m, 0, sizeof *m);
    m->nv = nv;
    m->ne = ne;
    m->nc = nc;
    int ok = 1;
#define ALLOC(f, n) m->f = calloc((size_t)(n) > 0 ? (size_t)(n) : 1, sizeof *m->f); ok = ok && m->f;
    VMR_FIELDS_D(ALLOC)
    VMR_FIELDS_I(ALLOC)
#undef ALLOC
    if (!ok) {
        vmr_mesh_release(m);
        return vmr_fail(VMR_ERR_NOMEM, "cannot allocate a mesh of %d vertices", nv);
    }
    return VMR_OK;
}

void vmr_mesh_release(vmr_mesh *m)
{
#define FREE(f, n) free(m->f); m->f = NULL;
    VMR_FIELDS_D(FREE)
    VMR_FIELDS_I(FREE)
#undef FREE
}

int vmr_mesh_copy(vmr_mesh *dst, const vmr_mesh *src)
{
    int st = vmr_mesh_alloc(dst, src->nv, src->ne, src->nc);
    if (st)
        return st;
    int nv = src->nv, ne = src->ne, nc = src->nc;
#define CPY(f, n) memcpy(dst->f, src->f, (size_t)(n) * sizeof *dst->f);
    VMR_FIELDS_D(CPY)
    VMR_FIELDS_I(CPY)
#undef CPY
    dst->Lx = src->Lx;
    dst->Ly = src->Ly;
    dst->off = src->off;
    return VMR_OK;
}

void vmr_mesh_set_targets(vmr_mesh *m, const vmr_params *p)
{
    for (int c = 0; c < m->nc; c++) {
        m->A0[c] = p->A0[m->species[c] % p->n_species];
        m->P0[c] = p->p0 * sqrt(m->A0[c]);
    }
}

static inline double he_sign(int h) { return (h & 1) ? -1.0 : 1.0; }

/* The decoded copies of cell c's side list: the padded one of the public
 * geometry view, and the compact one that the geometry loop reads. */
void vmr_mesh_cell_sides(vmr_mesh *m, int c)
{
    for (int k = 0; k < m->cn[c]; k++) {
        int h = m->che[c * VMR_MS + k];
        m->cse[c * VMR_MS + k] = h >> 1;
        m->css[c * VMR_MS + k] = he_sign(h);
        if (k < VMR_CELL_SLOTS) {
            m->kse[vmr_cell_slot(c, k)] = h >> 1;
            m->kss[vmr_cell_slot(c, k)] = he_sign(h);
        }
    }
    /* the empty compact slots: edge 0, sign 0 (the 4-lane cell loop loads them, src/geometry.c) */
    for (int k = m->cn[c]; k < VMR_CELL_SLOTS; k++) {
        m->kse[vmr_cell_slot(c, k)] = 0;
        m->kss[vmr_cell_slot(c, k)] = 0.0;
    }
}

/* Order the outgoing half-edges of v counter-clockwise: the cell to the left
 * of vh[k] is the sector up to vh[k+1], whose reverse enters v in that cell. */
int vmr_mesh_order_vertex(vmr_mesh *m, int v)
{
    int e0 = m->ve[3 * v];
    int h = m->ea[e0] == v ? 2 * e0 : 2 * e0 + 1;
    for (int k = 0; k < 3; k++) {
        int c = (h & 1) ? m->ecr[h >> 1] : m->ecl[h >> 1];
        m->vh[3 * v + k] = h;
        m->vhe[3 * v + k] = h >> 1;
        m->vhs[3 * v + k] = he_sign(h);
        m->vc[3 * v + k] = c;
        const int *l = m->che + c * VMR_MS;
        int n = m->cn[c], found = -1;
        for (int j = 0; j < n; j++)
            if (l[j] == h) {
                found = l[(j + n - 1) % n]; /* the side entering v */
                break;
            }
        if (found < 0 || vmr_he_end(m, found) != v)
            return vmr_fail(VMR_ERR_TOPOLOGY, "vertex %d: cell %d does not list its edge %d", v, c, h >> 1);
        h = found ^ 1;
    }
    if (h != m->vh[3 * v])
        return vmr_fail(VMR_ERR_TOPOLOGY, "vertex %d: its cells do not close around it", v);
    return VMR_OK;
}

/* Renumber vertices and edges in the order the cells first reach them, so
 * that data of neighbouring cells sit close in memory (the cells themselves
 * come in a space-filling-curve order from the tessellation). */
int vmr_mesh_renumber(vmr_mesh *m) { return vmr_mesh_renumber_map(m, NULL); }

int vmr_mesh_renumber_map(vmr_mesh *m, int *vmap)
{
    int nv = m->nv, ne = m->ne;
    int *vn = malloc((size_t)nv * sizeof *vn), *en = malloc((size_t)ne * sizeof *en);
    vmr_mesh t;
    int st = vmr_mesh_alloc(&t, nv, ne, m->nc);
    if (!vn || !en || st) {
        free(vn);
        free(en);
        if (!st)
            vmr_mesh_release(&t);
        return vmr_fail(VMR_ERR_NOMEM, "renumbering the mesh");
    }
    for (int v = 0; v < nv; v++)
        vn[v] = -1;
    for (int e = 0; e < ne; e++)
        en[e] = -1;
    int kv = 0, ke = 0;
    for (int c = 0; c < m->nc; c++)
        for (int k = 0; k < m->cn[c]; k++) {
            int h = m->che[c * VMR_MS + k], e = h >> 1, v = vmr_he_start(m, h);
            if (vn[v] < 0)
                vn[v] = kv++;
            if (en[e] < 0)
                en[e] = ke++;
        }
    if (kv != nv || ke != ne) {
        free(vn);
        free(en);
        vmr_mesh_release(&t);
        return vmr_fail(VMR_ERR_TOPOLOGY, "renumbering: cells reach %d of %d vertices, %d of %d edges", kv, nv,
                        ke, ne);
    }
    for (int v = 0; v < nv; v++) {
        t.x[vn[v]] = m->x[v];
        t.y[vn[v]] = m->y[v];
        for (int k = 0; k < 3; k++)
            t.ve[3 * vn[v] + k] = en[m->ve[3 * v + k]];
    }
    for (int e = 0; e < ne; e++) {
        int f = en[e];
        t.ea[f] = vn[m->ea[e]];
        t.eb[f] = vn[m->eb[e]];
        t.esx[f] = m->esx[e];
        t.esy[f] = m->esy[e];
        t.ecl[f] = m->ecl[e];
        t.ecr[f] = m->ecr[e];
    }
    for (int c = 0; c < m->nc; c++) {
        t.cn[c] = m->cn[c];
        t.species[c] = m->species[c];
        t.A0[c] = m->A0[c];
        t.P0[c] = m->P0[c];
        for (int k = 0; k < m->cn[c]; k++) {
            int h = m->che[c * VMR_MS + k];
            t.che[c * VMR_MS + k] = 2 * en[h >> 1] + (h & 1);
        }
    }
    t.Lx = m->Lx;
    t.Ly = m->Ly;
    t.off = m->off;
    /* the positions go back into m's own arrays, so that pointers to them
     * stay valid (vmr_sim_x, vmr_sim_y: the Python extension's zero-copy
     * views; dynamics.renumber_every renumbers a running simulation); the
     * other arrays, which no public view exposes, are swapped, not copied */
    memcpy(m->x, t.x, (size_t)nv * sizeof *m->x);
    memcpy(m->y, t.y, (size_t)nv * sizeof *m->y);
    double *tx = t.x, *ty = t.y;
    t.x = m->x;
    t.y = m->y;
    m->x = tx;
    m->y = ty;
    vmr_mesh_release(m);
    *m = t;
    if (vmap)
        memcpy(vmap, vn, (size_t)nv * sizeof *vmap);
    free(vn);
    free(en);
    return VMR_OK;
}

/* Every vertex record and decoded side list, after the topology was built,
 * loaded or renumbered. */
int vmr_mesh_order_all(vmr_mesh *m)
{
    for (int c = 0; c < m->nc; c++)
        vmr_mesh_cell_sides(m, c);
    for (int v = 0; v < m->nv; v++) {
        int st = vmr_mesh_order_vertex(m, v);
        if (st)
            return st;
    }
    return VMR_OK;
}

/* Everything but the vertex records: safe on arbitrary (corrupt) input. */
int vmr_mesh_check_links(const vmr_mesh *m)
{
    if (m->nv != 2 * m->nc || m->ne != 3 * m->nc)
        return vmr_fail(VMR_ERR_TOPOLOGY, "counts V=%d E=%d for N=%d cells (need V=2N, E=3N)",
                        m->nv, m->ne, m->nc);
    /* index ranges first, so that a corrupt file cannot make us read out of bounds */
    for (int e = 0; e < m->ne; e++)
        if (m->ea[e] < 0 || m->ea[e] >= m->nv || m->eb[e] < 0 || m->eb[e] >= m->nv ||
            m->ecl[e] < 0 || m->ecl[e] >= m->nc || m->ecr[e] < 0 || m->ecr[e] >= m->nc)
            return vmr_fail(VMR_ERR_TOPOLOGY, "edge %d refers to a vertex or cell out of range", e);
    for (int c = 0; c < m->nc; c++) {
        if (m->cn[c] < 3 || m->cn[c] > VMR_MS)
            return vmr_fail(VMR_ERR_TOPOLOGY, "cell %d has %d sides", c, m->cn[c]);
        for (int k = 0; k < m->cn[c]; k++)
            if (m->che[c * VMR_MS + k] < 0 || m->che[c * VMR_MS + k] >= 2 * m->ne)
                return vmr_fail(VMR_ERR_TOPOLOGY, "cell %d lists an edge out of range", c);
    }
    for (int v = 0; v < m->nv; v++) {
        const int *ve = m->ve + 3 * v;
        for (int k = 0; k < 3; k++) {
            int e = ve[k];
            if (e < 0 || e >= m->ne || (m->ea[e] != v && m->eb[e] != v))
                return vmr_fail(VMR_ERR_TOPOLOGY, "vertex %d lists edge %d that does not touch it", v, e);
        }
        if (ve[0] == ve[1] || ve[1] == ve[2] || ve[0] == ve[2])
            return vmr_fail(VMR_ERR_TOPOLOGY, "vertex %d has fewer than 3 distinct edges", v);
        if (!isfinite(m->x[v]) || !isfinite(m->y[v]))
            return vmr_fail(VMR_ERR_NUMERIC, "vertex %d has a non-finite position", v);
    }
    int *seen = calloc((size_t)2 * m->ne, sizeof *seen);
    int *vcount = calloc((size_t)m->nv, sizeof *vcount);
    int st = VMR_OK;
    if (!seen || !vcount) {
        st = vmr_fail(VMR_ERR_NOMEM, "topology check");
        goto done;
    }
    for (int e = 0; e < m->ne; e++) {
        if (m->ea[e] == m->eb[e]) {
            st = vmr_fail(VMR_ERR_TOPOLOGY, "edge %d joins vertex %d to itself", e, m->ea[e]);
            goto done;
        }
        if (m->ecl[e] == m->ecr[e]) {
            st = vmr_fail(VMR_ERR_TOPOLOGY, "edge %d has cell %d on both sides", e, m->ecl[e]);
            goto done;
        }
    }
    for (int c = 0; c < m->nc; c++) {
        int n = m->cn[c];
        if (n < 3 || n > VMR_MS) {
            st = vmr_fail(VMR_ERR_TOPOLOGY, "cell %d has %d sides", c, n);
            goto done;
        }
        for (int k = 0; k < n; k++) {
            int h = m->che[c * VMR_MS + k], hn = m->che[c * VMR_MS + (k + 1) % n];
            int e = h >> 1;
            if (e < 0 || e >= m->ne) {
                st = vmr_fail(VMR_ERR_TOPOLOGY, "cell %d lists an invalid edge %d", c, e);
                goto done;
            }
            if (vmr_he_end(m, h) != vmr_he_start(m, hn)) {
                st = vmr_fail(VMR_ERR_TOPOLOGY, "cell %d: side %d does not end where side %d starts", c, k,
                              (k + 1) % n);
                goto done;
            }
            int owner = (h & 1) ? m->ecr[e] : m->ecl[e];
            if (owner != c) {
                st = vmr_fail(VMR_ERR_TOPOLOGY, "edge %d seen from cell %d but lists cell %d on that side",
                              e, c, owner);
                goto done;
            }
            seen[h]++;
            vcount[vmr_he_start(m, h)]++;
        }
    }
    for (int h = 0; h < 2 * m->ne; h++)
        if (seen[h] != 1) {
            st = vmr_fail(VMR_ERR_TOPOLOGY, "edge %d is traversed %d times in direction %d", h >> 1,
                          seen[h], h & 1);
            goto done;
        }
    for (int v = 0; v < m->nv; v++)
        if (vcount[v] != 3) {
            st = vmr_fail(VMR_ERR_TOPOLOGY, "vertex %d belongs to %d cells (need 3)", v, vcount[v]);
            goto done;
        }
done:
    free(seen);
    free(vcount);
    return st;
}

int vmr_mesh_check(const vmr_mesh *m)
{
    int st = vmr_mesh_check_links(m);
    if (st)
        return st;
    /* the counter-clockwise vertex records used by the force loop */
    for (int v = 0; v < m->nv; v++)
        for (int k = 0; k < 3; k++) {
            int h = m->vh[3 * v + k], hn = m->vh[3 * v + (k + 1) % 3];
            int c = m->vc[3 * v + k];
            if (h < 0 || h >= 2 * m->ne || hn < 0 || hn >= 2 * m->ne || c < 0 || c >= m->nc ||
                vmr_he_start(m, h) != v || ((h & 1) ? m->ecr[h >> 1] : m->ecl[h >> 1]) != c ||
                ((hn & 1) ? m->ecl[hn >> 1] : m->ecr[hn >> 1]) != c) {
                return vmr_fail(VMR_ERR_TOPOLOGY, "vertex %d: ordered record %d is inconsistent", v, k);
            }
            if (m->vhe[3 * v + k] != h >> 1 || m->vhs[3 * v + k] != he_sign(h))
                return vmr_fail(VMR_ERR_TOPOLOGY, "vertex %d: decoded record %d is stale", v, k);
        }
    for (int c = 0; c < m->nc; c++)
        for (int k = 0; k < m->cn[c]; k++) {
            int h = m->che[c * VMR_MS + k];
            if (m->cse[c * VMR_MS + k] != h >> 1 || m->css[c * VMR_MS + k] != he_sign(h))
                return vmr_fail(VMR_ERR_TOPOLOGY, "cell %d: decoded side %d is stale", c, k);
            if (k < VMR_CELL_SLOTS &&
                (m->kse[vmr_cell_slot(c, k)] != h >> 1 || m->kss[vmr_cell_slot(c, k)] != he_sign(h)))
                return vmr_fail(VMR_ERR_TOPOLOGY, "cell %d: compact side %d is stale", c, k);
        }
    for (int c = 0; c < m->nc; c++)
        for (int k = m->cn[c]; k < VMR_CELL_SLOTS; k++)
            if (m->kse[vmr_cell_slot(c, k)] != 0 || m->kss[vmr_cell_slot(c, k)] != 0.0)
                return vmr_fail(VMR_ERR_TOPOLOGY, "cell %d: empty compact slot %d is not cleared", c, k);
    return VMR_OK;
}
