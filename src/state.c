/* Saved states: a self-describing binary file of named, typed records.
 *
 * Layout (little-endian):
 *   0  char[8]  magic "VMRSTATE"
 *   8  u32      format version (1)
 *  12  u32      number of records
 *  16  u64      total file size in bytes, checksum included
 *  24  records: char name[16], u32 type (1 f64, 2 i32, 3 i64, 4 bytes), u32 0,
 *               u64 count, count values
 *  end u32      CRC-32 (zlib) of every byte before it
 * A reader refuses a wrong magic, an unknown version, a size that does not
 * match (truncation), a checksum mismatch, and then any topology the
 * invariant check rejects: a corrupt file never becomes a simulation.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>
#include "param_table.h"
#include "buf.h"
#include "core.h"

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "vmrheo state files are little-endian; add byte swapping for this platform"
#endif

#define VMR_STATE_MAGIC "VMRSTATE"
#define VMR_STATE_VERSION 1u
#define VMR_HDR 24
enum { T_F64 = 1, T_I32 = 2, T_I64 = 3, T_BYTES = 4 };

typedef struct {
    vmr_buf b; /* the file being built; errors are sticky (src/buf.h) */
    uint32_t nrec;
} wbuf;

static void wput(wbuf *w, const void *p, size_t n) { vmr_buf_append(&w->b, p, n); }

static void wrec(wbuf *w, const char *name, uint32_t type, uint64_t count, const void *data)
{
    char nm[16] = {0};
    strncpy(nm, name, 15);
    uint32_t z = 0;
    wput(w, nm, 16);
    wput(w, &type, 4);
    wput(w, &z, 4);
    wput(w, &count, 8);
    size_t sz = type == T_I32 ? 4 : type == T_BYTES ? 1 : 8;
    wput(w, data, (size_t)count * sz);
    w->nrec++;
}

/* The parameters' records come from the parameter table (vmrheo/params.h,
 * src/param_table.c: each descriptor names its record), in three groups so
 * that the bytes stay those of the files written before the table: the
 * scalar parameters (and the number of entries of a list), then the clock
 * below, then the parameter arrays (A0_species, force_param), the active
 * terms, and the names (integrator; forces only when chosen). */
enum { REC_SCALAR = 1, REC_ARRAY = 2, REC_NAMES = 3 };

static int rec_group(const vmr_param *d)
{
    if (!d->record)
        return 0;
    if (d->type == VMR_PARAM_NAMES)
        return REC_NAMES;
    if (d->type == VMR_PARAM_LIST || d->record_count > 1)
        return REC_ARRAY;
    return REC_SCALAR;
}

static uint32_t rec_type(const vmr_param *d)
{
    switch (d->type) {
    case VMR_PARAM_INT:
    case VMR_PARAM_CHOICE: return T_I32;
    case VMR_PARAM_LONG:
    case VMR_PARAM_UINT64: return T_I64;
    case VMR_PARAM_NAMES: return T_BYTES;
    default: return T_F64;
    }
}

static void write_params(wbuf *w, const vmr_params *p, int group)
{
    int n;
    const vmr_param *t = vmr_params_table(&n);
    for (int i = 0; i < n; i++) {
        const vmr_param *d = t + i;
        const char *base = (const char *)p;
        if (group == REC_SCALAR && d->type == VMR_PARAM_LIST && d->count_record)
            wrec(w, d->count_record, T_I32, 1, base + d->count_offset);
        if (rec_group(d) != group)
            continue;
        if (group == REC_NAMES) {
            const char *text = base + d->offset;
            size_t len = strnlen(text, d->size - 1);
            if ((d->flags & VMR_PARAM_REC_SPARSE) && strcmp(text, d->def_text ? d->def_text : "") == 0)
                continue;
            wrec(w, d->record, T_BYTES, (uint64_t)len, text);
        } else {
            /* dynamics.noise: written only when not lo, so that a state of
             * noise version 1 keeps the bytes of the files from before */
            if ((d->flags & VMR_PARAM_REC_LEGACY_LO) && d->type == VMR_PARAM_INT &&
                *(const int *)(const void *)(base + d->offset) == (int)d->lo)
                continue;
            if ((d->flags & VMR_PARAM_REC_SPARSE) && d->type != VMR_PARAM_LIST && d->record_count <= 1) {
                /* written only when its bytes are not the default's (the [active] keys) */
                vmr_params def;
                memset(&def, 0, sizeof def);
                vmr_param_set_default(d, &def);
                size_t sz = rec_type(d) == T_I32 ? 4 : 8;
                if (memcmp(base + d->offset, (const char *)&def + d->offset, sz) == 0)
                    continue;
            }
            wrec(w, d->record, rec_type(d), d->record_count > 1 ? (uint64_t)d->record_count : 1, base + d->offset);
        }
    }
}

/* Scalars of the simulation's clock and box. */
typedef struct {
    const char *name;
    uint32_t type;
    size_t offset;
    int optional; /* added later within version 1: absent means the default */
} scalar_desc;

#define SD(n, t, f) {n, t, offsetof(struct vmr_sim, f), 0}
#define SD_OPT(n, t, f) {n, t, offsetof(struct vmr_sim, f), 1}
static const scalar_desc scalars[] = {
    SD("step", T_I64, step), SD("time", T_F64, time), SD("strain", T_F64, strain), SD("gdot", T_F64, gdot),
    SD("t1_count", T_I64, t1_count), SD("Lx", T_F64, m.Lx), SD("Ly", T_F64, m.Ly),
    SD("offset", T_F64, m.off), SD_OPT("noise_stream", T_I32, noise_stream),
    SD_OPT("t1_refused", T_I64, t1_refused),
};
#define NSCALARS (sizeof scalars / sizeof scalars[0])

/* A state with a non-finite number cannot be read back (the reader refuses
 * it): no writer may put one under any name (docs/reliability.md
 * "Numerical blow-up"). O(vertices), negligible against the write. */
static int state_finite(const vmr_sim *s)
{
    const vmr_mesh *m = &s->m;
    if (!(isfinite(s->time) && isfinite(s->strain) && isfinite(s->gdot) && isfinite(m->Lx) && isfinite(m->Ly) &&
          isfinite(m->off)))
        return vmr_fail(VMR_ERR_BLOWUP, "refusing to write a non-finite state (step %ld: time %g, strain %g, "
                        "shear rate %g, box %g x %g, offset %g)", s->step, s->time, s->strain, s->gdot, m->Lx,
                        m->Ly, m->off);
    for (int v = 0; v < m->nv; v++)
        if (!(isfinite(m->x[v]) && isfinite(m->y[v])))
            return vmr_fail(VMR_ERR_BLOWUP, "refusing to write a non-finite state (step %ld: vertex %d at "
                            "(%g, %g))", s->step, v, m->x[v], m->y[v]);
    for (int c = 0; s->act.theta && c < m->nc; c++)
        if (!isfinite(s->act.theta[c]))
            return vmr_fail(VMR_ERR_BLOWUP, "refusing to write a non-finite state (step %ld: polarity of cell %d "
                            "is %g)", s->step, c, s->act.theta[c]);
    for (int v = 0; s->act.ex && v < 2 * m->nv; v++)
        if (!isfinite(s->act.ex[v]))
            return vmr_fail(VMR_ERR_BLOWUP, "refusing to write a non-finite state (step %ld: active force of "
                            "vertex %d is %g)", s->step, v % m->nv, s->act.ex[v]);
    return VMR_OK;
}

static int serialize(const vmr_sim *s, const char *meta, unsigned char **out, size_t *outlen)
{
    int fst = state_finite(s);
    if (fst)
        return fst;
    wbuf w = {0};
    unsigned char hdr[VMR_HDR] = {0};
    wput(&w, hdr, VMR_HDR);
    write_params(&w, &s->p, REC_SCALAR);
    for (size_t i = 0; i < NSCALARS; i++)
        wrec(&w, scalars[i].name, scalars[i].type, 1, (const char *)s + scalars[i].offset);
    write_params(&w, &s->p, REC_ARRAY);
    char terms[VMR_MAX_FORCE_TERMS * (VMR_FORCE_NAME_MAX + 1) + 1];
    vmr_sim_force_terms(s, terms, sizeof terms);
    wrec(&w, "terms", T_BYTES, (uint64_t)strlen(terms), terms);
    write_params(&w, &s->p, REC_NAMES);
    const vmr_mesh *m = &s->m;
    int nv = m->nv, ne = m->ne, nc = m->nc;
    wrec(&w, "counts", T_I32, 1, &nv);
    wrec(&w, "counts_e", T_I32, 1, &ne);
    wrec(&w, "counts_c", T_I32, 1, &nc);
    wrec(&w, "x", T_F64, (uint64_t)nv, m->x);
    wrec(&w, "y", T_F64, (uint64_t)nv, m->y);
    wrec(&w, "ea", T_I32, (uint64_t)ne, m->ea);
    wrec(&w, "eb", T_I32, (uint64_t)ne, m->eb);
    wrec(&w, "esx", T_I32, (uint64_t)ne, m->esx);
    wrec(&w, "esy", T_I32, (uint64_t)ne, m->esy);
    wrec(&w, "ecl", T_I32, (uint64_t)ne, m->ecl);
    wrec(&w, "ecr", T_I32, (uint64_t)ne, m->ecr);
    wrec(&w, "ve", T_I32, (uint64_t)nv * 3, m->ve);
    wrec(&w, "cn", T_I32, (uint64_t)nc, m->cn);
    wrec(&w, "che", T_I32, (uint64_t)nc * VMR_MS, m->che);
    wrec(&w, "species", T_I32, (uint64_t)nc, m->species);
    /* the active state (active.model; absent in a passive state) */
    if (s->act.model == VMR_ACTIVE_ABP)
        wrec(&w, "polarity", T_F64, (uint64_t)nc, s->act.theta);
    else if (s->act.model == VMR_ACTIVE_AOUP)
        wrec(&w, "active_eta", T_F64, 2 * (uint64_t)nv, s->act.ex);
    /* how the last minimisation ended (prepare); absent: not recorded */
    if (s->prep_status)
        wrec(&w, "prep_status", T_I32, 1, &s->prep_status);
    if (meta)
        wrec(&w, "meta", T_BYTES, (uint64_t)strlen(meta), meta);
    uint32_t crc_placeholder = 0;
    wput(&w, &crc_placeholder, 4);
    if (w.b.failed) {
        vmr_buf_free(&w.b);
        return vmr_fail(VMR_ERR_NOMEM, "serialising a state");
    }
    memcpy(w.b.data, VMR_STATE_MAGIC, 8);
    uint32_t ver = VMR_STATE_VERSION;
    memcpy(w.b.data + 8, &ver, 4);
    memcpy(w.b.data + 12, &w.nrec, 4);
    uint64_t total = w.b.len;
    memcpy(w.b.data + 16, &total, 8);
    uint32_t crc = (uint32_t)crc32(0L, w.b.data, (uInt)(w.b.len - 4));
    memcpy(w.b.data + w.b.len - 4, &crc, 4);
    *out = w.b.data;
    *outlen = w.b.len;
    return VMR_OK;
}

int vmr_sim_serialize(const vmr_sim *s, unsigned char **out, size_t *outlen)
{
    return serialize(s, NULL, out, outlen);
}

typedef struct {
    char name[17];
    uint32_t type;
    uint64_t count;
    const unsigned char *data;
} rec;

static const rec *find(const rec *r, uint32_t n, const char *name)
{
    for (uint32_t i = 0; i < n; i++)
        if (strcmp(r[i].name, name) == 0)
            return r + i;
    return NULL;
}

static int check(const rec *r, uint32_t n, const char *name, uint32_t type, uint64_t count)
{
    const rec *x = find(r, n, name);
    if (!x)
        return vmr_fail(VMR_ERR_FORMAT, "state file lacks the record '%s'", name);
    if (x->type != type || x->count != count)
        return vmr_fail(VMR_ERR_FORMAT, "state record '%s' has type %u and %llu values (expected %u and %llu)",
                        name, x->type, (unsigned long long)x->count, type, (unsigned long long)count);
    return VMR_OK;
}

static int get(const rec *r, uint32_t n, const char *name, uint32_t type, uint64_t count, void *dst)
{
    int st = check(r, n, name, type, count);
    if (st)
        return st;
    memcpy(dst, find(r, n, name)->data, (size_t)count * (type == T_I32 ? 4 : 8));
    return VMR_OK;
}

/* The parameters' records (write_params): a record marked optional may be
 * absent (an older file: the default). */
static int read_params(const rec *r, uint32_t n, vmr_params *p)
{
    int nt;
    const vmr_param *t = vmr_params_table(&nt);
    for (int i = 0; i < nt; i++) {
        const vmr_param *d = t + i;
        char *base = (char *)p;
        int st = VMR_OK;
        if (d->type == VMR_PARAM_LIST && d->count_record)
            st = get(r, n, d->count_record, T_I32, 1, base + d->count_offset);
        if (st)
            return st;
        if (!d->record)
            continue;
        const rec *x = find(r, n, d->record);
        if (!x && (d->flags & VMR_PARAM_REC_LEGACY_LO) && d->type == VMR_PARAM_INT) {
            *(int *)(void *)(base + d->offset) = (int)d->lo; /* a file from before the record */
            continue;
        }
        if (!x && (d->flags & VMR_PARAM_REC_OPTIONAL)) {
            if (d->type != VMR_PARAM_LIST)
                vmr_param_set_default(d, p);
            continue;
        }
        if (d->type == VMR_PARAM_NAMES) {
            if (!x)
                return vmr_fail(VMR_ERR_FORMAT, "state file lacks the record '%s'", d->record);
            if (x->type != T_BYTES || x->count >= d->size)
                return vmr_fail(VMR_ERR_FORMAT, "state record '%s' has type %u and %llu values (expected at most "
                                "%zu characters)", d->record, x->type, (unsigned long long)x->count, d->size - 1);
            memset(base + d->offset, 0, d->size);
            memcpy(base + d->offset, x->data, (size_t)x->count);
            continue;
        }
        st = get(r, n, d->record, rec_type(d), d->record_count > 1 ? (uint64_t)d->record_count : 1,
                 base + d->offset);
        if (st)
            return st;
    }
    return VMR_OK;
}

/* A check failed on a loaded state: the file is at fault, so the check's
 * detail is kept under a format error ("state file holds WHAT: detail"). */
static int bad_content(const char *what)
{
    char d[900];
    snprintf(d, sizeof d, "%s", vmr_error_detail());
    return vmr_fail(VMR_ERR_FORMAT, "state file holds %s: %s", what, d);
}

static int deserialize(const unsigned char *buf, size_t len, vmr_sim **out, char **meta)
{
    *out = NULL;
    if (meta)
        *meta = NULL;
    if (len < VMR_HDR + 4)
        return vmr_fail(VMR_ERR_TRUNCATED, "state file truncated at byte %zu (header needs %d)", len,
                        VMR_HDR + 4);
    if (memcmp(buf, VMR_STATE_MAGIC, 8) != 0)
        return vmr_fail(VMR_ERR_FORMAT, "not a vmrheo state file (bad magic)");
    uint32_t ver, nrec;
    uint64_t total;
    memcpy(&ver, buf + 8, 4);
    memcpy(&nrec, buf + 12, 4);
    memcpy(&total, buf + 16, 8);
    if (ver != VMR_STATE_VERSION)
        return vmr_fail(VMR_ERR_VERSION, "state file format version %u is not supported (this is %u)", ver,
                        VMR_STATE_VERSION);
    if (total > len)
        return vmr_fail(VMR_ERR_TRUNCATED, "state file truncated at byte %zu of %llu", len,
                        (unsigned long long)total);
    if (total < len)
        return vmr_fail(VMR_ERR_FORMAT, "state file has %zu bytes but declares %llu", len,
                        (unsigned long long)total);
    uint32_t crc_file, crc = (uint32_t)crc32(0L, buf, (uInt)(len - 4));
    memcpy(&crc_file, buf + len - 4, 4);
    if (crc != crc_file)
        return vmr_fail(VMR_ERR_CHECKSUM, "state file checksum mismatch (stored %08x, computed %08x)",
                        crc_file, crc);
    if (nrec > 10000)
        return vmr_fail(VMR_ERR_FORMAT, "state file declares %u records", nrec);
    rec *r = calloc(nrec ? nrec : 1, sizeof *r);
    if (!r)
        return vmr_fail(VMR_ERR_NOMEM, "state records");
    size_t pos = VMR_HDR, end = len - 4;
    int st = VMR_OK;
    for (uint32_t i = 0; i < nrec; i++) {
        if (end - pos < 32) {
            st = vmr_fail(VMR_ERR_FORMAT, "state record %u header overruns the file at byte %zu", i, pos);
            break;
        }
        memcpy(r[i].name, buf + pos, 16);
        r[i].name[16] = 0;
        memcpy(&r[i].type, buf + pos + 16, 4);
        memcpy(&r[i].count, buf + pos + 24, 8);
        pos += 32;
        size_t sz = r[i].type == T_I32 ? 4 : (r[i].type == T_F64 || r[i].type == T_I64) ? 8
                                           : r[i].type == T_BYTES ? 1 : 0;
        if (sz == 0) {
            st = vmr_fail(VMR_ERR_FORMAT, "state record '%s' has unknown type %u", r[i].name, r[i].type);
            break;
        }
        if (r[i].count > (end - pos) / sz) {
            st = vmr_fail(VMR_ERR_FORMAT, "state record '%s' overruns the file", r[i].name);
            break;
        }
        r[i].data = buf + pos;
        pos += (size_t)r[i].count * sz;
    }
    vmr_sim *s = NULL;
    if (st)
        goto fail;
    s = calloc(1, sizeof *s);
    if (!s) {
        st = vmr_fail(VMR_ERR_NOMEM, "simulation");
        goto fail;
    }
    s->noise_stream = VMR_STREAM_NOISE;
    s->act.cache_step = -1;
    st = read_params(r, nrec, &s->p);
    for (size_t i = 0; i < NSCALARS && !st; i++) {
        if (scalars[i].optional && !find(r, nrec, scalars[i].name))
            continue;
        st = get(r, nrec, scalars[i].name, scalars[i].type, 1, (char *)s + scalars[i].offset);
    }
    int nv = 0, ne = 0, nc = 0;
    if (!st)
        st = get(r, nrec, "counts", T_I32, 1, &nv);
    if (!st)
        st = get(r, nrec, "counts_e", T_I32, 1, &ne);
    if (!st)
        st = get(r, nrec, "counts_c", T_I32, 1, &nc);
    if (st)
        goto fail;
    if (nc < 4 || nc != s->p.N || nv != 2 * nc || ne != 3 * nc) {
        st = vmr_fail(VMR_ERR_FORMAT, "state file has inconsistent counts (N=%d, V=%d, E=%d, C=%d)", s->p.N,
                      nv, ne, nc);
        goto fail;
    }
    if (find(r, nrec, "prep_status") && (st = get(r, nrec, "prep_status", T_I32, 1, &s->prep_status)) == 0 &&
        (s->prep_status < 0 || s->prep_status > 2))
        st = vmr_fail(VMR_ERR_FORMAT, "state file: invalid prep_status %d", s->prep_status);
    if (st)
        goto fail;
    st = vmr_params_check(&s->p);
    if (st) {
        st = bad_content("invalid parameters");
        goto fail;
    }
    /* the active force terms, by name; a state from before the record has
     * the default list of its parameters (area_perimeter) */
    const rec *tr = find(r, nrec, "terms");
    if (tr) {
        char names[VMR_MAX_FORCE_TERMS * (VMR_FORCE_NAME_MAX + 1) + 1];
        if (tr->type != T_BYTES || tr->count >= sizeof names) {
            st = vmr_fail(VMR_ERR_FORMAT, "state record 'terms' has type %u and %llu values (expected a list of "
                          "force term names)", tr->type, (unsigned long long)tr->count);
            goto fail;
        }
        memcpy(names, tr->data, (size_t)tr->count);
        names[tr->count] = '\0';
        st = vmr_force_set_terms(s, names); /* the list in force, whether chosen or not */
        if (st) {
            st = bad_content("force terms this library does not have");
            goto fail;
        }
    } else if (s->p.forces[0]) {
        st = vmr_force_set_terms(s, s->p.forces);
        if (st) {
            st = bad_content("force terms this library does not have");
            goto fail;
        }
    } else {
        vmr_force_default_terms(s);
    }
    if (!(isfinite(s->m.Lx) && s->m.Lx > 0 && isfinite(s->m.Ly) && s->m.Ly > 0 && isfinite(s->m.off))) {
        st = vmr_fail(VMR_ERR_FORMAT, "state file has an invalid box");
        goto fail;
    }
    /* the next step moves the shear offset by gdot Ly dt and converts the
     * number of box lengths moved to int (src/box.c): a rate of any size
     * passes vmr_params_check, so bound it here as the wrap of a vertex is
     * bounded, at 1e9 box lengths per step (fuzz finding, docs/reliability.md) */
    if (!(isfinite(s->time) && isfinite(s->strain) && isfinite(s->gdot) &&
          fabs(s->gdot) * s->p.dt * s->m.Ly <= VMR_BOX_MAX_IMAGES * s->m.Lx)) {
        st = vmr_fail(VMR_ERR_FORMAT, "state file: invalid clock (time %g, strain %g, shear rate %g)", s->time,
                      s->strain, s->gdot);
        goto fail;
    }
    /* every mesh record present with its size before the mesh is allocated:
     * the counts alone (up to 5e7 cells) would make a file of a few hundred
     * bytes allocate gigabytes */
    if (!st) st = check(r, nrec, "x", T_F64, (uint64_t)nv);
    if (!st) st = check(r, nrec, "y", T_F64, (uint64_t)nv);
    if (!st) st = check(r, nrec, "ea", T_I32, (uint64_t)ne);
    if (!st) st = check(r, nrec, "eb", T_I32, (uint64_t)ne);
    if (!st) st = check(r, nrec, "esx", T_I32, (uint64_t)ne);
    if (!st) st = check(r, nrec, "esy", T_I32, (uint64_t)ne);
    if (!st) st = check(r, nrec, "ecl", T_I32, (uint64_t)ne);
    if (!st) st = check(r, nrec, "ecr", T_I32, (uint64_t)ne);
    if (!st) st = check(r, nrec, "ve", T_I32, (uint64_t)nv * 3);
    if (!st) st = check(r, nrec, "cn", T_I32, (uint64_t)nc);
    if (!st) st = check(r, nrec, "che", T_I32, (uint64_t)nc * VMR_MS);
    if (!st) st = check(r, nrec, "species", T_I32, (uint64_t)nc);
    if (st)
        goto fail;
    double Lx = s->m.Lx, Ly = s->m.Ly, off = s->m.off;
    st = vmr_mesh_alloc(&s->m, nv, ne, nc);
    if (st)
        goto fail;
    s->m.Lx = Lx;
    s->m.Ly = Ly;
    s->m.off = off;
    vmr_mesh *m = &s->m;
    if (!st) st = get(r, nrec, "x", T_F64, (uint64_t)nv, m->x);
    if (!st) st = get(r, nrec, "y", T_F64, (uint64_t)nv, m->y);
    if (!st) st = get(r, nrec, "ea", T_I32, (uint64_t)ne, m->ea);
    if (!st) st = get(r, nrec, "eb", T_I32, (uint64_t)ne, m->eb);
    if (!st) st = get(r, nrec, "esx", T_I32, (uint64_t)ne, m->esx);
    if (!st) st = get(r, nrec, "esy", T_I32, (uint64_t)ne, m->esy);
    if (!st) st = get(r, nrec, "ecl", T_I32, (uint64_t)ne, m->ecl);
    if (!st) st = get(r, nrec, "ecr", T_I32, (uint64_t)ne, m->ecr);
    if (!st) st = get(r, nrec, "ve", T_I32, (uint64_t)nv * 3, m->ve);
    if (!st) st = get(r, nrec, "cn", T_I32, (uint64_t)nc, m->cn);
    if (!st) st = get(r, nrec, "che", T_I32, (uint64_t)nc * VMR_MS, m->che);
    if (!st) st = get(r, nrec, "species", T_I32, (uint64_t)nc, m->species);
    if (st)
        goto fail;
    for (int c = 0; c < nc; c++)
        if (m->species[c] < 0 || m->species[c] >= s->p.n_species) {
            st = vmr_fail(VMR_ERR_FORMAT, "state file: cell %d has species %d", c, m->species[c]);
            goto fail;
        }
    st = vmr_mesh_check_links(m);
    if (!st)
        st = vmr_mesh_order_all(m);
    if (!st)
        st = vmr_mesh_check(m);
    if (st) {
        st = bad_content("an invalid tissue");
        goto fail;
    }
    vmr_mesh_set_targets(m, &s->p);
    if (s->noise_stream == VMR_STREAM_INIT) {
        st = vmr_fail(VMR_ERR_FORMAT, "state file: noise stream %u is reserved", s->noise_stream);
        goto fail;
    }
    /* the geometry the dynamics relies on (its box arithmetic converts
     * multiples of the box to int): the offset and the vertices within one
     * box length of the box, edges shorter than half the box, positive cell
     * areas summing to the box area (vmr_sim_check) */
    int outside = !(m->off >= -m->Lx && m->off <= 2 * m->Lx);
    for (int v = 0; v < nv && !outside; v++)
        outside = !(m->x[v] >= -m->Lx && m->x[v] <= 2 * m->Lx && m->y[v] >= -m->Ly && m->y[v] <= 2 * m->Ly);
    if (outside) {
        st = vmr_fail(VMR_ERR_FORMAT, "state file: the shear offset or a vertex lies outside the box");
        goto fail;
    }
    st = vmr_sim_check(s);
    if (st) {
        st = bad_content("an invalid tissue");
        goto fail;
    }
    st = vmr_sim_alloc_buffers(s);
    if (st)
        goto fail;
    /* the active state of active.model: its record must be there and finite */
    if (s->p.active_model != VMR_ACTIVE_NONE) {
        if (s->noise_stream & (uint32_t)VMR_STREAM_ACTIVE_MASK) {
            st = vmr_fail(VMR_ERR_FORMAT, "state file: noise stream %u of an active model is beyond 2^28",
                          s->noise_stream);
            goto fail;
        }
        st = vmr_active_alloc(s);
        if (st)
            goto fail;
        int abp = s->p.active_model == VMR_ACTIVE_ABP;
        uint64_t cnt = abp ? (uint64_t)nc : 2 * (uint64_t)nv;
        double *dst = abp ? s->act.theta : s->act.ex;
        st = get(r, nrec, abp ? "polarity" : "active_eta", T_F64, cnt, dst);
        if (st)
            goto fail;
        for (uint64_t i = 0; i < cnt; i++)
            if (!isfinite(dst[i])) {
                st = vmr_fail(VMR_ERR_FORMAT, "state file: %s value %llu is not finite",
                              abp ? "polarity" : "active_eta", (unsigned long long)i);
                goto fail;
            }
    }
    /* the integrator by name (dynamics.integrator, record "integrator",
     * checked with the parameters); absent (older files): the default */
    if (s->p.integrator[0]) {
        st = vmr_sim_set_integrator(s, s->p.integrator);
        if (st) {
            st = bad_content("an integrator this library does not have");
            goto fail;
        }
    }
    if (meta) {
        const rec *mr = find(r, nrec, "meta");
        if (mr && mr->type == T_BYTES) {
            *meta = malloc((size_t)mr->count + 1);
            if (!*meta) {
                st = vmr_fail(VMR_ERR_NOMEM, "state metadata");
                goto fail;
            }
            memcpy(*meta, mr->data, (size_t)mr->count);
            (*meta)[mr->count] = '\0';
        }
    }
    free(r);
    *out = s;
    return VMR_OK;
fail:
    free(r);
    vmr_sim_free(&s);
    return st;
}

int vmr_sim_deserialize(const unsigned char *buf, size_t len, vmr_sim **out)
{
    return deserialize(buf, len, out, NULL);
}

int vmr_sim_save_meta(const vmr_sim *s, const char *path, const char *meta)
{
    unsigned char *buf;
    size_t len;
    int st = serialize(s, meta, &buf, &len);
    if (st)
        return st;
    st = vmr_write_file_atomic(path, buf, len);
    free(buf);
    return st;
}

int vmr_sim_save(const vmr_sim *s, const char *path)
{
    unsigned char *buf;
    size_t len;
    int st = vmr_sim_serialize(s, &buf, &len);
    if (st)
        return st;
    st = vmr_write_file_atomic(path, buf, len);
    free(buf);
    return st;
}

int vmr_sim_load(const char *path, vmr_sim **out) { return vmr_sim_load_meta(path, out, NULL); }

int vmr_sim_load_meta(const char *path, vmr_sim **out, char **meta)
{
    unsigned char *buf;
    size_t len;
    *out = NULL;
    if (meta)
        *meta = NULL;
    int st = vmr_read_file_max(path, VMR_READ_MAX_STATE, &buf, &len);
    if (st)
        return st;
    st = deserialize(buf, len, out, meta);
    free(buf);
    if (st) {
        char d[900];
        snprintf(d, sizeof d, "%s", vmr_error_detail());
        vmr_fail(st, "%s: %s", path, d);
    }
    return st;
}
