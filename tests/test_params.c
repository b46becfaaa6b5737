/* The parameter table (vmrheo/params.h): it describes every field of
 * vmr_params exactly once, its defaults are the paper's, every key reads
 * back exactly what was set, out-of-range values are refused naming the key,
 * choices map to the enum values, the names are checked against the
 * registries and applied to the simulation, and every parameter survives a
 * state file. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "testutil.h"
#include "vmrheo/force.h"
#include "vmrheo/params.h"

/* Every field of vmr_params (offset, size). Slots 1.. of force_param belong
 * to force terms: each slot is covered by at most one key (a slot without a
 * key is free storage; all are saved as the record force_param with slot 0),
 * so a new term's key needs no edit here. A field added to vmr_params and not
 * here moves an offset or the size and fails test_table_covers_fields. */
#define F(f) {#f, offsetof(vmr_params, f), sizeof(((vmr_params *)0)->f), 0}
static const struct {
    const char *name;
    size_t off, size;
    int reserved;
} fields[] = {
    F(N), F(p0), F(KA), F(KP), F(n_species), F(A0), F(seed), F(T), F(dt), F(xi), F(t1_threshold),
    F(t1_new_length), F(shear_mode), F(rate), F(stress), F(B), F(osc_amplitude), F(osc_frequency), F(stress_convention), F(force_param[0]),
    {"force_param[1..]", offsetof(vmr_params, force_param[1]), (VMR_MAX_FORCE_PARAMS - 1) * sizeof(double), 1},
    F(integrator), F(forces), F(active_model), F(active_distribution), F(active_v0), F(active_Dr), F(active_T),
    F(active_tau), F(active_align), F(active_stress), F(initial), F(hex_nx), F(noise), F(renumber_every),
};
#define NFIELDS (sizeof fields / sizeof fields[0])

/* bytes of the struct a descriptor's value occupies (two ranges for a list) */
static void desc_ranges(const vmr_param *d, size_t r[2][2], int *nr)
{
    *nr = 1;
    r[0][0] = d->offset;
    switch (d->type) {
    case VMR_PARAM_INT:
    case VMR_PARAM_CHOICE: r[0][1] = sizeof(int); break;
    case VMR_PARAM_LONG: r[0][1] = sizeof(long); break;
    case VMR_PARAM_DOUBLE: r[0][1] = sizeof(double); break;
    case VMR_PARAM_UINT64: r[0][1] = sizeof(uint64_t); break;
    case VMR_PARAM_NAMES: r[0][1] = d->size; break;
    case VMR_PARAM_LIST:
        r[0][1] = (size_t)d->max_count * sizeof(double);
        r[1][0] = d->count_offset;
        r[1][1] = sizeof(int);
        *nr = 2;
        break;
    }
}

static void test_table_covers_fields(void **state)
{
    (void)state;
    int n;
    const vmr_param *t = vmr_params_table(&n);
    assert_true(n > 0);
    int *cover = calloc(sizeof(vmr_params), sizeof *cover);
    assert_non_null(cover);
    for (int i = 0; i < n; i++) {
        size_t r[2][2];
        int nr;
        desc_ranges(t + i, r, &nr);
        for (int k = 0; k < nr; k++) {
            assert_true(r[k][0] + r[k][1] <= sizeof(vmr_params));
            for (size_t b = r[k][0]; b < r[k][0] + r[k][1]; b++)
                cover[b]++;
        }
    }
    /* every field exactly once (force-term slots: at most once), padding never */
    size_t end = 0;
    for (size_t f = 0; f < NFIELDS; f++) {
        for (size_t b = fields[f].off; b < fields[f].off + fields[f].size; b++) {
            if (fields[f].reserved ? cover[b] > 1 : cover[b] != 1)
                fail_msg("field %s byte %zu is covered %d times", fields[f].name, b - fields[f].off, cover[b]);
        }
        for (size_t b = end; b < fields[f].off; b++) /* padding before this field */
            if (cover[b])
                fail_msg("padding before %s is covered", fields[f].name);
        /* the fields tile the struct: only alignment padding between them */
        assert_true(fields[f].off >= end && fields[f].off - end < 8);
        end = fields[f].off + fields[f].size;
    }
    assert_true(sizeof(vmr_params) >= end && sizeof(vmr_params) - end < 8);
    free(cover);
    /* keys unique, every descriptor complete */
    for (int i = 0; i < n; i++) {
        assert_non_null(t[i].doc);
        assert_non_null(t[i].unit);
        /* no record of its own only for a force-term slot, saved with the
         * record force_param of slot 0 */
        if (!t[i].record)
            assert_true(t[i].offset > offsetof(vmr_params, force_param[0]) &&
                        t[i].offset < offsetof(vmr_params, force_param[0]) + sizeof(((vmr_params *)0)->force_param));
        char name[96];
        snprintf(name, sizeof name, "%s.%s", t[i].section, t[i].key);
        assert_ptr_equal(vmr_params_find(name), t + i);
        for (int j = 0; j < i; j++)
            assert_false(strcmp(t[i].section, t[j].section) == 0 && strcmp(t[i].key, t[j].key) == 0);
    }
    assert_null(vmr_params_find("tissue.nonexistent"));
    assert_null(vmr_params_find("N"));
}

/* The defaults documented in docs/physics.md and the paper. */
static void test_defaults(void **state)
{
    (void)state;
    vmr_params p;
    memset(&p, 0x5a, sizeof p);
    vmr_params_default(&p);
    assert_int_equal(p.N, 100);
    assert_true(p.p0 == 3.9);
    assert_true(p.KA == 1.0 && p.KP == 1.0);
    assert_int_equal(p.n_species, 2);
    assert_true(p.A0[0] == 0.8 && p.A0[1] == 1.2);
    for (int i = 2; i < VMR_MAX_SPECIES; i++)
        assert_true(p.A0[i] == 0.0);
    assert_true(p.seed == 1);
    assert_true(p.T == 2e-4 && p.dt == 0.01 && p.xi == 1.0);
    assert_true(p.t1_threshold == 0.04 && p.t1_new_length == 1.5);
    assert_int_equal(p.shear_mode, VMR_SHEAR_RATE);
    assert_true(p.rate == 1e-3 && p.stress == 0.01 && p.B == 1.0);
    assert_int_equal(p.stress_convention, VMR_STRESS_PAPER);
    for (int i = 0; i < VMR_MAX_FORCE_PARAMS; i++)
        assert_true(p.force_param[i] == 0.0);
    assert_string_equal(p.integrator, "euler_maruyama");
    assert_string_equal(p.forces, "");
    assert_int_equal(vmr_params_check(&p), 0);
    char buf[64];
    assert_int_equal(vmr_params_get(&p, "tissue.A0", buf, sizeof buf), (int)strlen("0.8, 1.2"));
    assert_string_equal(buf, "0.8, 1.2");
    assert_true(vmr_params_get(&p, "tissue.bogus", buf, sizeof buf) < 0);
}

/* A value in the range of d that is not its default and needs 17 digits. */
static void sample_text(const vmr_param *d, char *buf, size_t n)
{
    static const double cand[] = {0.30000000000000004, 1.2345678901234567, 3.0000000000000004, 17.25,
                                  0.012345678901234568, 5e-7};
    switch (d->type) {
    case VMR_PARAM_DOUBLE:
        for (size_t i = 0; i < sizeof cand / sizeof cand[0]; i++) {
            double x = cand[i];
            if (x > d->lo && x < d->hi && x != d->def) {
                snprintf(buf, n, "%.17g", x);
                return;
            }
        }
        fail_msg("no sample value for %s.%s", d->section, d->key);
        break;
    case VMR_PARAM_INT:
    case VMR_PARAM_LONG:
        /* lo + 1, else lo + 2, else lo (a key of two values, dynamics.noise) */
        snprintf(buf, n, "%.0f", d->lo + 1 != d->def ? d->lo + 1 : d->lo + 2 <= d->hi ? d->lo + 2 : d->lo);
        break;
    case VMR_PARAM_UINT64:
        snprintf(buf, n, "18446744073709551615");
        break;
    case VMR_PARAM_LIST:
        snprintf(buf, n, "0.30000000000000004, 1.2345678901234567, 0.7");
        break;
    case VMR_PARAM_CHOICE:
        for (const vmr_param_choice *c = d->choices; c->name; c++)
            if (c->value != (int)d->def) {
                snprintf(buf, n, "%s", c->name);
                return;
            }
        break;
    case VMR_PARAM_NAMES:
        snprintf(buf, n, "%s", strcmp(d->key, "forces") == 0 ? "line_tension,area_perimeter" : "euler_maruyama");
        break;
    }
}

static void test_set_get_round_trip(void **state)
{
    (void)state;
    int n;
    const vmr_param *t = vmr_params_table(&n);
    for (int i = 0; i < n; i++) {
        char name[96], text[256], back[1024], again[1024];
        snprintf(name, sizeof name, "%s.%s", t[i].section, t[i].key);
        sample_text(t + i, text, sizeof text);
        vmr_params p, q;
        vmr_params_default(&p);
        if (vmr_params_set(&p, name, text) != 0)
            fail_msg("%s = %s refused: %s", name, text, vmr_error_detail());
        assert_true(vmr_params_get(&p, name, back, sizeof back) > 0);
        vmr_params_default(&q);
        assert_int_equal(vmr_params_set(&q, name, back), 0);
        assert_memory_equal(&p, &q, sizeof p);
        vmr_params_get(&q, name, again, sizeof again);
        assert_string_equal(back, again);
        /* the text holds the exact value */
        if (t[i].type == VMR_PARAM_DOUBLE)
            assert_true(strtod(back, NULL) == strtod(text, NULL));
    }
    /* the shortest exact form */
    vmr_params p;
    vmr_params_default(&p);
    char buf[64];
    vmr_params_get(&p, "dynamics.T", buf, sizeof buf);
    assert_string_equal(buf, "0.0002");
    p.rate = 0.1 + 0.2;
    vmr_params_get(&p, "shear.rate", buf, sizeof buf);
    assert_string_equal(buf, "0.30000000000000004");
    assert_int_equal(vmr_params_set(&p, "tissue.seed", "0x10"), 0);
    assert_true(p.seed == 16);
}

static void expect_refused(vmr_params *p, const char *name, const char *text, const char *what)
{
    vmr_params before = *p;
    int st = vmr_params_set(p, name, text);
    if (st != VMR_ERR_INVALID)
        fail_msg("%s = '%s' accepted (status %d)", name, text, st);
    if (!strstr(vmr_error_detail(), name))
        fail_msg("%s = '%s': detail '%s' does not name the key", name, text, vmr_error_detail());
    if (what && !strstr(vmr_error_detail(), what))
        fail_msg("%s = '%s': detail '%s' lacks '%s'", name, text, vmr_error_detail(), what);
    assert_memory_equal(&before, p, sizeof before);
}

static void test_out_of_range(void **state)
{
    (void)state;
    int n;
    const vmr_param *t = vmr_params_table(&n);
    vmr_params p;
    vmr_params_default(&p);
    int tried = 0;
    for (int i = 0; i < n; i++) {
        char name[96], text[64];
        snprintf(name, sizeof name, "%s.%s", t[i].section, t[i].key);
        if (t[i].type == VMR_PARAM_INT || t[i].type == VMR_PARAM_LONG || t[i].type == VMR_PARAM_DOUBLE ||
            t[i].type == VMR_PARAM_LIST) {
            if (isfinite(t[i].hi)) {
                snprintf(text, sizeof text, "%.17g", t[i].hi + fabs(t[i].hi) + 1);
                expect_refused(&p, name, text, "out of range");
                tried++;
            }
            if (isfinite(t[i].lo)) {
                snprintf(text, sizeof text, "%.17g", t[i].lo - fabs(t[i].lo) - 1);
                expect_refused(&p, name, text, "out of range");
                tried++;
            }
            expect_refused(&p, name, "abc", NULL);
            expect_refused(&p, name, "nan", NULL);
        }
        if (t[i].type == VMR_PARAM_CHOICE)
            expect_refused(&p, name, "no_such_choice", "must be one of");
    }
    assert_true(tried >= 20);
    /* open ends are open */
    expect_refused(&p, "t1.new_length", "1", "(1, 20)");
    expect_refused(&p, "t1.new_length", "20", "(1, 20)");
    assert_int_equal(vmr_params_set(&p, "t1.new_length", "1.0000000000000002"), 0);
    expect_refused(&p, "tissue.N", "4.5", "not an integer");
    expect_refused(&p, "tissue.seed", "-1", "non-negative");
    expect_refused(&p, "tissue.A0", "", "1 to 8");
    expect_refused(&p, "tissue.A0", "1,1,1,1,1,1,1,1,1", "1 to 8");
    expect_refused(&p, "tissue.A0", "1, -2", "out of range");
    expect_refused(&p, "no.key", "1", "unknown parameter");
    /* and vmr_params_check refuses a field set directly, naming the key */
    vmr_params_default(&p);
    p.KA = -1;
    assert_int_equal(vmr_params_check(&p), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "tissue.KA"));
    vmr_params_default(&p);
    p.shear_mode = 7;
    assert_int_equal(vmr_params_check(&p), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "shear.mode"));
    vmr_params_default(&p);
    p.dt = NAN;
    assert_int_equal(vmr_params_check(&p), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "dynamics.dt"));
    /* a cross-key check stays, naming its keys */
    vmr_params_default(&p);
    p.t1_threshold = 0.5;
    assert_int_equal(vmr_params_check(&p), VMR_ERR_INVALID);
    assert_non_null(strstr(vmr_error_detail(), "t1.threshold"));
}

static void test_choices_are_enum_values(void **state)
{
    (void)state;
    vmr_params p;
    vmr_params_default(&p);
    assert_int_equal(vmr_params_set(&p, "shear.mode", "stress"), 0);
    assert_int_equal(p.shear_mode, VMR_SHEAR_STRESS);
    assert_int_equal(vmr_params_set(&p, "shear.mode", "RATE"), 0);
    assert_int_equal(p.shear_mode, VMR_SHEAR_RATE);
    assert_int_equal(vmr_params_set(&p, "stress.convention", "virial"), 0);
    assert_int_equal(p.stress_convention, VMR_STRESS_VIRIAL);
    const vmr_param *d = vmr_params_find("stress.convention");
    assert_string_equal(vmr_param_choice_name(d, VMR_STRESS_PAPER), "paper");
    assert_string_equal(vmr_param_choice_name(d, VMR_STRESS_VIRIAL), "virial");
    assert_null(vmr_param_choice_name(d, 5));
    int v = -1;
    assert_int_equal(vmr_param_choice_value(d, "Virial", &v), 0);
    assert_int_equal(v, VMR_STRESS_VIRIAL);
    char buf[32];
    vmr_params_get(&p, "stress.convention", buf, sizeof buf);
    assert_string_equal(buf, "virial");
}

typedef struct {
    int n, types[8];
} visit_count;

static void count_visit(const vmr_param *d, const vmr_param_value *v, void *u)
{
    visit_count *c = u;
    c->n++;
    assert_int_equal(v->type, d->type);
    c->types[d->type]++;
    if (strcmp(d->key, "A0") == 0) {
        assert_int_equal(v->count, 2);
        assert_true(v->list[1] == 1.2);
    }
    if (strcmp(d->key, "mode") == 0) {
        assert_int_equal(v->i, VMR_SHEAR_RATE);
        assert_string_equal(v->text, "rate");
    }
    if (strcmp(d->key, "seed") == 0)
        assert_true(v->u == 1);
}

static void test_visit(void **state)
{
    (void)state;
    vmr_params p;
    vmr_params_default(&p);
    visit_count c = {0};
    vmr_params_visit(&p, count_visit, &c);
    int n;
    vmr_params_table(&n);
    assert_int_equal(c.n, n);
    assert_int_equal(c.types[VMR_PARAM_CHOICE], 6); /* shear.mode, stress.convention, active.model, active.distribution,
                                                     * active.stress, tissue.initial */
    assert_int_equal(c.types[VMR_PARAM_LIST], 1);
    assert_int_equal(c.types[VMR_PARAM_NAMES], 2);
}

/* The names: checked against the registries, applied to the simulation. */
static void test_names(void **state)
{
    (void)state;
    vmr_params p;
    vmr_params_default(&p);
    expect_refused(&p, "dynamics.integrator", "leapfrog", "known: euler_maruyama");
    expect_refused(&p, "tissue.forces", "area_perimeter,spring", "known: area_perimeter, line_tension, ");
    expect_refused(&p, "tissue.forces", "area_perimeter,area_perimeter", "twice");
    p.N = 36;
    assert_int_equal(vmr_params_set(&p, "tissue.forces", "line_tension, area_perimeter"), 0);
    p.force_param[0] = 0.05;
    vmr_sim *s;
    assert_int_equal(vmr_sim_create(&p, &s), 0);
    char buf[256];
    vmr_sim_force_terms(s, buf, sizeof buf);
    assert_string_equal(buf, "line_tension,area_perimeter");
    assert_string_equal(vmr_sim_integrator_name(s), "euler_maruyama");
    /* a chosen list stays when the parameters change; "" follows them */
    vmr_params q = *vmr_sim_params(s);
    q.force_param[0] = 0.0;
    assert_int_equal(vmr_sim_set_params(s, &q), 0);
    vmr_sim_force_terms(s, buf, sizeof buf);
    assert_string_equal(buf, "line_tension,area_perimeter");
    q.forces[0] = '\0';
    assert_int_equal(vmr_sim_set_params(s, &q), 0);
    vmr_sim_force_terms(s, buf, sizeof buf);
    assert_string_equal(buf, "area_perimeter");
    q.force_param[0] = 0.05;
    assert_int_equal(vmr_sim_set_params(s, &q), 0);
    vmr_sim_force_terms(s, buf, sizeof buf);
    assert_string_equal(buf, "area_perimeter,line_tension");
    /* vmr_sim_set_force_terms is a choice the parameters then show */
    assert_int_equal(vmr_sim_set_force_terms(s, "area_perimeter"), 0);
    assert_string_equal(vmr_sim_params(s)->forces, "area_perimeter");
    vmr_sim_free(&s);
}

/* The defaults and the same choice made by name step bit for bit alike. */
static void test_named_defaults_identical(void **state)
{
    (void)state;
    vmr_params p;
    vmr_params_default(&p);
    p.N = 36;
    p.T = 1e-3;
    vmr_sim *a, *b;
    assert_int_equal(vmr_sim_create(&p, &a), 0);
    assert_int_equal(vmr_params_set(&p, "tissue.forces", "area_perimeter"), 0);
    assert_int_equal(vmr_params_set(&p, "dynamics.integrator", "euler_maruyama"), 0);
    assert_int_equal(vmr_sim_create(&p, &b), 0);
    assert_int_equal(vmr_sim_run(a, 300), 0);
    assert_int_equal(vmr_sim_run(b, 300), 0);
    int nv = vmr_sim_nverts(a);
    assert_int_equal(nv, vmr_sim_nverts(b));
    assert_memory_equal(vmr_sim_x(a), vmr_sim_x(b), (size_t)nv * sizeof(double));
    assert_memory_equal(vmr_sim_y(a), vmr_sim_y(b), (size_t)nv * sizeof(double));
    vmr_sim_free(&a);
    vmr_sim_free(&b);
}

/* Every parameter, set away from its default, comes back from a state file. */
static void test_state_round_trip(void **state)
{
    (void)state;
    vmr_params p;
    vmr_params_default(&p);
    static const char *const set[][2] = {
        {"tissue.N", "36"},           {"tissue.p0", "3.8500000000000001"}, {"tissue.KA", "1.25"},
        {"tissue.KP", "0.75"},        {"tissue.A0", "0.9, 1.1, 1.0000000000000002"},
        {"tissue.line_tension", "0.015"}, {"tissue.forces", "area_perimeter,line_tension,active"},
        {"tissue.seed", "18446744073709551615"}, {"dynamics.T", "0.0003"}, {"dynamics.dt", "0.005"},
        {"dynamics.xi", "1.5"},       {"dynamics.integrator", "euler_maruyama"}, {"t1.threshold", "0.035"},
        {"t1.new_length", "1.75"},    {"shear.mode", "stress"}, {"shear.rate", "0.0020000000000000005"},
        {"shear.stress", "-0.004"},   {"shear.B", "2.5"}, {"shear.amplitude", "0.025"},
        {"shear.frequency", "0.0625"}, {"stress.convention", "virial"},
        {"active.model", "abp"},      {"active.v0", "0.125"}, {"active.Dr", "0.75"},
        {"active.distribution", "length"}, {"active.T", "0.0005"}, {"active.tau", "2.5"},
        {"active.align", "0.5"},      {"active.stress", "swim"}, {"tissue.initial", "hexagonal"},
        {"tissue.hex_nx", "6"},       {"dynamics.noise", "1"},      {"dynamics.renumber_every", "500"},
    };
    int n;
    const vmr_param *t = vmr_params_table(&n);
    for (size_t i = 0; i < sizeof set / sizeof set[0]; i++)
        if (vmr_params_set(&p, set[i][0], set[i][1]) != 0)
            fail_msg("%s: %s", set[i][0], vmr_error_detail());
    /* every key not listed above must be a force term's parameter (a slot of
     * force_param; a new term adds its key to the table and nothing here):
     * it gets 1/16, which every such key accepts */
    for (int i = 0; i < n; i++) {
        char name[96];
        snprintf(name, sizeof name, "%s.%s", t[i].section, t[i].key);
        int listed = 0;
        for (size_t k = 0; k < sizeof set / sizeof set[0]; k++)
            listed |= strcmp(set[k][0], name) == 0;
        if (listed)
            continue;
        if (t[i].type != VMR_PARAM_DOUBLE || t[i].offset <= offsetof(vmr_params, force_param[0]) ||
            t[i].offset >= offsetof(vmr_params, force_param[0]) + sizeof p.force_param)
            fail_msg("%s is neither listed in test_state_round_trip nor a force-term slot", name);
        if (vmr_params_set(&p, name, "0.0625") != 0)
            fail_msg("%s: %s", name, vmr_error_detail());
    }
    p.force_param[3] = 0.125; /* a slot without a key is saved too */
    vmr_sim *s, *r;
    assert_int_equal(vmr_sim_create(&p, &s), 0);
    assert_int_equal(vmr_sim_run(s, 20), 0);
    unsigned char *b;
    size_t len;
    assert_int_equal(vmr_sim_serialize(s, &b, &len), 0);
    assert_true(vmr_test_has_bytes(b, len, "forces"));
    assert_int_equal(vmr_sim_deserialize(b, len, &r), 0);
    const vmr_params *q = vmr_sim_params(r);
    for (int i = 0; i < n; i++) {
        char name[96], a[1024], c[1024];
        snprintf(name, sizeof name, "%s.%s", t[i].section, t[i].key);
        vmr_params_get(vmr_sim_params(s), name, a, sizeof a);
        vmr_params_get(q, name, c, sizeof c);
        if (strcmp(a, c) != 0)
            fail_msg("%s: %s saved, %s loaded", name, a, c);
    }
    assert_memory_equal(vmr_sim_params(s), q, sizeof *q);
    assert_true(q->force_param[3] == 0.125);
    /* the same bytes again */
    unsigned char *b2;
    size_t len2;
    assert_int_equal(vmr_sim_serialize(r, &b2, &len2), 0);
    assert_int_equal(len, len2);
    assert_memory_equal(b, b2, len);
    free(b);
    free(b2);
    vmr_sim_free(&r);
    vmr_sim_free(&s);
    /* the default list is not recorded as a choice: no record "forces" */
    vmr_params_default(&p);
    p.N = 36;
    assert_int_equal(vmr_sim_create(&p, &s), 0);
    assert_int_equal(vmr_sim_serialize(s, &b, &len), 0);
    assert_false(vmr_test_has_bytes(b, len, "forces"));
    /* nor the [active] keys (sparse records) or an active state: a passive state keeps its bytes */
    assert_false(vmr_test_has_bytes(b, len, "active_"));
    assert_false(vmr_test_has_bytes(b, len, "polarity"));
    assert_int_equal(vmr_sim_deserialize(b, len, &r), 0);
    assert_string_equal(vmr_sim_params(r)->forces, "");
    assert_string_equal(vmr_sim_params(r)->integrator, "euler_maruyama");
    free(b);
    vmr_sim_free(&r);
    vmr_sim_free(&s);
    /* a state written before the table (and before the names) still loads */
    assert_int_equal(vmr_sim_load(VMR_SOURCE_DIR "/tests/data/good.state", &r), 0);
    assert_string_equal(vmr_sim_params(r)->integrator, "euler_maruyama");
    assert_string_equal(vmr_sim_params(r)->forces, "");
    assert_int_equal(vmr_params_check(vmr_sim_params(r)), 0);
    vmr_sim_free(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_table_covers_fields),
        cmocka_unit_test(test_defaults),
        cmocka_unit_test(test_set_get_round_trip),
        cmocka_unit_test(test_out_of_range),
        cmocka_unit_test(test_choices_are_enum_values),
        cmocka_unit_test(test_visit),
        cmocka_unit_test(test_names),
        cmocka_unit_test(test_named_defaults_identical),
        cmocka_unit_test(test_state_round_trip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
