/* vmrheo._core: the CPython extension over the public vmrheo library API
 * (include/vmrheo/ headers). Nothing here is a second implementation: the
 * parameters are the library's table (params.h), the simulation is vmr_sim
 * (sim.h), the protocols are prepare.h, segment.h, point.h, flowcurve.h,
 * relax.h, the model and fits model.h and fit.h. The pure-Python package
 * (vmrheo/__init__.py) wraps the results in pandas DataFrames.
 *
 * docs/python.md is the reference. Conventions of this file:
 *  - every library status becomes an exception (raise_status): ValueError for
 *    bad input (VMR_ERR_INVALID, VMR_ERR_NOTFOUND), OSError for files
 *    (IO, FORMAT, VERSION, CHECKSUM, TRUNCATED), MemoryError, KeyboardInterrupt
 *    (VMR_ERR_INTERRUPTED), RuntimeError otherwise; the message is
 *    "CONTEXT: vmr_strerror(status): vmr_error_detail()", the exception
 *    carries .status (int) and .detail (str);
 *  - long calls release the GIL; their stop callback (stop_poll) takes it back
 *    every 50 ms to run PyErr_CheckSignals, so Ctrl-C stops them between two
 *    steps (a consistent state) with KeyboardInterrupt;
 *  - no global state: each Simulation owns its vmr_sim, each call its options.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <structmember.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include <ini.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "vmrheo/flowcurve.h"
#include "vmrheo/fit.h"
#include "vmrheo/export.h"
#include "vmrheo/force.h"
#include "vmrheo/io.h"
#include "vmrheo/model.h"
#include "vmrheo/observe.h"
#include "vmrheo/oscillate.h"
#include "vmrheo/params.h"
#include "vmrheo/point.h"
#include "vmrheo/prepare.h"
#include "vmrheo/relax.h"
#include "vmrheo/rheometer.h"
#include "vmrheo/segment.h"
#include "vmrheo/sim.h"
#include "vmrheo/status.h"

/* ------------------------------------------------------------------ errors */

static PyObject *raise_status(int st, const char *context)
{
    PyObject *type;
    switch (st) {
    case VMR_ERR_INVALID:
    case VMR_ERR_NOTFOUND:
        type = PyExc_ValueError;
        break;
    case VMR_ERR_IO:
    case VMR_ERR_FORMAT:
    case VMR_ERR_VERSION:
    case VMR_ERR_CHECKSUM:
    case VMR_ERR_TRUNCATED:
        type = PyExc_OSError;
        break;
    case VMR_ERR_NOMEM:
        type = PyExc_MemoryError;
        break;
    case VMR_ERR_INTERRUPTED:
        type = PyExc_KeyboardInterrupt;
        break;
    default:
        type = PyExc_RuntimeError;
    }
    const char *detail = vmr_error_detail();
    PyObject *msg = detail && detail[0]
                        ? PyUnicode_FromFormat("%s: %s: %s", context, vmr_strerror(st), detail)
                        : PyUnicode_FromFormat("%s: %s", context, vmr_strerror(st));
    if (!msg)
        return NULL;
    PyObject *exc = PyObject_CallOneArg(type, msg);
    Py_DECREF(msg);
    if (!exc)
        return NULL;
    PyObject *pst = PyLong_FromLong(st), *pdet = PyUnicode_FromString(detail ? detail : "");
    if (pst && pdet) {
        PyObject_SetAttrString(exc, "status", pst);
        PyObject_SetAttrString(exc, "detail", pdet);
    }
    Py_XDECREF(pst);
    Py_XDECREF(pdet);
    PyErr_Clear();
    PyErr_SetObject(type, exc);
    Py_DECREF(exc);
    return NULL;
}

/* ------------------------------------------------------------- stop / GIL */

static double mono_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A call that runs without the GIL: begin releases it, end takes it back.
 * stop_poll, the library's stop callback, looks at the signals every 50 ms
 * (the clock read every 16th call)
 * (the GIL taken for PyErr_CheckSignals and released again); once a handler
 * raised, it returns 1 and keeps the exception for end's caller. */
typedef struct nogil {
    PyThreadState *ts;
    double next;
    int hit;
    unsigned calls; /* the clock is read every 16th call only */
} nogil;

static void nogil_begin(nogil *g)
{
    g->hit = 0;
    g->calls = 0;
    g->next = mono_now() + 0.05;
    g->ts = PyEval_SaveThread();
}

static void nogil_end(nogil *g)
{
    PyEval_RestoreThread(g->ts);
    g->ts = NULL;
}

static int stop_poll(void *user)
{
    nogil *g = user;
    if (g->hit)
        return 1;
    if ((++g->calls & 15u) != 0)
        return 0;
    double now = mono_now();
    if (now < g->next)
        return 0;
    g->next = now + 0.05;
    PyEval_RestoreThread(g->ts);
    int r = PyErr_CheckSignals();
    g->ts = PyEval_SaveThread();
    if (r) {
        g->hit = 1;
        return 1;
    }
    return 0;
}

/* After a stopped call: the exception of the signal handler (already set)
 * or KeyboardInterrupt. */
static PyObject *interrupted(const nogil *g, const char *context)
{
    if (g->hit && PyErr_Occurred())
        return NULL;
    return raise_status(VMR_ERR_INTERRUPTED, context);
}

/* ------------------------------------------------------------ value text */

/* A Python value as the text vmr_param_set_text reads: bool as 0/1, numbers
 * in their shortest round-trip repr, sequences comma-separated. New ref or NULL. */
static PyObject *value_text(PyObject *v)
{
    if (PyUnicode_Check(v)) {
        Py_INCREF(v);
        return v;
    }
    if (PyBool_Check(v))
        return PyUnicode_FromString(v == Py_True ? "1" : "0");
    if (PyLong_Check(v) || PyFloat_Check(v))
        return PyObject_Repr(v);
    if (PyArray_IsScalar(v, Integer) || PyArray_IsScalar(v, Floating)) {
        PyObject *f = PyArray_IsScalar(v, Integer) ? PyNumber_Long(v) : PyNumber_Float(v);
        if (!f)
            return NULL;
        PyObject *r = PyObject_Repr(f);
        Py_DECREF(f);
        return r;
    }
    if (PySequence_Check(v) || PyArray_Check(v)) {
        PyObject *seq = PySequence_Fast(v, "a list value must be a sequence");
        if (!seq)
            return NULL;
        PyObject *parts = PyList_New(0);
        Py_ssize_t n = PySequence_Fast_GET_SIZE(seq);
        for (Py_ssize_t i = 0; parts && i < n; i++) {
            PyObject *t = value_text(PySequence_Fast_GET_ITEM(seq, i));
            if (!t || PyList_Append(parts, t) < 0)
                Py_CLEAR(parts);
            Py_XDECREF(t);
        }
        Py_DECREF(seq);
        if (!parts)
            return NULL;
        PyObject *sep = PyUnicode_FromString(", ");
        PyObject *r = sep ? PyUnicode_Join(sep, parts) : NULL;
        Py_XDECREF(sep);
        Py_DECREF(parts);
        return r;
    }
    PyErr_Format(PyExc_TypeError, "unsupported value type %.100s", Py_TYPE(v)->tp_name);
    return NULL;
}

/* A typed parameter value as a Python object. */
static PyObject *param_value_obj(const vmr_param *d, const void *base)
{
    vmr_param_value v;
    vmr_param_value_of(d, base, &v);
    switch (v.type) {
    case VMR_PARAM_INT:
    case VMR_PARAM_LONG:
        return PyLong_FromLongLong(v.i);
    case VMR_PARAM_UINT64:
        return PyLong_FromUnsignedLongLong((unsigned long long)v.u);
    case VMR_PARAM_DOUBLE:
        return PyFloat_FromDouble(v.d);
    case VMR_PARAM_LIST: {
        PyObject *l = PyList_New(v.count);
        for (int i = 0; l && i < v.count; i++)
            PyList_SET_ITEM(l, i, PyFloat_FromDouble(v.list[i]));
        return l;
    }
    case VMR_PARAM_CHOICE:
    case VMR_PARAM_NAMES:
        return PyUnicode_FromString(v.text ? v.text : "");
    }
    Py_RETURN_NONE;
}

/* ------------------------------------------------------------------ Params */

typedef struct {
    PyObject_HEAD
    vmr_params p;
    PyObject *program; /* dict: the program's keys of an INI file ([prepare], [run], ...), as text */
} ParamsObject;

static PyTypeObject ParamsType;

/* Set one key from a Python value: 0, or -1 with ValueError naming the key. */
static int params_set_obj(vmr_params *p, PyObject *key, PyObject *value)
{
    if (!PyUnicode_Check(key)) {
        PyErr_SetString(PyExc_TypeError, "parameter names are strings 'section.key'");
        return -1;
    }
    const char *name = PyUnicode_AsUTF8(key);
    if (!name)
        return -1;
    PyObject *t = value_text(value);
    if (!t) {
        if (PyErr_ExceptionMatches(PyExc_TypeError)) {
            PyErr_Clear();
            PyErr_Format(PyExc_ValueError, "%s: unsupported value type %.100s", name, Py_TYPE(value)->tp_name);
        }
        return -1;
    }
    const char *text = PyUnicode_AsUTF8(t);
    int st = text ? vmr_params_set(p, name, text) : -1;
    Py_DECREF(t);
    if (st == -1)
        return -1;
    if (st) {
        raise_status(st, "parameter");
        return -1;
    }
    return 0;
}

static int params_check(const vmr_params *p)
{
    int st = vmr_params_check(p);
    if (st) {
        raise_status(st, "parameters");
        return -1;
    }
    return 0;
}

static PyObject *Params_new(PyTypeObject *type, PyObject *args, PyObject *kw)
{
    ParamsObject *self = (ParamsObject *)type->tp_alloc(type, 0);
    if (!self)
        return NULL;
    vmr_params_default(&self->p);
    self->program = PyDict_New();
    if (!self->program) {
        Py_DECREF(self);
        return NULL;
    }
    return (PyObject *)self;
}

static int params_update(ParamsObject *self, PyObject *mapping)
{
    PyObject *items = PyMapping_Items(mapping);
    if (!items)
        return -1;
    Py_ssize_t n = PyList_GET_SIZE(items);
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *kv = PyList_GET_ITEM(items, i);
        if (params_set_obj(&self->p, PyTuple_GET_ITEM(kv, 0), PyTuple_GET_ITEM(kv, 1)) < 0) {
            Py_DECREF(items);
            return -1;
        }
    }
    Py_DECREF(items);
    return 0;
}

static int Params_init(ParamsObject *self, PyObject *args, PyObject *kw)
{
    PyObject *mapping = Py_None;
    if (!PyArg_ParseTuple(args, "|O:Params", &mapping))
        return -1;
    vmr_params_default(&self->p);
    PyDict_Clear(self->program);
    if (mapping != Py_None) {
        if (PyObject_TypeCheck(mapping, &ParamsType)) {
            ParamsObject *o = (ParamsObject *)mapping;
            self->p = o->p;
            if (PyDict_Update(self->program, o->program) < 0)
                return -1;
        } else if (!PyMapping_Check(mapping)) {
            PyErr_SetString(PyExc_TypeError, "Params(mapping): a dict of 'section.key' -> value");
            return -1;
        } else if (params_update(self, mapping) < 0)
            return -1;
    }
    if (kw && params_update(self, kw) < 0)
        return -1;
    return params_check(&self->p);
}

static void Params_dealloc(ParamsObject *self)
{
    Py_XDECREF(self->program);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static PyObject *Params_getitem(ParamsObject *self, PyObject *key)
{
    const char *name = PyUnicode_Check(key) ? PyUnicode_AsUTF8(key) : NULL;
    if (!name) {
        if (!PyErr_Occurred())
            PyErr_SetString(PyExc_TypeError, "parameter names are strings 'section.key'");
        return NULL;
    }
    const vmr_param *d = vmr_params_find(name);
    if (!d) {
        PyObject *v = PyDict_GetItemWithError(self->program, key);
        if (v) {
            Py_INCREF(v);
            return v;
        }
        if (!PyErr_Occurred())
            PyErr_Format(PyExc_KeyError, "%s: unknown parameter (vmrheo.Params.keys() lists them)", name);
        return NULL;
    }
    return param_value_obj(d, &self->p);
}

static int Params_setitem(ParamsObject *self, PyObject *key, PyObject *value)
{
    if (!value) {
        PyErr_SetString(PyExc_TypeError, "parameters cannot be deleted");
        return -1;
    }
    return params_set_obj(&self->p, key, value);
}

static Py_ssize_t Params_len(ParamsObject *self)
{
    int n = 0;
    vmr_params_table(&n);
    return n;
}

static PyMappingMethods Params_as_mapping = {(lenfunc)Params_len, (binaryfunc)Params_getitem,
                                             (objobjargproc)Params_setitem};

static int Params_contains(ParamsObject *self, PyObject *key)
{
    const char *name = PyUnicode_Check(key) ? PyUnicode_AsUTF8(key) : NULL;
    if (!name) {
        PyErr_Clear();
        return 0;
    }
    return vmr_params_find(name) != NULL;
}

static PySequenceMethods Params_as_sequence = {.sq_contains = (objobjproc)Params_contains};

static PyObject *Params_keys(ParamsObject *self, PyObject *noargs)
{
    int n = 0;
    const vmr_param *t = vmr_params_table(&n);
    PyObject *l = PyList_New(n);
    for (int i = 0; l && i < n; i++) {
        PyObject *s = PyUnicode_FromFormat("%s.%s", t[i].section, t[i].key);
        if (!s) {
            Py_CLEAR(l);
            break;
        }
        PyList_SET_ITEM(l, i, s);
    }
    return l;
}

static PyObject *Params_iter(ParamsObject *self)
{
    PyObject *k = Params_keys(self, NULL);
    if (!k)
        return NULL;
    PyObject *it = PyObject_GetIter(k);
    Py_DECREF(k);
    return it;
}

static PyObject *Params_to_dict(ParamsObject *self, PyObject *noargs)
{
    int n = 0;
    const vmr_param *t = vmr_params_table(&n);
    PyObject *d = PyDict_New();
    for (int i = 0; d && i < n; i++) {
        PyObject *v = param_value_obj(&t[i], &self->p);
        char name[128];
        snprintf(name, sizeof name, "%s.%s", t[i].section, t[i].key);
        if (!v || PyDict_SetItemString(d, name, v) < 0)
            Py_CLEAR(d);
        Py_XDECREF(v);
    }
    return d;
}

static PyObject *Params_text(ParamsObject *self, PyObject *arg)
{
    const char *name = PyUnicode_AsUTF8(arg);
    if (!name)
        return NULL;
    char buf[4096];
    int n = vmr_params_get(&self->p, name, buf, sizeof buf);
    if (n < 0)
        return raise_status(VMR_ERR_INVALID, "parameter");
    return PyUnicode_FromString(buf);
}

/* to_ini(): every key as INI text (the library's sections in table order,
 * then the program keys of from_ini), readable by the CLI and from_ini */
static PyObject *Params_to_ini(ParamsObject *self, PyObject *noargs)
{
    int n = 0;
    const vmr_param *t = vmr_params_table(&n);
    PyObject *parts = PyList_New(0);
    const char *sec = NULL;
    for (int i = 0; parts && i < n; i++) {
        char val[4096];
        vmr_param_get_text(&t[i], &self->p, val, sizeof val);
        PyObject *line = (!sec || strcmp(sec, t[i].section) != 0)
                             ? PyUnicode_FromFormat("%s[%s]\n%s = %s\n", sec ? "\n" : "", t[i].section, t[i].key, val)
                             : PyUnicode_FromFormat("%s = %s\n", t[i].key, val);
        sec = t[i].section;
        if (!line || PyList_Append(parts, line) < 0)
            Py_CLEAR(parts);
        Py_XDECREF(line);
    }
    /* the program's keys, by section */
    PyObject *keys = parts ? PyDict_Keys(self->program) : NULL;
    if (keys && PyList_Sort(keys) == 0) {
        PyObject *cur = NULL;
        for (Py_ssize_t i = 0; parts && i < PyList_GET_SIZE(keys); i++) {
            PyObject *k = PyList_GET_ITEM(keys, i);
            const char *ks = PyUnicode_AsUTF8(k), *dot = ks ? strchr(ks, '.') : NULL;
            if (!dot)
                continue;
            PyObject *sname = PyUnicode_FromStringAndSize(ks, dot - ks);
            PyObject *v = PyDict_GetItem(self->program, k);
            PyObject *line = NULL;
            if (sname && v) {
                int same = cur && PyUnicode_Compare(cur, sname) == 0;
                line = same ? PyUnicode_FromFormat("%s = %U\n", dot + 1, v)
                            : PyUnicode_FromFormat("\n[%U]\n%s = %U\n", sname, dot + 1, v);
                if (!same) {
                    Py_XSETREF(cur, sname);
                    sname = NULL;
                }
            }
            Py_XDECREF(sname);
            if (!line || PyList_Append(parts, line) < 0)
                Py_CLEAR(parts);
            Py_XDECREF(line);
        }
        Py_XDECREF(cur);
    }
    Py_XDECREF(keys);
    if (!parts)
        return NULL;
    PyObject *empty = PyUnicode_FromString("");
    PyObject *r = empty ? PyUnicode_Join(empty, parts) : NULL;
    Py_XDECREF(empty);
    Py_DECREF(parts);
    return r;
}

static PyObject *Params_check_m(ParamsObject *self, PyObject *noargs)
{
    if (params_check(&self->p) < 0)
        return NULL;
    Py_RETURN_NONE;
}

static PyObject *Params_describe(PyObject *cls, PyObject *arg)
{
    const char *name = PyUnicode_AsUTF8(arg);
    if (!name)
        return NULL;
    const vmr_param *d = vmr_params_find(name);
    if (!d) {
        PyErr_Format(PyExc_ValueError, "%s: unknown parameter", name);
        return NULL;
    }
    static const char *const types[] = {"int", "long", "double", "uint64", "list", "choice", "names"};
    vmr_params def;
    vmr_params_default(&def);
    char range[512];
    vmr_param_range_text(d, range, sizeof range);
    PyObject *dv = param_value_obj(d, &def);
    PyObject *r = Py_BuildValue("{s:s,s:s,s:N,s:s,s:s,s:s}", "key", name, "type",
                                types[d->type >= 0 && d->type <= 6 ? d->type : 0], "default", dv, "range", range,
                                "unit", d->unit ? d->unit : "-", "doc", d->doc ? d->doc : "");
    return r;
}

/* ---- Params.from_ini: inih over the file, the library's keys into the table */

/* Sections of the program (cli/config.c) whose keys are not the library's:
 * kept as text in Params.program, read by the functions that use them. */
static int program_section(const char *sec)
{
    static const char *const secs[] = {"prepare",   "run",     "flowcurve",   "relax",    "observe", "sweep",
                                       "oscillate", "creep",   "startup",     "step_strain", "reversal", NULL};
    for (int i = 0; secs[i]; i++)
        if (strcmp(sec, secs[i]) == 0)
            return 1;
    return 0;
}

typedef struct ini_ctx {
    ParamsObject *self;
    PyObject *seen; /* set of section.key */
    char msg[1024];
    int line;
    int pyerr; /* a Python error is set */
    const char *text; /* the rest of the file's text */
    int lineno;       /* of the line the reader gave last */
    char *longval;    /* the value of the long line just read, or NULL */
} ini_ctx;

/* As the CLI's reader (cli/config.c): lines are handed to inih one by one
 * (Debian's inih passes no line number to the handler, so the reader counts
 * them), and a line longer than inih's buffer (INI_MAX_LINE, 200 bytes; a
 * list of many numbers) reaches it as "name=<LONG_MARK>", the handler taking
 * the value, trimmed as inih trims values, from here; other long lines
 * become a line that inih reports as an error. */
#define LONG_MARK "\x01"

static int ini_blank(char ch) { return ch == ' ' || (ch >= '\t' && ch <= '\r'); }

static char *ini_read_line(char *out, int num, void *stream)
{
    ini_ctx *c = stream;
    free(c->longval);
    c->longval = NULL;
    if (!*c->text)
        return NULL;
    const char *line = c->text, *eol = strchr(line, '\n');
    size_t len = eol ? (size_t)(eol - line) : strlen(line);
    c->text = eol ? eol + 1 : line + len;
    c->lineno++;
    size_t max = (size_t)num - 2;
    if (len <= max) {
        memcpy(out, line, len);
        memcpy(out + len, "\n", 2);
        return out;
    }
    const char *b = line, *end = line + len;
    while (b < end && ini_blank(*b))
        b++;
    const char *d = b;
    while (d < end && *d != '=' && *d != ':')
        d++;
    size_t nl = (size_t)(d - b);
    if (b == end || *b == ';' || *b == '#') {
        memcpy(out, "\n", 2);
        return out;
    }
    if (*b == '[' || d == end || nl + strlen("=" LONG_MARK "\n") + 1 > max) {
        memcpy(out, LONG_MARK "\n", sizeof LONG_MARK "\n");
        return out;
    }
    const char *v = d + 1, *ve = v;
    while (ve < end && !(*ve == ';' && ve > v && ini_blank(ve[-1])))
        ve++;
    while (v < ve && ini_blank(*v))
        v++;
    while (ve > v && ini_blank(ve[-1]))
        ve--;
    c->longval = malloc((size_t)(ve - v) + 1);
    if (!c->longval) {
        memcpy(out, LONG_MARK "\n", sizeof LONG_MARK "\n");
        return out;
    }
    memcpy(c->longval, v, (size_t)(ve - v));
    c->longval[ve - v] = '\0';
    snprintf(out, (size_t)num, "%s%.*s=" LONG_MARK "\n", b > line ? " " : "", (int)nl, b);
    return out;
}

static int ini_cb(void *user, const char *section, const char *name, const char *value)
{
    ini_ctx *c = user;
    int lineno = c->lineno;
    if (c->longval && strcmp(value, LONG_MARK) == 0)
        value = c->longval;
    char key[256];
    snprintf(key, sizeof key, "%s.%s", section, name);
    PyObject *k = PyUnicode_FromString(key);
    if (!k) {
        c->pyerr = 1;
        return 0;
    }
    int dup = PySet_Contains(c->seen, k);
    if (dup) {
        snprintf(c->msg, sizeof c->msg, "%s is set twice (or continued by an indented line)", key);
        c->line = lineno;
        Py_DECREF(k);
        return 0;
    }
    PySet_Add(c->seen, k);
    if (vmr_params_find(key)) {
        int st = vmr_params_set(&c->self->p, key, value);
        if (st) {
            snprintf(c->msg, sizeof c->msg, "%s", vmr_error_detail());
            c->line = lineno;
            Py_DECREF(k);
            return 0;
        }
    } else if (program_section(section)) {
        PyObject *v = PyUnicode_FromString(value);
        if (!v || PyDict_SetItem(c->self->program, k, v) < 0) {
            Py_XDECREF(v);
            Py_DECREF(k);
            c->pyerr = 1;
            return 0;
        }
        Py_DECREF(v);
    } else {
        snprintf(c->msg, sizeof c->msg, "unknown key %s", key);
        c->line = lineno;
        Py_DECREF(k);
        return 0;
    }
    Py_DECREF(k);
    return 1;
}

static PyObject *Params_from_ini(PyObject *cls, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"path", "overrides", NULL};
    PyObject *path, *overrides = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O&|O:from_ini", kwlist, PyUnicode_FSConverter, &path, &overrides))
        return NULL;
    PyObject *obj = PyObject_CallNoArgs(cls);
    if (!obj) {
        Py_DECREF(path);
        return NULL;
    }
    ParamsObject *self = (ParamsObject *)obj;
    const char *fn = PyBytes_AS_STRING(path);
    /* the library's bounded reader of regular files (io.h), as the CLI reads
     * configurations: a directory, a FIFO or a huge file is refused */
    unsigned char *data = NULL;
    size_t len = 0;
    int rs = vmr_read_file_max(fn, VMR_READ_MAX_CONFIG, &data, &len);
    if (rs) {
        raise_status(rs, "from_ini");
        goto fail;
    }
    if (memchr(data, '\0', len)) {
        free(data);
        PyErr_Format(PyExc_ValueError, "%s: a NUL byte: not a text file", fn);
        goto fail;
    }
    char *text = realloc(data, len + 1);
    if (!text) {
        free(data);
        PyErr_NoMemory();
        goto fail;
    }
    text[len] = '\0';
    ini_ctx c = {self, PySet_New(NULL), "", 0, 0, text, 0, NULL};
    int r = c.seen ? ini_parse_stream(ini_read_line, &c, ini_cb, &c) : -2;
    free(c.longval);
    free(text);
    Py_XDECREF(c.seen);
    if (c.pyerr || r == -2) {
        if (!PyErr_Occurred())
            PyErr_NoMemory();
        goto fail;
    }
    if (r != 0) {
        if (c.msg[0] && c.line == r)
            PyErr_Format(PyExc_ValueError, "%s:%d: %s", fn, r, c.msg);
        else
            PyErr_Format(PyExc_ValueError, "%s:%d: syntax error (expected [section] or key = value)", fn, r);
        goto fail;
    }
    if (overrides != Py_None && params_update(self, overrides) < 0)
        goto fail;
    if (params_check(&self->p) < 0)
        goto fail;
    Py_DECREF(path);
    return obj;
fail:
    Py_DECREF(path);
    Py_DECREF(obj);
    return NULL;
}

static PyObject *Params_reduce(ParamsObject *self, PyObject *noargs)
{
    PyObject *d = Params_to_dict(self, NULL);
    if (!d)
        return NULL;
    return Py_BuildValue("(O(N)(O))", Py_TYPE(self), d, self->program);
}

static PyObject *Params_setstate(ParamsObject *self, PyObject *state)
{
    PyObject *prog = PyTuple_Check(state) && PyTuple_GET_SIZE(state) == 1 ? PyTuple_GET_ITEM(state, 0) : state;
    if (PyDict_Check(prog) && PyDict_Update(self->program, prog) < 0)
        return NULL;
    Py_RETURN_NONE;
}

static PyObject *Params_copy(ParamsObject *self, PyObject *noargs)
{
    return PyObject_CallOneArg((PyObject *)Py_TYPE(self), (PyObject *)self);
}

static PyObject *Params_repr(ParamsObject *self)
{
    /* the keys that differ from the defaults */
    vmr_params def;
    vmr_params_default(&def);
    int n = 0;
    const vmr_param *t = vmr_params_table(&n);
    PyObject *parts = PyList_New(0);
    for (int i = 0; parts && i < n; i++) {
        char name[128], a[2048], b[2048];
        snprintf(name, sizeof name, "%s.%s", t[i].section, t[i].key);
        vmr_param_get_text(&t[i], &self->p, a, sizeof a);
        vmr_param_get_text(&t[i], &def, b, sizeof b);
        if (strcmp(a, b) != 0) {
            PyObject *v = param_value_obj(&t[i], &self->p);
            PyObject *s = v ? PyUnicode_FromFormat("'%s': %R", name, v) : NULL;
            Py_XDECREF(v);
            if (!s || PyList_Append(parts, s) < 0)
                Py_CLEAR(parts);
            Py_XDECREF(s);
        }
    }
    if (!parts)
        return NULL;
    PyObject *sep = PyUnicode_FromString(", ");
    PyObject *j = sep ? PyUnicode_Join(sep, parts) : NULL;
    Py_XDECREF(sep);
    Py_DECREF(parts);
    if (!j)
        return NULL;
    PyObject *r = PyUnicode_FromFormat("vmrheo.Params({%U})", j);
    Py_DECREF(j);
    return r;
}

static PyObject *Params_richcompare(PyObject *a, PyObject *b, int op)
{
    if ((op != Py_EQ && op != Py_NE) || !PyObject_TypeCheck(b, &ParamsType))
        Py_RETURN_NOTIMPLEMENTED;
    PyObject *da = Params_to_dict((ParamsObject *)a, NULL), *db = Params_to_dict((ParamsObject *)b, NULL);
    PyObject *r = da && db ? PyObject_RichCompare(da, db, op) : NULL;
    Py_XDECREF(da);
    Py_XDECREF(db);
    return r;
}

static PyMethodDef Params_methods[] = {
    {"keys", (PyCFunction)Params_keys, METH_NOARGS, "keys()\n\nEvery parameter name 'section.key', in table order."},
    {"to_dict", (PyCFunction)Params_to_dict, METH_NOARGS,
     "to_dict()\n\nEvery parameter as a dict of typed values (int, float, list of float, str)."},
    {"text", (PyCFunction)Params_text, METH_O,
     "text(key)\n\nThe value of key as the library writes it (shortest round-trip text)."},
    {"to_ini", (PyCFunction)Params_to_ini, METH_NOARGS,
     "to_ini()\n\nEvery key as INI text (str), readable by the CLI (vmrheo run FILE) and by from_ini;\n"
     "the program keys of from_ini follow, by section."},
    {"check", (PyCFunction)Params_check_m, METH_NOARGS,
     "check()\n\nThe checks between keys (vmr_params_check); ValueError naming the key."},
    {"describe", (PyCFunction)Params_describe, METH_O | METH_CLASS,
     "describe(key)\n\nThe table's descriptor of key: type, default, range, unit, doc."},
    {"from_ini", (PyCFunction)(void (*)(void))Params_from_ini, METH_VARARGS | METH_KEYWORDS | METH_CLASS,
     "from_ini(path, overrides=None)\n\nParameters from an INI file as the CLI reads it (docs/config.md)."},
    {"copy", (PyCFunction)Params_copy, METH_NOARGS, "copy()\n\nAn independent copy."},
    {"__reduce__", (PyCFunction)Params_reduce, METH_NOARGS, NULL},
    {"__setstate__", (PyCFunction)Params_setstate, METH_O, NULL},
    {NULL}};

static PyMemberDef Params_members[] = {
    {"program", T_OBJECT, offsetof(ParamsObject, program), READONLY,
     "The program's keys read by from_ini ([prepare], [run], [flowcurve], [relax], [observe], [sweep], [oscillate], "
     "[creep], [startup], [step_strain], [reversal]) as text."},
    {NULL}};

static PyTypeObject ParamsType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "vmrheo.Params",
    .tp_basicsize = sizeof(ParamsObject),
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_BASETYPE,
    .tp_doc = "Params(mapping=None, **kw)\n\n"
              "The parameters of a simulation: the library's table (docs/config.md), keys 'section.key'.\n\n"
              "Parameters\n----------\nmapping : dict or Params, optional\n    'section.key' -> value "
              "(int, float, str, bool, list of numbers).\n**kw\n    more keys (Params(**{'dynamics.T': 2e-4})).\n\n"
              "Raises\n------\nValueError\n    an unknown key or a bad value, naming the key (the CLI's "
              "message).",
    .tp_new = Params_new,
    .tp_init = (initproc)Params_init,
    .tp_dealloc = (destructor)Params_dealloc,
    .tp_as_mapping = &Params_as_mapping,
    .tp_as_sequence = &Params_as_sequence,
    .tp_iter = (getiterfunc)Params_iter,
    .tp_methods = Params_methods,
    .tp_members = Params_members,
    .tp_repr = (reprfunc)Params_repr,
    .tp_richcompare = Params_richcompare,
};

/* A vmr_params from a Params or a mapping (new values checked). */
static int params_from_obj(PyObject *o, vmr_params *p)
{
    if (PyObject_TypeCheck(o, &ParamsType)) {
        *p = ((ParamsObject *)o)->p;
        return params_check(p);
    }
    if (o == Py_None) {
        vmr_params_default(p);
        return 0;
    }
    if (!PyMapping_Check(o)) {
        PyErr_SetString(PyExc_TypeError, "params: a vmrheo.Params or a dict");
        return -1;
    }
    PyObject *po = PyObject_CallOneArg((PyObject *)&ParamsType, o);
    if (!po)
        return -1;
    *p = ((ParamsObject *)po)->p;
    Py_DECREF(po);
    return 0;
}

static PyObject *params_obj(const vmr_params *p)
{
    ParamsObject *o = (ParamsObject *)Params_new(&ParamsType, NULL, NULL);
    if (o)
        o->p = *p;
    return (PyObject *)o;
}

/* ------------------------------------------------------- option helpers */

/* Options dicts: pop a typed value if present. 0: absent or set; -1 error. */
static int opt_double(PyObject *d, const char *k, double *out)
{
    if (!d)
        return 0;
    PyObject *v = PyDict_GetItemString(d, k);
    if (!v || v == Py_None)
        return 0;
    double x = PyFloat_AsDouble(v);
    if (x == -1.0 && PyErr_Occurred()) {
        PyErr_Format(PyExc_ValueError, "%s: not a number", k);
        return -1;
    }
    *out = x;
    return 0;
}

static int opt_long(PyObject *d, const char *k, long *out)
{
    if (!d)
        return 0;
    PyObject *v = PyDict_GetItemString(d, k);
    if (!v || v == Py_None)
        return 0;
    long x = PyLong_AsLong(v);
    if (x == -1 && PyErr_Occurred()) {
        PyErr_Format(PyExc_ValueError, "%s: not an integer", k);
        return -1;
    }
    *out = x;
    return 0;
}

static int opt_int(PyObject *d, const char *k, int *out)
{
    long x = *out;
    if (opt_long(d, k, &x) < 0)
        return -1;
    if (x < INT_MIN || x > INT_MAX) {
        PyErr_Format(PyExc_ValueError, "%s: out of range", k);
        return -1;
    }
    *out = (int)x;
    return 0;
}

/* A string option mapped through names -> values. */
static int opt_choice(PyObject *d, const char *k, const char *const *names, const int *values, int *out)
{
    if (!d)
        return 0;
    PyObject *v = PyDict_GetItemString(d, k);
    if (!v || v == Py_None)
        return 0;
    const char *s = PyUnicode_Check(v) ? PyUnicode_AsUTF8(v) : NULL;
    for (int i = 0; s && names[i]; i++)
        if (strcmp(s, names[i]) == 0) {
            *out = values[i];
            return 0;
        }
    PyObject *all = PyUnicode_FromString("");
    for (int i = 0; all && names[i]; i++) {
        PyObject *n = PyUnicode_FromFormat("%U%s%s", all, i ? ", " : "", names[i]);
        Py_SETREF(all, n);
    }
    if (all)
        PyErr_Format(PyExc_ValueError, "%s: %R is not one of %U", k, v, all);
    Py_XDECREF(all);
    return -1;
}

/* Refuse option names a function does not know (a typo must not pass). */
static int opt_known(PyObject *d, const char *const *known, const char *fn)
{
    if (!d)
        return 0;
    PyObject *k, *v;
    Py_ssize_t pos = 0;
    while (PyDict_Next(d, &pos, &k, &v)) {
        const char *s = PyUnicode_AsUTF8(k);
        int ok = 0;
        for (int i = 0; s && known[i]; i++)
            ok |= strcmp(s, known[i]) == 0;
        if (!ok) {
            PyErr_Format(PyExc_TypeError, "%s() got an unexpected keyword argument %R", fn, k);
            return -1;
        }
    }
    return 0;
}

/* The [prepare] keys: Params.program text first, then the call's options. */
#define PREPARE_KEYS "T_hot", "time_hot", "force_tol", "max_iter", "minimizer", "t1_max_per_edge", "t1_rounds", "allow_unconverged"

static int program_double(PyObject *program, const char *key, double *out)
{
    PyObject *v = program ? PyDict_GetItemString(program, key) : NULL;
    if (!v)
        return 0;
    const char *s = PyUnicode_AsUTF8(v);
    char *end;
    double x = s ? strtod(s, &end) : 0;
    if (!s || end == s) {
        PyErr_Format(PyExc_ValueError, "%s: '%s' is not a number", key, s ? s : "?");
        return -1;
    }
    *out = x;
    return 0;
}

static int prepare_opts_from(PyObject *program, PyObject *opts, vmr_prepare_opts *po, int *allow_unconverged)
{
    vmr_prepare_opts_default(po);
    double x;
    long l;
    int i;
    /* the program's [prepare] section of Params.from_ini */
    struct {
        const char *key;
        int kind;
    } keys[] = {{"prepare.T_hot", 0}, {"prepare.time_hot", 1}, {"prepare.force_tol", 2},
                {"prepare.max_iter", 3}, {"prepare.t1_max_per_edge", 4}, {"prepare.t1_rounds", 5},
                {"prepare.allow_unconverged", 6}};
    for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++) {
        x = NAN;
        if (program_double(program, keys[k].key, &x) < 0)
            return -1;
        if (isnan(x))
            continue;
        switch (keys[k].kind) {
        case 0: po->T_hot = x; break;
        case 1: po->time_hot = x; break;
        case 2: po->minimize.ftol = x; break;
        case 3: po->minimize.max_iter = (long)x; break;
        case 4: po->minimize.t1_max_per_edge = (int)x; break;
        case 5: po->minimize.t1_rounds = (int)x; break;
        case 6: *allow_unconverged = x != 0; break;
        }
    }
    PyObject *m = program ? PyDict_GetItemString(program, "prepare.minimizer") : NULL;
    if (m) {
        const char *s = PyUnicode_AsUTF8(m);
        if (s && strcmp(s, "fire2") == 0)
            po->minimize.algorithm = VMR_MIN_FIRE2;
    }
    /* the call's options */
    if (opt_double(opts, "T_hot", &po->T_hot) < 0 || opt_double(opts, "time_hot", &po->time_hot) < 0 ||
        opt_double(opts, "force_tol", &po->minimize.ftol) < 0)
        return -1;
    l = po->minimize.max_iter;
    if (opt_long(opts, "max_iter", &l) < 0)
        return -1;
    po->minimize.max_iter = l;
    if (opt_int(opts, "t1_max_per_edge", &po->minimize.t1_max_per_edge) < 0 ||
        opt_int(opts, "t1_rounds", &po->minimize.t1_rounds) < 0)
        return -1;
    i = *allow_unconverged;
    if (opt_int(opts, "allow_unconverged", &i) < 0)
        return -1;
    *allow_unconverged = i;
    static const char *const mins[] = {"fire", "fire2", NULL};
    static const int minv[] = {VMR_MIN_FIRE, VMR_MIN_FIRE2};
    if (opt_choice(opts, "minimizer", mins, minv, &po->minimize.algorithm) < 0)
        return -1;
    if (!(po->T_hot >= 0) || !(po->time_hot >= 0) || !(po->minimize.ftol > 0) || po->minimize.max_iter < 1) {
        PyErr_SetString(PyExc_ValueError,
                        "prepare: T_hot and time_hot must be >= 0, force_tol > 0, max_iter >= 1");
        return -1;
    }
    return 0;
}

static PyObject *prep_stats_dict(const vmr_prepare_stats *st)
{
    return Py_BuildValue("{s:l,s:l,s:O,s:d,s:d,s:d,s:l,s:l,s:l,s:i,s:i,s:i,s:d,s:s,s:s}", "hot_steps",
                         st->hot_steps, "fire_iterations", st->fire_iterations, "converged",
                         st->converged ? Py_True : Py_False, "max_force", st->max_force, "max_force_vertex",
                         st->max_force_vertex, "energy", st->energy, "t1_events", st->t1_events,
                         "fire_t1_events", st->fire_t1_events, "fire_t1_refused", st->fire_t1_refused,
                         "fire_rounds", st->fire_rounds, "short_edges", st->short_edges, "fourfold_vertices",
                         st->fourfold, "wall_seconds", st->wall, "phase", st->phase ? st->phase : "",
                         "noconv_detail", st->noconv_detail);
}

/* The preparation protocol without the GIL; 0 or -1 with the exception set. */
static int run_prepare(const vmr_params *p, PyObject *program, PyObject *opts, vmr_sim **out,
                       vmr_prepare_stats *st)
{
    vmr_prepare_opts po;
    int allow = 0;
    if (prepare_opts_from(program, opts, &po, &allow) < 0)
        return -1;
    nogil g;
    po.stop = stop_poll;
    po.stop_user = &g;
    memset(st, 0, sizeof *st);
    nogil_begin(&g);
    int s = vmr_prepare(p, &po, out, st);
    nogil_end(&g);
    if (s == VMR_ERR_INTERRUPTED) {
        interrupted(&g, "prepare");
        return -1;
    }
    if (s) {
        char ctx[128];
        snprintf(ctx, sizeof ctx, "prepare (%s)", st->phase ? st->phase : "?");
        raise_status(s, ctx);
        return -1;
    }
    if (!st->converged && !allow) {
        vmr_sim_free(out);
        PyErr_Format(PyExc_RuntimeError,
                     "prepare: the minimisation did not converge (%s; max|F| = %.3g); raise max_iter, or pass "
                     "allow_unconverged=1 to go on with it flagged",
                     st->noconv_detail, st->max_force);
        return -1;
    }
    return 0;
}

/* -------------------------------------------------------------- Simulation */

typedef struct {
    PyObject_HEAD
    vmr_sim *s;
    int busy;          /* a call without the GIL is running on s */
    PyObject *program; /* the program keys of the Params it was made from (prepare's defaults), or NULL */
    /* a capsule owning s: the base of the zero-copy views, so that a view
     * keeps the state it shows alive, also after prepare() or a resume
     * replaced the Simulation's state (the view then shows the old one) */
    PyObject *holder;
} SimObject;

static void holder_free(PyObject *cap)
{
    vmr_sim *s = PyCapsule_GetPointer(cap, "vmrheo._core.state");
    vmr_sim_free(&s);
}

/* Make s the state of self (s is owned by self from now on, also on failure). */
static int sim_set(SimObject *self, vmr_sim *s)
{
    PyObject *cap = NULL;
    if (s && !(cap = PyCapsule_New(s, "vmrheo._core.state", holder_free))) {
        vmr_sim_free(&s);
        return -1;
    }
    Py_XSETREF(self->holder, cap);
    self->s = s;
    return 0;
}

static PyTypeObject SimType;

static int sim_ready(SimObject *self)
{
    if (!self->s) {
        PyErr_SetString(PyExc_RuntimeError, "the Simulation has no state (create it with Simulation(params) or "
                                            "Simulation.load(path))");
        return -1;
    }
    if (self->busy) {
        PyErr_SetString(PyExc_RuntimeError, "the Simulation is running in another thread");
        return -1;
    }
    return 0;
}

static int Sim_init(SimObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"params", NULL};
    PyObject *po = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|O:Simulation", kwlist, &po))
        return -1;
    if (self->busy) {
        PyErr_SetString(PyExc_RuntimeError, "the Simulation is running in another thread");
        return -1;
    }
    if (po == Py_None)
        return 0; /* an empty Simulation (Simulation.load fills it) */
    vmr_params p;
    if (params_from_obj(po, &p) < 0)
        return -1;
    vmr_sim *s = NULL;
    int st;
    Py_BEGIN_ALLOW_THREADS
    st = vmr_sim_create(&p, &s);
    Py_END_ALLOW_THREADS
    if (st) {
        raise_status(st, "Simulation");
        return -1;
    }
    if (sim_set(self, s) < 0)
        return -1;
    Py_CLEAR(self->program);
    if (PyObject_TypeCheck(po, &ParamsType))
        self->program = PyDict_Copy(((ParamsObject *)po)->program);
    return 0;
}

static void Sim_dealloc(SimObject *self)
{
    Py_CLEAR(self->program);
    Py_CLEAR(self->holder); /* frees the state unless a view still holds it */
    self->s = NULL;
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static PyObject *sim_wrap(PyTypeObject *type, vmr_sim *s)
{
    SimObject *o = (SimObject *)PyObject_CallNoArgs((PyObject *)type);
    if (!o) {
        vmr_sim_free(&s);
        return NULL;
    }
    if (sim_set(o, s) < 0) {
        Py_DECREF(o);
        return NULL;
    }
    return (PyObject *)o;
}

static PyObject *Sim_prepare(SimObject *self, PyObject *args, PyObject *kw)
{
    static const char *const known[] = {"params", PREPARE_KEYS, NULL};
    if (PyTuple_GET_SIZE(args) > 1) {
        PyErr_SetString(PyExc_TypeError, "prepare(params=None, **options)");
        return NULL;
    }
    if (opt_known(kw, known, "prepare") < 0)
        return NULL;
    if (!self->s) {
        PyErr_SetString(PyExc_RuntimeError, "prepare: the Simulation has no parameters");
        return NULL;
    }
    if (sim_ready(self) < 0)
        return NULL;
    PyObject *po = PyTuple_GET_SIZE(args) ? PyTuple_GET_ITEM(args, 0) : kw ? PyDict_GetItemString(kw, "params") : NULL;
    vmr_params p = *vmr_sim_params(self->s);
    PyObject *program = self->program;
    if (po && po != Py_None) {
        program = NULL;
        if (params_from_obj(po, &p) < 0)
            return NULL;
        if (PyObject_TypeCheck(po, &ParamsType))
            program = ((ParamsObject *)po)->program;
    }
    vmr_sim *out = NULL;
    vmr_prepare_stats st;
    self->busy = 1;
    int r = run_prepare(&p, program, kw, &out, &st);
    self->busy = 0;
    if (r < 0)
        return NULL;
    if (sim_set(self, out) < 0)
        return NULL;
    return prep_stats_dict(&st);
}

/* Step n times without the GIL (chunks polled for signals). */
static PyObject *sim_run_steps(SimObject *self, long n)
{
    nogil g;
    self->busy = 1;
    vmr_sim_set_stop_callback(self->s, stop_poll, &g);
    nogil_begin(&g);
    int st = vmr_sim_run(self->s, n);
    nogil_end(&g);
    vmr_sim_set_stop_callback(self->s, NULL, NULL);
    self->busy = 0;
    if (st == VMR_ERR_INTERRUPTED)
        return interrupted(&g, "run");
    if (st)
        return raise_status(st, "run");
    Py_RETURN_NONE;
}

static PyObject *Sim_step(SimObject *self, PyObject *args)
{
    long n = 1;
    if (!PyArg_ParseTuple(args, "|l:step", &n))
        return NULL;
    if (sim_ready(self) < 0)
        return NULL;
    if (n < 0) {
        PyErr_SetString(PyExc_ValueError, "step: n must be >= 0");
        return NULL;
    }
    if (n <= 8) {
        /* short calls keep the GIL: the cost of a call is the point here */
        for (long i = 0; i < n; i++) {
            int st = vmr_sim_step(self->s);
            if (st)
                return raise_status(st, "step");
        }
        Py_RETURN_NONE;
    }
    return sim_run_steps(self, n);
}

static PyObject *Sim_run(SimObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"steps", "strain", "time", NULL};
    PyObject *ost = Py_None, *ostrain = Py_None, *otime = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|OOO:run", kwlist, &ost, &ostrain, &otime))
        return NULL;
    if (sim_ready(self) < 0)
        return NULL;
    long steps = -1;
    double strain = -1, time = -1;
    if (ost != Py_None && ((steps = PyLong_AsLong(ost)) == -1 && PyErr_Occurred()))
        return NULL;
    if (ostrain != Py_None && ((strain = PyFloat_AsDouble(ostrain)) == -1 && PyErr_Occurred()))
        return NULL;
    if (otime != Py_None && ((time = PyFloat_AsDouble(otime)) == -1 && PyErr_Occurred()))
        return NULL;
    if (ost == Py_None && ostrain == Py_None && otime == Py_None) {
        PyErr_SetString(PyExc_ValueError, "run: give steps, strain or time");
        return NULL;
    }
    if ((ost != Py_None && steps < 0) || (ostrain != Py_None && !(strain >= 0)) ||
        (otime != Py_None && !(time >= 0))) {
        PyErr_SetString(PyExc_ValueError, "run: steps, strain and time must be >= 0");
        return NULL;
    }
    const vmr_params *p = vmr_sim_params(self->s);
    if (otime != Py_None) {
        long n = (long)llround(time / p->dt);
        if (steps < 0 || n < steps)
            steps = n;
    }
    if (ostrain == Py_None)
        return sim_run_steps(self, steps);
    if (p->shear_mode == VMR_SHEAR_RATE && p->rate == 0 && steps < 0 && strain > 0) {
        PyErr_SetString(PyExc_ValueError, "run: strain never grows at shear.rate = 0 (give steps or time)");
        return NULL;
    }
    /* by strain, as the segment's stop rule: |strain - strain0| >= strain (1 - 1e-9) */
    nogil g;
    double s0 = vmr_sim_strain(self->s);
    int st = 0;
    self->busy = 1;
    nogil_begin(&g);
    for (long k = 0; steps < 0 || k < steps; k++) {
        if (fabs(vmr_sim_strain(self->s) - s0) >= strain * (1 - 1e-9))
            break;
        if (stop_poll(&g)) {
            st = VMR_ERR_INTERRUPTED;
            break;
        }
        if ((st = vmr_sim_step(self->s)) != 0)
            break;
    }
    nogil_end(&g);
    self->busy = 0;
    if (st == VMR_ERR_INTERRUPTED)
        return interrupted(&g, "run");
    if (st)
        return raise_status(st, "run");
    Py_RETURN_NONE;
}

static int conv_arg(PyObject *o, int *out)
{
    const char *s = o && o != Py_None ? PyUnicode_AsUTF8(o) : NULL;
    if (!o || o == Py_None) {
        *out = -1;
        return 0;
    }
    if (s && strcmp(s, "paper") == 0)
        *out = VMR_STRESS_PAPER;
    else if (s && strcmp(s, "virial") == 0)
        *out = VMR_STRESS_VIRIAL;
    else {
        PyErr_Format(PyExc_ValueError, "convention: %R is not one of paper, virial", o);
        return -1;
    }
    return 0;
}

static PyObject *Sim_stress(SimObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"convention", NULL};
    PyObject *co = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|O:stress", kwlist, &co))
        return NULL;
    int c = VMR_STRESS_PAPER;
    if (co && conv_arg(co, &c) < 0)
        return NULL;
    if (c < 0)
        c = VMR_STRESS_PAPER;
    if (sim_ready(self) < 0)
        return NULL;
    double sg[3];
    vmr_sim_stress(self->s, c, sg);
    return Py_BuildValue("{s:d,s:d,s:d}", "xx", sg[0], "yy", sg[2], "xy", sg[1]);
}

static PyObject *Sim_cell_stress(SimObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"convention", NULL};
    PyObject *co = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|O:cell_stress", kwlist, &co))
        return NULL;
    int c = VMR_STRESS_PAPER;
    if (co && conv_arg(co, &c) < 0)
        return NULL;
    if (c < 0)
        c = VMR_STRESS_PAPER;
    if (sim_ready(self) < 0)
        return NULL;
    npy_intp dims[2] = {vmr_sim_ncells(self->s), 3};
    PyArrayObject *a = (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_DOUBLE);
    if (!a)
        return NULL;
    vmr_sim_cell_stress(self->s, c, (double *)PyArray_DATA(a));
    return (PyObject *)a;
}

/* A read-only NumPy view of n doubles at data, kept alive by owner. */
static PyObject *view_of(PyObject *owner, const double *data, npy_intp n)
{
    PyObject *a = PyArray_New(&PyArray_Type, 1, &n, NPY_DOUBLE, NULL, (void *)data, 0, NPY_ARRAY_C_CONTIGUOUS, NULL);
    if (!a)
        return NULL;
    PyArray_CLEARFLAGS((PyArrayObject *)a, NPY_ARRAY_WRITEABLE);
    Py_INCREF(owner);
    if (PyArray_SetBaseObject((PyArrayObject *)a, owner) < 0) {
        Py_DECREF(a);
        return NULL;
    }
    return a;
}

static PyObject *Sim_get_positions(SimObject *self, void *c)
{
    if (sim_ready(self) < 0)
        return NULL;
    int nv = vmr_sim_nverts(self->s);
    npy_intp dims[2] = {nv, 2};
    PyArrayObject *a = (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_DOUBLE);
    if (!a)
        return NULL;
    double *d = PyArray_DATA(a);
    const double *x = vmr_sim_x(self->s), *y = vmr_sim_y(self->s);
    for (int i = 0; i < nv; i++) {
        d[2 * i] = x[i];
        d[2 * i + 1] = y[i];
    }
    return (PyObject *)a;
}

static PyObject *Sim_get_x(SimObject *self, void *c)
{
    if (sim_ready(self) < 0)
        return NULL;
    return view_of(self->holder, c ? vmr_sim_y(self->s) : vmr_sim_x(self->s), vmr_sim_nverts(self->s));
}

static PyObject *Sim_get_edges(SimObject *self, void *c)
{
    if (sim_ready(self) < 0)
        return NULL;
    vmr_geometry g;
    vmr_sim_geometry(self->s, &g);
    npy_intp dims[2] = {g.ne, 2};
    PyArrayObject *a = (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_INTP);
    if (!a)
        return NULL;
    npy_intp *d = PyArray_DATA(a);
    for (int e = 0; e < g.ne; e++) {
        d[2 * e] = g.ea[e];
        d[2 * e + 1] = g.eb[e];
    }
    return (PyObject *)a;
}

static PyObject *Sim_get_cells(SimObject *self, void *c)
{
    if (sim_ready(self) < 0)
        return NULL;
    vmr_geometry g;
    vmr_sim_geometry(self->s, &g);
    PyObject *l = PyList_New(g.nc);
    for (int ci = 0; l && ci < g.nc; ci++) {
        npy_intp n = g.cn[ci];
        PyArrayObject *a = (PyArrayObject *)PyArray_SimpleNew(1, &n, NPY_INTP);
        if (!a) {
            Py_CLEAR(l);
            break;
        }
        npy_intp *d = PyArray_DATA(a);
        for (int k = 0; k < n; k++) {
            int e = g.cse[ci * VMR_MAX_SIDES + k];
            d[k] = g.css[ci * VMR_MAX_SIDES + k] > 0 ? g.ea[e] : g.eb[e];
        }
        PyList_SET_ITEM(l, ci, (PyObject *)a);
    }
    return l;
}

static PyObject *Sim_cell_polygons(SimObject *self, PyObject *noargs)
{
    if (sim_ready(self) < 0)
        return NULL;
    int nc = vmr_sim_ncells(self->s);
    PyObject *l = PyList_New(nc);
    double px[VMR_MAX_SIDES], py[VMR_MAX_SIDES];
    for (int ci = 0; l && ci < nc; ci++) {
        int k = vmr_sim_cell_polygon(self->s, ci, px, py, VMR_MAX_SIDES);
        npy_intp dims[2] = {k, 2};
        PyArrayObject *a = (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_DOUBLE);
        if (!a) {
            Py_CLEAR(l);
            break;
        }
        double *d = PyArray_DATA(a);
        for (int i = 0; i < k; i++) {
            d[2 * i] = px[i];
            d[2 * i + 1] = py[i];
        }
        PyList_SET_ITEM(l, ci, (PyObject *)a);
    }
    return l;
}

static PyObject *Sim_cell_fields(SimObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"perimeter_threshold", "stress_threshold", "stress_measure", "convention", NULL};
    vmr_class_opts co;
    vmr_class_opts_default(&co);
    PyObject *meas = NULL, *conv = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|ddOO:cell_fields", kwlist, &co.perimeter_threshold,
                                     &co.stress_threshold, &meas, &conv))
        return NULL;
    if (sim_ready(self) < 0)
        return NULL;
    if (meas && meas != Py_None) {
        static const char *const names[] = {"sigma_xy", "shear_magnitude", "deviatoric_norm", NULL};
        static const int vals[] = {VMR_CLASS_SIGMA_XY, VMR_CLASS_SHEAR_MAGNITUDE, VMR_CLASS_DEVIATORIC_NORM};
        PyObject *d = Py_BuildValue("{s:O}", "stress_measure", meas);
        int r = d ? opt_choice(d, "stress_measure", names, vals, &co.stress_measure) : -1;
        Py_XDECREF(d);
        if (r < 0)
            return NULL;
    }
    if (conv) {
        int c;
        if (conv_arg(conv, &c) < 0)
            return NULL;
        if (c >= 0)
            co.stress_convention = c;
    }
    int nc = vmr_sim_ncells(self->s);
    PyObject *d = PyDict_New();
    npy_intp n = nc;
    for (int i = 0; d; i++) {
        const char *name = vmr_sim_cell_field_name(self->s, i);
        if (!name)
            break;
        PyArrayObject *a = (PyArrayObject *)PyArray_SimpleNew(1, &n, NPY_DOUBLE);
        if (!a) {
            Py_CLEAR(d);
            break;
        }
        int st = vmr_sim_cell_field(self->s, name, &co, PyArray_DATA(a));
        if (st) {
            Py_DECREF(a);
            Py_CLEAR(d);
            return raise_status(st, name);
        }
        if (PyDict_SetItemString(d, name, (PyObject *)a) < 0)
            Py_CLEAR(d);
        Py_DECREF(a);
    }
    return d;
}

static PyObject *Sim_observe(SimObject *self, PyObject *noargs)
{
    if (sim_ready(self) < 0)
        return NULL;
    vmr_observables o;
    vmr_sim_observe(self->s, &o);
    return Py_BuildValue("{s:d,s:d,s:d,s:d,s:d,s:d,s:d}", "sigma_xx", o.sigma_xx, "sigma_xy", o.sigma_xy, "sigma_yy",
                         o.sigma_yy, "energy", o.energy, "mean_shape_index", o.mean_shape_index, "mean_area",
                         o.mean_area, "total_area", o.total_area);
}

static PyObject *Sim_save(SimObject *self, PyObject *arg)
{
    PyObject *path;
    if (!PyUnicode_FSConverter(arg, &path))
        return NULL;
    if (sim_ready(self) < 0) {
        Py_DECREF(path);
        return NULL;
    }
    int st;
    Py_BEGIN_ALLOW_THREADS
    st = vmr_sim_save(self->s, PyBytes_AS_STRING(path));
    Py_END_ALLOW_THREADS
    PyObject *r = st ? raise_status(st, "save") : Py_NewRef(Py_None);
    Py_DECREF(path);
    return r;
}

static PyObject *Sim_load(PyObject *cls, PyObject *arg)
{
    PyObject *path;
    if (!PyUnicode_FSConverter(arg, &path))
        return NULL;
    const char *fn = PyBytes_AS_STRING(path);
    vmr_sim *s = NULL;
    int st;
    int isdir = 0;
    {
        PyObject *osp = PyImport_ImportModule("os.path");
        PyObject *r = osp ? PyObject_CallMethod(osp, "isdir", "O", path) : NULL;
        isdir = r == Py_True;
        Py_XDECREF(r);
        Py_XDECREF(osp);
        PyErr_Clear();
    }
    Py_BEGIN_ALLOW_THREADS
    st = isdir ? vmr_segment_load_checkpoint(fn, &s, NULL, NULL) : vmr_sim_load(fn, &s);
    Py_END_ALLOW_THREADS
    Py_DECREF(path);
    if (st)
        return raise_status(st, "load");
    return sim_wrap((PyTypeObject *)cls, s);
}

/* write_vtp(path, fields=None): VTK PolyData (export.h); fields a dict
 * name -> n_cells values, or a list of the library's cell field names */
static PyObject *Sim_write_vtp(SimObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"path", "fields", NULL};
    PyObject *path, *fo = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O&|O:write_vtp", kwlist, PyUnicode_FSConverter, &path, &fo))
        return NULL;
    PyObject *ret = NULL, *names = NULL, *arrays = PyList_New(0);
    vmr_field *f = NULL;
    if (!arrays || sim_ready(self) < 0)
        goto out;
    npy_intp nc = vmr_sim_ncells(self->s);
    Py_ssize_t n = 0;
    if (fo != Py_None) {
        names = PyDict_Check(fo) ? PyDict_Keys(fo) : PySequence_List(fo);
        if (!names)
            goto out;
        n = PyList_GET_SIZE(names);
        f = calloc((size_t)(n ? n : 1), sizeof *f);
        if (!f) {
            PyErr_NoMemory();
            goto out;
        }
        vmr_class_opts co;
        vmr_class_opts_default(&co);
        for (Py_ssize_t i = 0; i < n; i++) {
            PyObject *k = PyList_GET_ITEM(names, i);
            const char *name = PyUnicode_Check(k) ? PyUnicode_AsUTF8(k) : NULL;
            if (!name) {
                if (!PyErr_Occurred())
                    PyErr_SetString(PyExc_TypeError, "fields: names are strings");
                goto out;
            }
            PyArrayObject *a;
            if (PyDict_Check(fo)) {
                a = (PyArrayObject *)PyArray_FROMANY(PyDict_GetItem(fo, k), NPY_DOUBLE, 1, 1,
                                                     NPY_ARRAY_C_CONTIGUOUS | NPY_ARRAY_ALIGNED);
                if (a && PyArray_SIZE(a) != nc) {
                    PyErr_Format(PyExc_ValueError, "fields: %s has %zd values for %zd cells", name,
                                 (Py_ssize_t)PyArray_SIZE(a), (Py_ssize_t)nc);
                    Py_CLEAR(a);
                }
            } else {
                a = (PyArrayObject *)PyArray_SimpleNew(1, &nc, NPY_DOUBLE);
                int st = a ? vmr_sim_cell_field(self->s, name, &co, PyArray_DATA(a)) : 0;
                if (st) {
                    Py_CLEAR(a);
                    raise_status(st, "write_vtp");
                }
            }
            if (!a)
                goto out;
            PyList_Append(arrays, (PyObject *)a);
            Py_DECREF(a);
            f[i].name = name;
            f[i].data = PyArray_DATA(a);
        }
    }
    int st = vmr_sim_write_vtp(self->s, f, (int)n, PyBytes_AS_STRING(path));
    ret = st ? raise_status(st, "write_vtp") : Py_NewRef(Py_None);
out:
    free(f);
    Py_XDECREF(names);
    Py_XDECREF(arrays);
    Py_DECREF(path);
    return ret;
}

static PyObject *Sim_copy(SimObject *self, PyObject *noargs)
{
    if (sim_ready(self) < 0)
        return NULL;
    vmr_sim *s = NULL;
    int st = vmr_sim_copy(self->s, &s);
    if (st)
        return raise_status(st, "copy");
    return sim_wrap(Py_TYPE(self), s);
}

static PyObject *Sim_set_params(SimObject *self, PyObject *arg)
{
    if (sim_ready(self) < 0)
        return NULL;
    vmr_params p = *vmr_sim_params(self->s);
    if (PyObject_TypeCheck(arg, &ParamsType)) {
        if (params_from_obj(arg, &p) < 0)
            return NULL;
    } else {
        /* a dict of changes over the current parameters */
        PyObject *items = PyMapping_Items(arg);
        if (!items)
            return NULL;
        for (Py_ssize_t i = 0; i < PyList_GET_SIZE(items); i++) {
            PyObject *kv = PyList_GET_ITEM(items, i);
            if (params_set_obj(&p, PyTuple_GET_ITEM(kv, 0), PyTuple_GET_ITEM(kv, 1)) < 0) {
                Py_DECREF(items);
                return NULL;
            }
        }
        Py_DECREF(items);
        if (params_check(&p) < 0)
            return NULL;
    }
    int st = vmr_sim_set_params(self->s, &p);
    if (st)
        return raise_status(st, "set_params");
    Py_RETURN_NONE;
}

static PyObject *Sim_start_run(SimObject *self, PyObject *args)
{
    PyObject *po = Py_None;
    if (!PyArg_ParseTuple(args, "|O:start_run", &po))
        return NULL;
    if (sim_ready(self) < 0)
        return NULL;
    vmr_params p = *vmr_sim_params(self->s);
    if (po != Py_None && params_from_obj(po, &p) < 0)
        return NULL;
    int st = vmr_prepare_start_run(self->s, &p);
    if (st)
        return raise_status(st, "start_run");
    Py_RETURN_NONE;
}

static PyObject *Sim_minimize(SimObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"ftol", "max_iter", "algorithm", NULL};
    vmr_minimize_opts o;
    vmr_minimize_opts_default(&o);
    const char *alg = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|dls:minimize", kwlist, &o.ftol, &o.max_iter, &alg))
        return NULL;
    if (alg && strcmp(alg, "fire2") == 0)
        o.algorithm = VMR_MIN_FIRE2;
    else if (alg && strcmp(alg, "fire") != 0) {
        PyErr_Format(PyExc_ValueError, "algorithm: '%s' is not one of fire, fire2", alg);
        return NULL;
    }
    if (sim_ready(self) < 0)
        return NULL;
    vmr_minimize_stats ms;
    memset(&ms, 0, sizeof ms);
    nogil g;
    self->busy = 1;
    vmr_sim_set_stop_callback(self->s, stop_poll, &g);
    nogil_begin(&g);
    int st = vmr_sim_minimize_opts(self->s, &o, &ms);
    nogil_end(&g);
    vmr_sim_set_stop_callback(self->s, NULL, NULL);
    self->busy = 0;
    if (st == VMR_ERR_INTERRUPTED)
        return interrupted(&g, "minimize");
    if (st && st != VMR_ERR_NOCONV)
        return raise_status(st, "minimize");
    return Py_BuildValue("{s:l,s:l,s:l,s:i,s:i,s:i,s:d,s:O}", "iterations", ms.iterations, "t1_events",
                         ms.t1_events, "t1_refused", ms.t1_refused, "rounds", ms.rounds, "short_edges",
                         ms.short_edges, "fourfold", ms.fourfold, "max_force", ms.max_force, "converged",
                         ms.converged ? Py_True : Py_False);
}

static PyObject *Sim_check(SimObject *self, PyObject *noargs)
{
    if (sim_ready(self) < 0)
        return NULL;
    int st = vmr_sim_check(self->s);
    if (st)
        return raise_status(st, "check");
    Py_RETURN_NONE;
}

static PyObject *Sim_forces(SimObject *self, PyObject *noargs)
{
    if (sim_ready(self) < 0)
        return NULL;
    int nv = vmr_sim_nverts(self->s);
    double *fx = malloc(sizeof(double) * (size_t)nv * 2);
    if (!fx)
        return PyErr_NoMemory();
    vmr_sim_forces(self->s, fx, fx + nv);
    npy_intp dims[2] = {nv, 2};
    PyArrayObject *a = (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_DOUBLE);
    if (a) {
        double *d = PyArray_DATA(a);
        for (int i = 0; i < nv; i++) {
            d[2 * i] = fx[i];
            d[2 * i + 1] = fx[nv + i];
        }
    }
    free(fx);
    return (PyObject *)a;
}

static PyObject *Sim_serialize(SimObject *self, PyObject *noargs)
{
    if (sim_ready(self) < 0)
        return NULL;
    unsigned char *buf = NULL;
    size_t len = 0;
    int st = vmr_sim_serialize(self->s, &buf, &len);
    if (st)
        return raise_status(st, "serialize");
    PyObject *b = PyBytes_FromStringAndSize((const char *)buf, (Py_ssize_t)len);
    free(buf);
    return b;
}

static PyObject *Sim_deserialize(PyObject *cls, PyObject *arg)
{
    Py_buffer b;
    if (PyObject_GetBuffer(arg, &b, PyBUF_SIMPLE) < 0)
        return NULL;
    vmr_sim *s = NULL;
    int st = vmr_sim_deserialize(b.buf, (size_t)b.len, &s);
    PyBuffer_Release(&b);
    if (st)
        return raise_status(st, "deserialize");
    return sim_wrap((PyTypeObject *)cls, s);
}

static PyObject *Sim_reduce(SimObject *self, PyObject *noargs)
{
    PyObject *b = Sim_serialize(self, NULL);
    if (!b)
        return NULL;
    PyObject *f = PyObject_GetAttrString((PyObject *)Py_TYPE(self), "deserialize");
    if (!f) {
        Py_DECREF(b);
        return NULL;
    }
    return Py_BuildValue("(N(N))", f, b);
}

/* A run segment in a directory: timeseries.csv, checkpoints, final.state
 * (segment.h). resume=True continues dir's checkpoint (self then receives it). */
static PyObject *Sim_run_segment(SimObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"out",         "steps",      "strain", "output_every", "checkpoint_every",
                             "checkpoint_wall", "check_every", "resume", "keep_checkpoints", NULL};
    PyObject *path;
    vmr_segment_opts so;
    vmr_segment_opts_default(&so);
    int resume = 0, keep = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O&|ldlldlpp:run_segment", kwlist, PyUnicode_FSConverter, &path,
                                     &so.steps, &so.strain, &so.output_every, &so.checkpoint_steps,
                                     &so.checkpoint_wall, &so.check_every, &resume, &keep))
        return NULL;
    so.keep_checkpoints = keep;
    if (!resume && sim_ready(self) < 0) {
        Py_DECREF(path);
        return NULL;
    }
    if (self->busy) {
        Py_DECREF(path);
        PyErr_SetString(PyExc_RuntimeError, "the Simulation is running in another thread");
        return NULL;
    }
    nogil g;
    so.stop = stop_poll;
    so.stop_user = &g;
    vmr_segment_result r;
    memset(&r, 0, sizeof r);
    vmr_sim *s = resume ? NULL : self->s;
    self->busy = 1;
    nogil_begin(&g);
    int st = vmr_segment_run(&s, PyBytes_AS_STRING(path), &so, resume, NULL, &r);
    nogil_end(&g);
    self->busy = 0;
    Py_DECREF(path);
    /* without resume the segment shears *s in place */
    if (resume && s && sim_set(self, s) < 0) {
        vmr_segment_result_free(&r);
        return NULL;
    }
    PyObject *res = NULL;
    if (st == VMR_ERR_INTERRUPTED)
        interrupted(&g, "run_segment");
    else if (st)
        raise_status(st, r.refused ? "run_segment (resume refused)" : "run_segment");
    else
        res = Py_BuildValue("{s:l,s:d,s:O,s:l,s:d,s:d}", "steps", r.steps, "wall_seconds", r.wall_dyn, "resumed",
                            r.resumed ? Py_True : Py_False, "step0", r.step0, "strain0", r.strain0, "time0",
                            r.time0);
    vmr_segment_result_free(&r);
    return res;
}

#define SIM_GETTER(name, expr)                                                                                    \
    static PyObject *Sim_get_##name(SimObject *self, void *c)                                                     \
    {                                                                                                             \
        if (sim_ready(self) < 0)                                                                                  \
            return NULL;                                                                                          \
        vmr_sim *s = self->s;                                                                                     \
        return expr;                                                                                              \
    }
SIM_GETTER(energy, PyFloat_FromDouble(vmr_sim_energy(s)))
SIM_GETTER(t1_count, PyLong_FromLong(vmr_sim_t1_count(s)))
SIM_GETTER(t1_refused, PyLong_FromLong(vmr_sim_t1_refused(s)))
SIM_GETTER(strain, PyFloat_FromDouble(vmr_sim_strain(s)))
SIM_GETTER(shear_rate, PyFloat_FromDouble(vmr_sim_shear_rate(s)))
SIM_GETTER(time, PyFloat_FromDouble(vmr_sim_time(s)))
SIM_GETTER(step_count, PyLong_FromLong(vmr_sim_step_count(s)))
SIM_GETTER(n_cells, PyLong_FromLong(vmr_sim_ncells(s)))
SIM_GETTER(n_vertices, PyLong_FromLong(vmr_sim_nverts(s)))
SIM_GETTER(n_edges, PyLong_FromLong(vmr_sim_nedges(s)))
SIM_GETTER(params, params_obj(vmr_sim_params(s)))
SIM_GETTER(integrator, PyUnicode_FromString(vmr_sim_integrator_name(s)))
SIM_GETTER(noise_stream, PyLong_FromUnsignedLong(vmr_sim_noise_stream(s)))
SIM_GETTER(max_force, PyFloat_FromDouble(vmr_sim_max_force(s)))

static PyObject *Sim_get_prep_status(SimObject *self, void *c)
{
    if (sim_ready(self) < 0)
        return NULL;
    int p = vmr_sim_prep_status(self->s);
    return PyUnicode_FromString(p == VMR_PREP_CONVERGED ? "converged" : p == VMR_PREP_UNCONVERGED ? "unconverged"
                                                                                                   : "unknown");
}

static PyObject *Sim_get_box(SimObject *self, void *c)
{
    if (sim_ready(self) < 0)
        return NULL;
    double Lx, Ly, off;
    vmr_sim_box(self->s, &Lx, &Ly, &off);
    return Py_BuildValue("{s:d,s:d,s:d}", "Lx", Lx, "Ly", Ly, "offset", off);
}

static PyObject *Sim_get_species(SimObject *self, void *c)
{
    if (sim_ready(self) < 0)
        return NULL;
    npy_intp n = vmr_sim_ncells(self->s);
    PyArrayObject *a = (PyArrayObject *)PyArray_SimpleNew(1, &n, NPY_INTP);
    if (!a)
        return NULL;
    npy_intp *d = PyArray_DATA(a);
    for (npy_intp i = 0; i < n; i++)
        d[i] = vmr_sim_cell_species(self->s, (int)i);
    return (PyObject *)a;
}

static PyObject *Sim_get_polarity(SimObject *self, void *c)
{
    if (sim_ready(self) < 0)
        return NULL;
    const double *p = vmr_sim_polarity(self->s);
    if (!p)
        Py_RETURN_NONE;
    return view_of(self->holder, p, vmr_sim_ncells(self->s));
}

static PyObject *Sim_get_force_terms(SimObject *self, void *c)
{
    if (sim_ready(self) < 0)
        return NULL;
    char buf[VMR_PARAMS_NAMES_SIZE];
    vmr_sim_force_terms(self->s, buf, sizeof buf);
    return PyUnicode_FromString(buf);
}

static PyObject *Sim_get_noise_stream_set(SimObject *self, PyObject *arg)
{
    unsigned long v = PyLong_AsUnsignedLong(arg);
    if (v == (unsigned long)-1 && PyErr_Occurred())
        return NULL;
    if (sim_ready(self) < 0)
        return NULL;
    int st = vmr_sim_set_noise_stream(self->s, (uint32_t)v);
    if (st)
        return raise_status(st, "set_noise_stream");
    Py_RETURN_NONE;
}

static PyGetSetDef Sim_getset[] = {
    {"positions", (getter)Sim_get_positions, NULL,
     "(n_vertices, 2) float64: vertex positions in the box (a copy: the library keeps x and y apart)", NULL},
    {"x", (getter)Sim_get_x, NULL, "(n_vertices,) float64: x of the vertices, a zero-copy read-only live view",
     NULL},
    {"y", (getter)Sim_get_x, NULL, "(n_vertices,) float64: y of the vertices, a zero-copy read-only live view",
     (void *)1},
    {"edges", (getter)Sim_get_edges, NULL, "(n_edges, 2) intp: the two vertices of each edge (a copy)", NULL},
    {"cells", (getter)Sim_get_cells, NULL, "list of intp arrays: the vertices of each cell, counter-clockwise (copies)",
     NULL},
    {"box", (getter)Sim_get_box, NULL, "dict Lx, Ly, offset: the Lees-Edwards box", NULL},
    {"energy", (getter)Sim_get_energy, NULL, "float: the energy of the current state", NULL},
    {"t1_count", (getter)Sim_get_t1_count, NULL, "int: T1 transitions since the clock was reset", NULL},
    {"t1_refused", (getter)Sim_get_t1_refused, NULL, "int: T1 flips refused since the clock was reset", NULL},
    {"strain", (getter)Sim_get_strain, NULL, "float: accumulated shear strain", NULL},
    {"shear_rate", (getter)Sim_get_shear_rate, NULL, "float: the current shear rate", NULL},
    {"time", (getter)Sim_get_time, NULL, "float: simulated time since the clock was reset", NULL},
    {"step_count", (getter)Sim_get_step_count, NULL, "int: steps since the clock was reset", NULL},
    {"n_cells", (getter)Sim_get_n_cells, NULL, "int: number of cells", NULL},
    {"n_vertices", (getter)Sim_get_n_vertices, NULL, "int: number of vertices", NULL},
    {"n_edges", (getter)Sim_get_n_edges, NULL, "int: number of edges", NULL},
    {"params", (getter)Sim_get_params, NULL, "Params: a copy of the simulation's parameters", NULL},
    {"integrator", (getter)Sim_get_integrator, NULL, "str: the integrator's name", NULL},
    {"force_terms", (getter)Sim_get_force_terms, NULL, "str: the active force terms, comma-separated", NULL},
    {"noise_stream", (getter)Sim_get_noise_stream, NULL, "int: the Philox stream of the thermal noise", NULL},
    {"max_force", (getter)Sim_get_max_force, NULL, "float: max |F| over the vertices", NULL},
    {"prep_status", (getter)Sim_get_prep_status, NULL, "str: converged, unconverged or unknown", NULL},
    {"species", (getter)Sim_get_species, NULL, "(n_cells,) intp: the species of each cell (a copy)", NULL},
    {"polarity", (getter)Sim_get_polarity, NULL,
     "(n_cells,) float64 or None: ABP polarity angles, a zero-copy read-only live view", NULL},
    {NULL}};

static PyMethodDef Sim_methods[] = {
    {"prepare", (PyCFunction)(void (*)(void))Sim_prepare, METH_VARARGS | METH_KEYWORDS,
     "prepare(params=None, **options)\n\nThe CLI's preparation protocol (vmr_prepare)."},
    {"step", (PyCFunction)Sim_step, METH_VARARGS, "step(n=1)\n\nAdvance by n steps of dynamics.dt (vmr_sim_step).\n\nParameters\n----------\nn : int\n    Steps, >= 0. Up to 8 keep the GIL (the cheapest call); more release it and stop at Ctrl-C.\n\nRaises\n------\nKeyboardInterrupt\n    Ctrl-C: stopped between two steps, the state consistent.\nRuntimeError\n    A blow-up or a broken geometry (the library's detail)."},
    {"run", (PyCFunction)(void (*)(void))Sim_run, METH_VARARGS | METH_KEYWORDS,
     "run(steps=None, strain=None, time=None)\n\nAdvance until the first of the given limits is reached.\n\nParameters\n----------\nsteps : int, optional\n    Number of steps.\nstrain : float, optional\n    Stop when |strain - strain at the call| >= strain (the segment's rule, segment.h).\ntime : float, optional\n    Simulated time: round(time / dynamics.dt) steps.\n\nRaises\n------\nValueError\n    No limit, a negative one, or a strain limit at zero shear rate.\nKeyboardInterrupt\n    Ctrl-C, between two steps (the Simulation stays usable)."},
    {"run_segment", (PyCFunction)(void (*)(void))Sim_run_segment, METH_VARARGS | METH_KEYWORDS,
     "run_segment(out, steps=0, strain=0, ...)\n\nA checkpointed run segment in directory out."},
    {"stress", (PyCFunction)(void (*)(void))Sim_stress, METH_VARARGS | METH_KEYWORDS,
     "stress(convention='paper')\n\nThe area-weighted tissue stress (vmr_sim_stress).\n\nParameters\n----------\nconvention : {'paper', 'virial'}\n    docs/physics.md: in the paper's each edge tension counts once per cell side.\n\nReturns\n-------\ndict\n    Keys 'xx', 'yy', 'xy' (floats)."},
    {"cell_stress", (PyCFunction)(void (*)(void))Sim_cell_stress, METH_VARARGS | METH_KEYWORDS,
     "cell_stress(convention='paper')\n\n(n_cells, 3) float64 array xx, xy, yy."},
    {"cell_polygons", (PyCFunction)Sim_cell_polygons, METH_NOARGS,
     "cell_polygons()\n\nList of (k, 2) arrays, each cell whole (unwrapped around its first vertex)."},
    {"cell_fields", (PyCFunction)(void (*)(void))Sim_cell_fields, METH_VARARGS | METH_KEYWORDS,
     "cell_fields(perimeter_threshold=0.02, stress_threshold=0.02, stress_measure='sigma_xy', "
     "convention='paper')\n\nThe library's per-cell fields by name (observe.h), dict of arrays."},
    {"observe", (PyCFunction)Sim_observe, METH_NOARGS,
     "observe()\n\nThe scalar observables (vmr_sim_observe): the tissue stress in the simulation's convention "
     "(stress.convention), energy, mean shape index, mean and total area; a dict."},
    {"forces", (PyCFunction)Sim_forces, METH_NOARGS, "forces()\n\n(n_vertices, 2) float64: -dH/dr (+ active)."},
    {"save", (PyCFunction)Sim_save, METH_O, "save(path)\n\nSave the state atomically in the CLI's state format (vmr_sim_save; docs/formats.md).\n\nParameters\n----------\npath : str or os.PathLike\n\nRaises\n------\nOSError\n    The file cannot be written (the detail names it)."},
    {"load", (PyCFunction)Sim_load, METH_O | METH_CLASS,
     "load(path)\n\nA Simulation from a state file (prepared.state, final.state, a checkpoint) or from a run directory (its newest valid checkpoint).\n\nParameters\n----------\npath : str or os.PathLike\n\nReturns\n-------\nSimulation\n\nRaises\n------\nOSError\n    Missing, truncated, corrupted (checksum) or not a state file; the detail says which."},
    {"copy", (PyCFunction)Sim_copy, METH_NOARGS, "copy()\n\nA deep copy."},
    {"write_vtp", (PyCFunction)(void (*)(void))Sim_write_vtp, METH_VARARGS | METH_KEYWORDS,
     "write_vtp(path, fields=None)\n\nVTK XML PolyData of the tissue for ParaView (export.h), each cell whole.\n\n"
     "Parameters\n----------\npath : str or os.PathLike\nfields : dict or list of str, optional\n    Cell data: a dict "
     "name -> n_cells values, or names of the library's cell fields (cell_field_names())."},
    {"set_params", (PyCFunction)Sim_set_params, METH_O,
     "set_params(params)\n\nReplace the parameters (Params) or change some (dict)."},
    {"start_run", (PyCFunction)Sim_start_run, METH_VARARGS,
     "start_run(params=None)\n\nClock to 0, noise stream of a production run (vmr_prepare_start_run)."},
    {"set_noise_stream", (PyCFunction)Sim_get_noise_stream_set, METH_O, "set_noise_stream(stream)"},
    {"minimize", (PyCFunction)(void (*)(void))Sim_minimize, METH_VARARGS | METH_KEYWORDS,
     "minimize(ftol=1e-8, max_iter=1000000, algorithm='fire')\n\nFIRE minimisation with T1s."},
    {"check", (PyCFunction)Sim_check, METH_NOARGS, "check()\n\nTopology invariants (RuntimeError if broken)."},
    {"serialize", (PyCFunction)Sim_serialize, METH_NOARGS, "serialize()\n\nThe state file's bytes."},
    {"deserialize", (PyCFunction)Sim_deserialize, METH_O | METH_CLASS, "deserialize(data)"},
    {"__reduce__", (PyCFunction)Sim_reduce, METH_NOARGS, NULL},
    {NULL}};

static PyTypeObject SimType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "vmrheo._core.Simulation",
    .tp_basicsize = sizeof(SimObject),
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_BASETYPE,
    .tp_doc = "Simulation(params=None)\n\nOne tissue (vmr_sim): the Voronoi tessellation of params, not yet "
              "prepared.",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Sim_init,
    .tp_dealloc = (destructor)Sim_dealloc,
    .tp_methods = Sim_methods,
    .tp_getset = Sim_getset,
};

/* --------------------------------------------------------------- protocols */

/* The start state of a protocol: a copy of sim, or prepared from p. */
static int protocol_start(PyObject *simobj, const vmr_params *p, PyObject *program, PyObject *opts, vmr_sim **out)
{
    if (simobj && simobj != Py_None) {
        if (!PyObject_TypeCheck(simobj, &SimType)) {
            PyErr_SetString(PyExc_TypeError, "start: a vmrheo.Simulation");
            return -1;
        }
        SimObject *so = (SimObject *)simobj;
        if (sim_ready(so) < 0)
            return -1;
        int st = vmr_sim_copy(so->s, out);
        if (!st)
            st = vmr_sim_set_params(*out, p);
        if (st) {
            vmr_sim_free(out);
            raise_status(st, "start state");
            return -1;
        }
        return 0;
    }
    vmr_prepare_stats ps;
    return run_prepare(p, program, opts, out, &ps);
}

#define POINT_KEYS                                                                                                \
    "point_strain", "point_steps", "transient_strain", "min_blocks", "drift_threshold", "output_every",          \
        "checkpoint_every", "checkpoint_wall", "check_every"

/* [flowcurve] and [run] keys: Params.program, then the call's options. */
static int point_opts_from(PyObject *program, PyObject *opts, vmr_point_opts *po)
{
    vmr_point_opts_default(po);
    po->segment.strain = 3.0; /* flowcurve.point_strain */
    po->segment.steps = 0;
    po->steady.transient_strain = 1.0;
    po->steady.min_blocks = 8;
    po->steady.drift_threshold = 3.0;
    po->segment.output_every = 100;
    po->segment.checkpoint_steps = 0;
    po->segment.checkpoint_wall = 600;
    po->segment.check_every = 10000;
    struct {
        const char *prog, *opt;
        int kind; /* 0 double, 1 long, 2 int */
        void *dst;
    } k[] = {{"flowcurve.point_strain", "point_strain", 0, &po->segment.strain},
             {"flowcurve.point_steps", "point_steps", 1, &po->segment.steps},
             {"flowcurve.transient_strain", "transient_strain", 0, &po->steady.transient_strain},
             {"flowcurve.min_blocks", "min_blocks", 2, &po->steady.min_blocks},
             {"flowcurve.drift_threshold", "drift_threshold", 0, &po->steady.drift_threshold},
             {"run.output_every", "output_every", 1, &po->segment.output_every},
             {"run.checkpoint_every", "checkpoint_every", 1, &po->segment.checkpoint_steps},
             {"run.checkpoint_wall", "checkpoint_wall", 0, &po->segment.checkpoint_wall},
             {"run.check_every", "check_every", 1, &po->segment.check_every}};
    for (size_t i = 0; i < sizeof k / sizeof k[0]; i++) {
        double x = NAN;
        if (program_double(program, k[i].prog, &x) < 0)
            return -1;
        if (!isnan(x)) {
            if (k[i].kind == 0)
                *(double *)k[i].dst = x;
            else if (k[i].kind == 1)
                *(long *)k[i].dst = (long)x;
            else
                *(int *)k[i].dst = (int)x;
        }
        int r = k[i].kind == 0 ? opt_double(opts, k[i].opt, k[i].dst)
                : k[i].kind == 1 ? opt_long(opts, k[i].opt, k[i].dst)
                                 : opt_int(opts, k[i].opt, k[i].dst);
        if (r < 0)
            return -1;
    }
    if (po->segment.steps <= 0 && !(po->segment.strain > 0)) {
        PyErr_SetString(PyExc_ValueError, "point_strain and point_steps must not both be 0");
        return -1;
    }
    if (po->segment.output_every < 1) {
        PyErr_SetString(PyExc_ValueError, "output_every must be >= 1");
        return -1;
    }
    return 0;
}

static int control_of(PyObject *o, enum vmr_shear_mode *c)
{
    if (!o || o == Py_None) {
        *c = VMR_SHEAR_RATE;
        return 0;
    }
    const char *s = PyUnicode_Check(o) ? PyUnicode_AsUTF8(o) : NULL;
    if (s && strcmp(s, "rate") == 0)
        *c = VMR_SHEAR_RATE;
    else if (s && strcmp(s, "stress") == 0)
        *c = VMR_SHEAR_STRESS;
    else {
        PyErr_Format(PyExc_ValueError, "control: %R is not one of rate, stress", o);
        return -1;
    }
    return 0;
}

/* steady_point(params, out, control, value, start=None, **options) -> CSV path */
static PyObject *py_steady_point(PyObject *mod, PyObject *args, PyObject *kw)
{
    static const char *const known[] = {POINT_KEYS, PREPARE_KEYS, NULL};
    PyObject *pobj, *pathobj, *ctrl, *start = Py_None, *opts = NULL;
    double value;
    if (!PyArg_ParseTuple(args, "OO&Od|O:steady_point", &pobj, PyUnicode_FSConverter, &pathobj, &ctrl, &value, &start))
        return NULL;
    opts = kw;
    PyObject *ret = NULL;
    vmr_sim *s = NULL;
    vmr_params p;
    enum vmr_shear_mode c;
    vmr_point_opts po;
    PyObject *program = PyObject_TypeCheck(pobj, &ParamsType) ? ((ParamsObject *)pobj)->program : NULL;
    const char *dir = PyBytes_AS_STRING(pathobj);
    if (opt_known(opts, known, "steady_point") < 0 || params_from_obj(pobj, &p) < 0 || control_of(ctrl, &c) < 0 ||
        point_opts_from(program, opts, &po) < 0)
        goto out;
    int st = vmr_point_check(&p, c, value);
    if (st) {
        raise_status(st, "steady_point");
        goto out;
    }
    if (protocol_start(start, &p, program, opts, &s) < 0)
        goto out;
    po.control = c;
    po.value = value;
    nogil g;
    po.segment.stop = stop_poll;
    po.segment.stop_user = &g;
    vmr_point_result r;
    memset(&r, 0, sizeof r);
    char pdir[4096], csv[4096], js[4096];
    snprintf(pdir, sizeof pdir, "%s/point", dir);
    snprintf(csv, sizeof csv, "%s/points.csv", dir);
    snprintf(js, sizeof js, "%s/point/result.json", dir);
    nogil_begin(&g);
    st = vmr_point_run(&s, pdir, &po, 0, &r);
    if (!st)
        st = vmr_point_write(js, &r);
    if (!st)
        st = vmr_points_csv(csv, &r, 1);
    nogil_end(&g);
    if (st == VMR_ERR_INTERRUPTED)
        interrupted(&g, "steady_point");
    else if (st)
        raise_status(st, "steady_point");
    else
        ret = PyUnicode_DecodeFSDefault(csv);
out:
    vmr_sim_free(&s);
    Py_DECREF(pathobj);
    return ret;
}

/* flow_curve(params, out, control, values or None, start=None, **options) -> CSV path */
static PyObject *py_flow_curve(PyObject *mod, PyObject *args, PyObject *kw)
{
    static const char *const known[] = {POINT_KEYS, PREPARE_KEYS, "min", "max", "points", "ramp", "start_rule", NULL};
    PyObject *pobj, *pathobj, *ctrl, *vals = Py_None, *start = Py_None;
    if (!PyArg_ParseTuple(args, "OO&O|OO:flow_curve", &pobj, PyUnicode_FSConverter, &pathobj, &ctrl, &vals, &start))
        return NULL;
    PyObject *opts = kw, *ret = NULL;
    PyArrayObject *va = NULL;
    vmr_sim *s = NULL;
    vmr_point_result *res = NULL;
    int *state = NULL;
    vmr_params p;
    enum vmr_shear_mode c;
    vmr_flowcurve_opts fo;
    vmr_flowcurve_opts_default(&fo);
    PyObject *program = PyObject_TypeCheck(pobj, &ParamsType) ? ((ParamsObject *)pobj)->program : NULL;
    const char *dir = PyBytes_AS_STRING(pathobj);
    if (opt_known(opts, known, "flow_curve") < 0 || params_from_obj(pobj, &p) < 0 || control_of(ctrl, &c) < 0 ||
        point_opts_from(program, opts, &fo.point) < 0)
        goto out;
    fo.point.control = c;
    if (opt_double(opts, "min", &fo.min) < 0 || opt_double(opts, "max", &fo.max) < 0 ||
        opt_int(opts, "points", &fo.points) < 0)
        goto out;
    {
        static const char *const ramps[] = {"up", "down", "updown", NULL};
        static const int rampv[] = {VMR_FLOWCURVE_UP, VMR_FLOWCURVE_DOWN, VMR_FLOWCURVE_UPDOWN};
        static const char *const starts[] = {"previous", "prepared", NULL};
        static const int startv[] = {VMR_FLOWCURVE_FROM_PREVIOUS, VMR_FLOWCURVE_FROM_PREPARED};
        int rv = fo.ramp, sv = fo.start;
        if (opt_choice(opts, "ramp", ramps, rampv, &rv) < 0 || opt_choice(opts, "start_rule", starts, startv, &sv) < 0)
            goto out;
        fo.ramp = rv;
        fo.start = sv;
    }
    if (vals != Py_None) {
        va = (PyArrayObject *)PyArray_FROMANY(vals, NPY_DOUBLE, 1, 1, NPY_ARRAY_C_CONTIGUOUS | NPY_ARRAY_ALIGNED);
        if (!va)
            goto out;
        fo.values = PyArray_DATA(va);
        fo.n_values = (int)PyArray_SIZE(va);
        if (fo.n_values < 1) {
            PyErr_SetString(PyExc_ValueError, "values: at least one control value");
            goto out;
        }
    }
    /* up then down runs each value twice but the top one */
    int nmax = 2 * (fo.values ? fo.n_values : fo.points) + 2;
    int n;
    {
        double *v = malloc(sizeof(double) * (size_t)nmax);
        if (!v) {
            PyErr_NoMemory();
            goto out;
        }
        n = vmr_flowcurve_values(&fo, v, NULL, nmax);
        free(v);
    }
    if (n < 1) {
        PyErr_SetString(PyExc_ValueError, "flow_curve: no control values");
        goto out;
    }
    {
        double *v = malloc(sizeof(double) * (size_t)n);
        if (!v) {
            PyErr_NoMemory();
            goto out;
        }
        n = vmr_flowcurve_values(&fo, v, NULL, n);
        for (int i = 0; i < n; i++) {
            int st = vmr_point_check(&p, c, v[i]);
            if (st) {
                free(v);
                raise_status(st, "flow_curve");
                goto out;
            }
        }
        free(v);
    }
    res = calloc((size_t)n, sizeof *res);
    state = calloc((size_t)n, sizeof *state);
    if (!res || !state) {
        PyErr_NoMemory();
        goto out;
    }
    /* the start state: prepared.state of an earlier call (continuing the
     * curve, as the CLI does), the given one, or prepared now */
    char prep[4096], csv[4096];
    snprintf(prep, sizeof prep, "%s/prepared.state", dir);
    snprintf(csv, sizeof csv, "%s/flowcurve.csv", dir);
    FILE *pf = fopen(prep, "rb");
    int st;
    if (pf) {
        fclose(pf);
        if ((st = vmr_sim_load(prep, &s)) != 0) {
            raise_status(st, "flow_curve: prepared.state");
            goto out;
        }
    } else {
        if (protocol_start(start, &p, program, opts, &s) < 0)
            goto out;
        PyObject *os = PyImport_ImportModule("os");
        PyObject *r = os ? PyObject_CallMethod(os, "makedirs", "yiO", dir, 0777, Py_True) : NULL;
        Py_XDECREF(os);
        if (!r)
            goto out;
        Py_DECREF(r);
        if ((st = vmr_sim_save(s, prep)) != 0) {
            raise_status(st, "flow_curve: saving prepared.state");
            goto out;
        }
    }
    nogil g;
    fo.point.segment.stop = stop_poll;
    fo.point.segment.stop_user = &g;
    nogil_begin(&g);
    st = vmr_flowcurve_run(s, dir, &fo, res, state, n);
    if (!st)
        st = vmr_points_csv(csv, res, n);
    nogil_end(&g);
    if (st == VMR_ERR_INTERRUPTED)
        interrupted(&g, "flow_curve");
    else if (st)
        raise_status(st, "flow_curve");
    else
        ret = PyUnicode_DecodeFSDefault(csv);
out:
    free(res);
    free(state);
    Py_XDECREF(va);
    vmr_sim_free(&s);
    Py_DECREF(pathobj);
    return ret;
}

/* sweep_point(params, out, index, p0, T, seed, value, control, **options):
 * one point of a sweep (vmr_sweep_point_run: out/points/pt%04d, the shared
 * tissue out/prepared/p0_P0_seed_SEED.state, noise stream
 * VMR_STREAM_POINT_BASE + index); its result.json is the result. */
static PyObject *py_sweep_point(PyObject *mod, PyObject *args, PyObject *kw)
{
    static const char *const known[] = {POINT_KEYS, PREPARE_KEYS, NULL};
    PyObject *pobj, *pathobj, *ctrl;
    vmr_sweep_point pt;
    unsigned long long seed;
    if (!PyArg_ParseTuple(args, "OO&iddKdO:sweep_point", &pobj, PyUnicode_FSConverter, &pathobj, &pt.index, &pt.p0,
                          &pt.T, &seed, &pt.value, &ctrl))
        return NULL;
    pt.seed = (uint64_t)seed;
    PyObject *ret = NULL, *opts = kw;
    vmr_sweep_opts so;
    memset(&so, 0, sizeof so);
    enum vmr_shear_mode c;
    PyObject *program = PyObject_TypeCheck(pobj, &ParamsType) ? ((ParamsObject *)pobj)->program : NULL;
    if (opt_known(opts, known, "sweep_point") < 0 || params_from_obj(pobj, &so.params) < 0 ||
        control_of(ctrl, &c) < 0 || point_opts_from(program, opts, &so.point) < 0 ||
        prepare_opts_from(program, opts, &so.prepare, &so.allow_unconverged) < 0)
        goto out;
    so.point.control = c;
    so.point.value = pt.value;
    {
        vmr_params q = so.params;
        q.p0 = pt.p0;
        q.T = pt.T;
        q.seed = pt.seed;
        int st = vmr_point_check(&q, c, pt.value);
        if (st) {
            raise_status(st, "sweep point");
            goto out;
        }
    }
    nogil g;
    so.point.segment.stop = stop_poll;
    so.point.segment.stop_user = &g;
    so.prepare.stop = stop_poll;
    so.prepare.stop_user = &g;
    vmr_point_result r;
    memset(&r, 0, sizeof r);
    nogil_begin(&g);
    int st = vmr_sweep_point_run(PyBytes_AS_STRING(pathobj), &pt, &so, &r);
    nogil_end(&g);
    if (st == VMR_ERR_INTERRUPTED)
        interrupted(&g, "sweep point");
    else if (st)
        raise_status(st, "sweep point");
    else
        ret = Py_NewRef(Py_None);
out:
    Py_DECREF(pathobj);
    return ret;
}

/* sweep_merge(out, n): out/sweep.csv from the finished points 0 .. n-1, in
 * point order (as vmrheo sweep writes it); returns (path, indices done). */
static PyObject *py_sweep_merge(PyObject *mod, PyObject *args)
{
    PyObject *pathobj;
    int n;
    if (!PyArg_ParseTuple(args, "O&i:sweep_merge", PyUnicode_FSConverter, &pathobj, &n))
        return NULL;
    const char *dir = PyBytes_AS_STRING(pathobj);
    vmr_point_result *res = calloc((size_t)(n > 0 ? n : 1), sizeof *res);
    int *idx = calloc((size_t)(n > 0 ? n : 1), sizeof *idx);
    PyObject *done = PyList_New(0), *ret = NULL;
    if (!res || !idx || !done) {
        PyErr_NoMemory();
        goto out;
    }
    int k = 0;
    for (int i = 0; i < n; i++)
        if (vmr_sweep_point_done(dir, i, &res[k])) {
            PyObject *v = PyLong_FromLong(i);
            if (!v || PyList_Append(done, v) < 0) {
                Py_XDECREF(v);
                goto out;
            }
            Py_DECREF(v);
            idx[k++] = i; /* the point column: its index, whatever points before it failed */
        }
    char csv[4096];
    snprintf(csv, sizeof csv, "%s/sweep.csv", dir);
    int st = vmr_points_csv_points(csv, res, idx, k, NULL, NULL);
    if (st)
        raise_status(st, "writing sweep.csv");
    else
        ret = Py_BuildValue("(NO)", PyUnicode_DecodeFSDefault(csv), done);
out:
    free(res);
    free(idx);
    Py_XDECREF(done);
    Py_DECREF(pathobj);
    return ret;
}

/* The relaxation table's preparation: the CLI's (vmr_prepare with the
 * [prepare] options), unconverged tissues refused unless allowed. */
typedef struct relax_prep_ctx {
    vmr_prepare_opts po;
    int allow;
    char why[600];
} relax_prep_ctx;

static int relax_prepare_fn(const vmr_params *p, vmr_sim **out, void *user)
{
    relax_prep_ctx *x = user;
    vmr_prepare_stats st;
    int s = vmr_prepare(p, &x->po, out, &st);
    if (s)
        return s;
    if (!st.converged && !x->allow) {
        snprintf(x->why, sizeof x->why, "%s", st.noconv_detail);
        vmr_sim_free(out);
        return VMR_ERR_NOCONV;
    }
    return 0;
}

/* relax(params, out, p0 list or None, runs, **options) -> (overlap csv, relax csv) */
static PyObject *py_relax(PyObject *mod, PyObject *args, PyObject *kw)
{
    static const char *const known[] = {"time", "equilibrate", "sample_every", "samples", "cutoff", "centre", "lags",
                                        "origins", "tau_level", PREPARE_KEYS, NULL};
    PyObject *pobj, *pathobj, *p0s = Py_None, *ret = NULL;
    int runs = 4;
    if (!PyArg_ParseTuple(args, "OO&|Oi:relax", &pobj, PyUnicode_FSConverter, &pathobj, &p0s, &runs))
        return NULL;
    PyObject *opts = kw;
    PyArrayObject *pa = NULL;
    vmr_params p;
    vmr_relax_opts ro;
    vmr_relax_opts_default(&ro);
    relax_prep_ctx rc;
    memset(&rc, 0, sizeof rc);
    vmr_relax_table tb;
    memset(&tb, 0, sizeof tb);
    PyObject *program = PyObject_TypeCheck(pobj, &ParamsType) ? ((ParamsObject *)pobj)->program : NULL;
    const char *dir = PyBytes_AS_STRING(pathobj);
    if (opt_known(opts, known, "relax") < 0 || params_from_obj(pobj, &p) < 0 ||
        prepare_opts_from(program, opts, &rc.po, &rc.allow) < 0)
        goto out;
    {
        /* [relax] of the program, then the options */
        struct {
            const char *prog, *opt;
            int kind;
            void *dst;
        } k[] = {{"relax.time", "time", 0, &ro.time},
                 {"relax.equilibrate", "equilibrate", 0, &ro.equilibrate},
                 {"relax.sample_every", "sample_every", 1, &ro.sample_every},
                 {"relax.samples", "samples", 2, &ro.max_samples},
                 {"relax.cutoff", "cutoff", 0, &ro.cutoff},
                 {"relax.lags", "lags", 2, &ro.nlags},
                 {"relax.origins", "origins", 2, &ro.max_origins},
                 {NULL, "tau_level", 0, &ro.tau_level}};
        for (size_t i = 0; i < sizeof k / sizeof k[0]; i++) {
            double x = NAN;
            if (k[i].prog && program_double(program, k[i].prog, &x) < 0)
                goto out;
            if (!isnan(x)) {
                if (k[i].kind == 0)
                    *(double *)k[i].dst = x;
                else if (k[i].kind == 1)
                    *(long *)k[i].dst = (long)x;
                else
                    *(int *)k[i].dst = (int)x;
            }
            int r = k[i].kind == 0 ? opt_double(opts, k[i].opt, k[i].dst)
                    : k[i].kind == 1 ? opt_long(opts, k[i].opt, k[i].dst)
                                     : opt_int(opts, k[i].opt, k[i].dst);
            if (r < 0)
                goto out;
        }
        double x = NAN;
        if (program_double(program, "relax.runs", &x) < 0)
            goto out;
        PyObject *cen = program ? PyDict_GetItemString(program, "relax.centre") : NULL;
        if (cen && PyUnicode_Check(cen) && strcmp(PyUnicode_AsUTF8(cen), "centroid") == 0)
            ro.centre = VMR_CENTRE_CENTROID;
        static const char *const cn[] = {"vertices", "centroid", NULL};
        static const int cv[] = {VMR_CENTRE_VERTICES, VMR_CENTRE_CENTROID};
        if (opt_choice(opts, "centre", cn, cv, &ro.centre) < 0)
            goto out;
    }
    int st = vmr_relax_opts_check(&ro);
    if (st) {
        raise_status(st, "relax");
        goto out;
    }
    if (runs < 1) {
        PyErr_SetString(PyExc_ValueError, "relax: runs must be >= 1");
        goto out;
    }
    const double *p0v = NULL;
    int np0 = 0;
    if (p0s != Py_None) {
        pa = (PyArrayObject *)PyArray_FROMANY(p0s, NPY_DOUBLE, 1, 1, NPY_ARRAY_C_CONTIGUOUS | NPY_ARRAY_ALIGNED);
        if (!pa)
            goto out;
        p0v = PyArray_DATA(pa);
        np0 = (int)PyArray_SIZE(pa);
    }
    {
        PyObject *os = PyImport_ImportModule("os");
        PyObject *r = os ? PyObject_CallMethod(os, "makedirs", "yiO", dir, 0777, Py_True) : NULL;
        Py_XDECREF(os);
        if (!r)
            goto out;
        Py_DECREF(r);
    }
    char ov[4096], rx[4096];
    snprintf(ov, sizeof ov, "%s/overlap.csv", dir);
    snprintf(rx, sizeof rx, "%s/relax.csv", dir);
    nogil g;
    ro.stop = stop_poll;
    ro.stop_user = &g;
    rc.po.stop = stop_poll;
    rc.po.stop_user = &g;
    nogil_begin(&g);
    st = vmr_relax_table_run(&p, p0v, np0, runs, &ro, relax_prepare_fn, NULL, &rc, &tb);
    if (!st)
        st = vmr_relax_table_write_csv(&tb, ov, rx);
    nogil_end(&g);
    if (st == VMR_ERR_INTERRUPTED)
        interrupted(&g, "relax");
    else if (st == VMR_ERR_NOCONV && rc.why[0])
        PyErr_Format(PyExc_RuntimeError, "relax: a prepared tissue did not converge (%s); pass allow_unconverged=1",
                     rc.why);
    else if (st)
        raise_status(st, "relax");
    else
        ret = Py_BuildValue("(NN)", PyUnicode_DecodeFSDefault(ov), PyUnicode_DecodeFSDefault(rx));
out:
    vmr_relax_table_free(&tb);
    Py_XDECREF(pa);
    Py_DECREF(pathobj);
    return ret;
}

/* ------------------------------------------------------------------- model */

static int model_params_from(PyObject *o, vmr_model_params *mp)
{
    vmr_model_params_default(mp);
    if (o && o != Py_None) {
        PyObject *items = PyMapping_Items(o);
        if (!items)
            return -1;
        for (Py_ssize_t i = 0; i < PyList_GET_SIZE(items); i++) {
            PyObject *kv = PyList_GET_ITEM(items, i);
            PyObject *k = PyTuple_GET_ITEM(kv, 0), *v = PyTuple_GET_ITEM(kv, 1);
            const char *ks = PyUnicode_Check(k) ? PyUnicode_AsUTF8(k) : NULL;
            PyObject *t = v == Py_None ? PyUnicode_FromString("none") : value_text(v);
            const char *ts = t ? PyUnicode_AsUTF8(t) : NULL;
            if (!ks || !ts) {
                Py_XDECREF(t);
                Py_DECREF(items);
                if (!PyErr_Occurred())
                    PyErr_SetString(PyExc_TypeError, "model parameters: a dict of str -> number");
                return -1;
            }
            /* "model.A" as in the INI, or "A" */
            if (strncmp(ks, "model.", 6) == 0)
                ks += 6;
            int st = vmr_model_params_set(mp, ks, ts);
            Py_DECREF(t);
            if (st) {
                Py_DECREF(items);
                raise_status(st, "model parameter");
                return -1;
            }
        }
        Py_DECREF(items);
    }
    int st = vmr_model_params_check(mp);
    if (st) {
        raise_status(st, "model parameters");
        return -1;
    }
    return 0;
}

static PyObject *model_params_dict(const vmr_model_params *mp)
{
    PyObject *d = PyDict_New();
    for (size_t i = 0; d; i++) {
        const char *k = vmr_model_param_key(i);
        if (!k)
            break;
        char buf[256];
        if (vmr_model_params_get(mp, k, buf, sizeof buf) < 0)
            continue;
        PyObject *v;
        char *end;
        double x = strtod(buf, &end);
        if (end != buf && *end == '\0')
            v = PyFloat_FromDouble(x);
        else if (strcmp(buf, "none") == 0)
            v = Py_NewRef(Py_None);
        else
            v = PyUnicode_FromString(buf);
        if (!v || PyDict_SetItemString(d, k, v) < 0)
            Py_CLEAR(d);
        Py_XDECREF(v);
    }
    return d;
}

static PyObject *py_model_params(PyObject *mod, PyObject *args)
{
    PyObject *o = Py_None;
    if (!PyArg_ParseTuple(args, "|O:model_params", &o))
        return NULL;
    vmr_model_params mp;
    if (model_params_from(o, &mp) < 0)
        return NULL;
    return model_params_dict(&mp);
}

static PyObject *darr(const double *v, npy_intp n)
{
    PyArrayObject *a = (PyArrayObject *)PyArray_SimpleNew(1, &n, NPY_DOUBLE);
    if (a && n)
        memcpy(PyArray_DATA(a), v, sizeof(double) * (size_t)n);
    return (PyObject *)a;
}

static PyObject *py_model_flowcurve(PyObject *mod, PyObject *args)
{
    PyObject *o, *so;
    double p0, T;
    if (!PyArg_ParseTuple(args, "OddO:model_flowcurve", &o, &p0, &T, &so))
        return NULL;
    vmr_model_params mp;
    if (model_params_from(o, &mp) < 0)
        return NULL;
    PyArrayObject *sa = (PyArrayObject *)PyArray_FROMANY(so, NPY_DOUBLE, 1, 1, NPY_ARRAY_C_CONTIGUOUS | NPY_ARRAY_ALIGNED);
    if (!sa)
        return NULL;
    npy_intp n = PyArray_SIZE(sa);
    vmr_model_point *pts = calloc((size_t)(n ? n : 1), sizeof *pts);
    double *col = malloc(sizeof(double) * (size_t)(n ? n : 1) * 6);
    if (!pts || !col) {
        free(pts);
        free(col);
        Py_DECREF(sa);
        return PyErr_NoMemory();
    }
    int st;
    Py_BEGIN_ALLOW_THREADS
    st = vmr_model_flowcurve_stress(&mp, p0, T, PyArray_DATA(sa), (size_t)n, pts);
    Py_END_ALLOW_THREADS
    Py_DECREF(sa);
    PyObject *r = NULL;
    if (st)
        raise_status(st, "model flow curve");
    else {
        for (npy_intp i = 0; i < n; i++) {
            col[i] = pts[i].sigma;
            col[n + i] = pts[i].gdot;
            col[2 * n + i] = pts[i].eta;
            col[3 * n + i] = pts[i].f;
            col[4 * n + i] = pts[i].dlog;
            col[5 * n + i] = pts[i].log_gdot;
        }
        r = Py_BuildValue("{s:N,s:N,s:N,s:N,s:N,s:N}", "sigma", darr(col, n), "gdot", darr(col + n, n), "eta",
                          darr(col + 2 * n, n), "f", darr(col + 3 * n, n), "dlog_gdot_dlog_sigma", darr(col + 4 * n, n),
                          "log_gdot", darr(col + 5 * n, n));
    }
    free(pts);
    free(col);
    return r;
}

static PyObject *py_model_ratecurve(PyObject *mod, PyObject *args)
{
    PyObject *o, *go;
    double p0, T;
    if (!PyArg_ParseTuple(args, "OddO:model_ratecurve", &o, &p0, &T, &go))
        return NULL;
    vmr_model_params mp;
    if (model_params_from(o, &mp) < 0)
        return NULL;
    PyArrayObject *ga = (PyArrayObject *)PyArray_FROMANY(go, NPY_DOUBLE, 1, 1, NPY_ARRAY_C_CONTIGUOUS | NPY_ARRAY_ALIGNED);
    if (!ga)
        return NULL;
    vmr_model_ratecurve *rc = NULL;
    int st;
    Py_BEGIN_ALLOW_THREADS
    st = vmr_model_flowcurve_rate(&mp, p0, T, PyArray_DATA(ga), (size_t)PyArray_SIZE(ga), &rc);
    Py_END_ALLOW_THREADS
    Py_DECREF(ga);
    if (st)
        return raise_status(st, "model rate curve");
    npy_intp n = (npy_intp)rc->n, dims[2] = {n, (npy_intp)rc->max_sol};
    PyArrayObject *sig = (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_DOUBLE);
    PyArrayObject *stab = (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_BOOL);
    PyArrayObject *ns = (PyArrayObject *)PyArray_SimpleNew(1, &n, NPY_INTP);
    PyObject *r = NULL;
    if (sig && stab && ns) {
        memcpy(PyArray_DATA(sig), rc->sigma, sizeof(double) * (size_t)(n * dims[1]));
        npy_bool *b = PyArray_DATA(stab);
        for (npy_intp i = 0; i < n * dims[1]; i++)
            b[i] = rc->stable[i] != 0;
        npy_intp *c = PyArray_DATA(ns);
        for (npy_intp i = 0; i < n; i++)
            c[i] = (npy_intp)rc->nsol[i];
        r = Py_BuildValue("{s:N,s:N,s:N,s:O,s:O,s:O,s:N,s:N}", "gdot", darr(rc->gdot, n), "sigma_up",
                          darr(rc->sigma_up, n), "sigma_down", darr(rc->sigma_down, n), "n_sol", ns, "sigma", sig,
                          "stable", stab, "sigma_turn", darr(rc->sigma_turn, (npy_intp)rc->n_turn), "gdot_turn",
                          darr(rc->gdot_turn, (npy_intp)rc->n_turn));
    }
    Py_XDECREF(sig);
    Py_XDECREF(stab);
    Py_XDECREF(ns);
    vmr_model_ratecurve_free(&rc);
    return r;
}

static PyObject *py_model_classify(PyObject *mod, PyObject *args)
{
    PyObject *o;
    double p0, T;
    if (!PyArg_ParseTuple(args, "Odd:model_classify", &o, &p0, &T))
        return NULL;
    vmr_model_params mp;
    if (model_params_from(o, &mp) < 0)
        return NULL;
    vmr_model_class_info ci;
    int st;
    Py_BEGIN_ALLOW_THREADS
    st = vmr_model_classify(&mp, p0, T, &ci);
    Py_END_ALLOW_THREADS
    if (st)
        return raise_status(st, "model classify");
    return Py_BuildValue("{s:d,s:d,s:s,s:d,s:d,s:d,s:N,s:N}", "p0", p0, "T", T, "class", vmr_model_class_name(ci.cls),
                         "G_max", ci.G_max, "H_min", ci.H_min, "sigma_at", ci.sigma_at, "sigma_turn",
                         darr(ci.sigma_turn, (npy_intp)ci.n_turn), "gdot_turn", darr(ci.gdot_turn, (npy_intp)ci.n_turn));
}

static PyObject *py_model_dst(PyObject *mod, PyObject *args)
{
    PyObject *o;
    double p0, T;
    if (!PyArg_ParseTuple(args, "Odd:model_dst", &o, &p0, &T))
        return NULL;
    vmr_model_params mp;
    if (model_params_from(o, &mp) < 0)
        return NULL;
    vmr_model_dst d;
    int st;
    Py_BEGIN_ALLOW_THREADS
    st = vmr_model_dst_at(&mp, p0, T, &d);
    Py_END_ALLOW_THREADS
    if (st)
        return raise_status(st, "model dst");
    return Py_BuildValue("{s:d,s:d,s:O,s:d,s:d,s:d,s:d,s:d,s:d,s:d,s:d}", "p0", d.p0, "T", d.T, "dst",
                         d.dst ? Py_True : Py_False, "sigma_lo", d.sigma_lo, "sigma_hi", d.sigma_hi, "gdot_lo",
                         d.gdot_lo, "gdot_hi", d.gdot_hi, "sigma_up_to", d.sigma_up_to, "sigma_down_to",
                         d.sigma_down_to, "delta_sigma", d.delta_sigma, "delta_sigma_down", d.delta_sigma_down);
}

static PyObject *py_model_phase(PyObject *mod, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"params", "T_min", "T_max", "nT", "p0_min", "p0_max", "np0", NULL};
    PyObject *o = Py_None;
    vmr_model_phase_spec sp;
    vmr_model_phase_spec_default(&sp);
    Py_ssize_t nT = (Py_ssize_t)sp.nT, np0 = (Py_ssize_t)sp.np0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|Oddnddn:model_phase", kwlist, &o, &sp.T_min, &sp.T_max, &nT,
                                     &sp.p0_min, &sp.p0_max, &np0))
        return NULL;
    if (nT < 1 || np0 < 1) {
        PyErr_SetString(PyExc_ValueError, "model_phase: nT and np0 must be >= 1");
        return NULL;
    }
    sp.nT = (size_t)nT;
    sp.np0 = (size_t)np0;
    vmr_model_params mp;
    if (model_params_from(o, &mp) < 0)
        return NULL;
    vmr_model_phase *ph = NULL;
    int st;
    Py_BEGIN_ALLOW_THREADS
    st = vmr_model_phase_diagram(&mp, &sp, &ph);
    Py_END_ALLOW_THREADS
    if (st)
        return raise_status(st, "model phase diagram");
    npy_intp n = (npy_intp)(ph->nT * ph->np0);
    PyArrayObject *cls = (PyArrayObject *)PyArray_SimpleNew(1, &n, NPY_INTP);
    PyObject *names = PyList_New(n);
    PyObject *r = NULL;
    if (cls && names) {
        npy_intp *c = PyArray_DATA(cls);
        for (npy_intp i = 0; i < n; i++) {
            c[i] = ph->cls[i];
            PyList_SET_ITEM(names, i, PyUnicode_FromString(vmr_model_class_name(ph->cls[i])));
        }
        r = Py_BuildValue("{s:N,s:N,s:N,s:O,s:O,s:N,s:N,s:d}", "T", darr(ph->T, (npy_intp)ph->nT), "p0",
                          darr(ph->p0, (npy_intp)ph->np0), "G_max", darr(ph->G_max, n), "class_code", cls, "class",
                          names, "p0_dst", darr(ph->p0_dst, (npy_intp)ph->nT), "p0_cst",
                          darr(ph->p0_cst, (npy_intp)ph->nT), "Tc", ph->Tc);
    }
    Py_XDECREF(cls);
    Py_XDECREF(names);
    vmr_model_phase_free(&ph);
    return r;
}

static PyObject *py_model_scalars(PyObject *mod, PyObject *args)
{
    PyObject *o;
    double p0, T;
    if (!PyArg_ParseTuple(args, "Odd:model_scalars", &o, &p0, &T))
        return NULL;
    vmr_model_params mp;
    if (model_params_from(o, &mp) < 0)
        return NULL;
    double Tc = NAN;
    if (vmr_model_Tc(&mp, &Tc) != 0)
        Tc = NAN;
    return Py_BuildValue("{s:d,s:d,s:d,s:d,s:d}", "pstar", vmr_model_pstar(&mp, T), "yield_stress",
                         vmr_model_yield_stress(&mp, p0, T), "sigma_star", vmr_model_sigma_star(&mp, p0, T), "Tc", Tc,
                         "T", T);
}

/* --------------------------------------------------------------------- fit */

/* fit_all(files, relax=None): files a list of (path, p0, T) (p0, T NaN: read
 * from the table's columns), relax None or a mapping of arrays p0, T, tau,
 * tau_err -> (params dict, errors dict, steps dict name -> (status, detail)) */
static PyArrayObject *relax_col(PyObject *relax, const char *k, npy_intp n)
{
    PyObject *v = PyMapping_GetItemString(relax, k);
    if (!v)
        return NULL;
    PyArrayObject *a = (PyArrayObject *)PyArray_FROMANY(v, NPY_DOUBLE, 1, 1, NPY_ARRAY_C_CONTIGUOUS | NPY_ARRAY_ALIGNED);
    Py_DECREF(v);
    if (a && n >= 0 && PyArray_SIZE(a) != n) {
        PyErr_Format(PyExc_ValueError, "relax: column %s has %zd values, p0 has %zd", k, (Py_ssize_t)PyArray_SIZE(a),
                     (Py_ssize_t)n);
        Py_CLEAR(a);
    }
    return a;
}

/* The rows of files (a list of (path, p0, T)) into d: 0 or -1. */
static int fit_data_from(PyObject *files, vmr_fit_data *d)
{
    memset(d, 0, sizeof *d);
    PyObject *seq = PySequence_Fast(files, "files: a list of (path, p0, T)");
    if (!seq)
        return -1;
    for (Py_ssize_t i = 0; i < PySequence_Fast_GET_SIZE(seq); i++) {
        PyObject *it = PySequence_Fast_GET_ITEM(seq, i), *po;
        double p0 = NAN, T = NAN;
        if (!PyTuple_Check(it) || !PyArg_ParseTuple(it, "O&|dd", PyUnicode_FSConverter, &po, &p0, &T)) {
            if (!PyErr_Occurred())
                PyErr_SetString(PyExc_TypeError, "files: a list of (path, p0, T) tuples");
            Py_DECREF(seq);
            vmr_fit_data_free(d);
            return -1;
        }
        int st = vmr_fit_data_read(d, PyBytes_AS_STRING(po), p0, T);
        Py_DECREF(po);
        if (st) {
            Py_DECREF(seq);
            vmr_fit_data_free(d);
            raise_status(st, "fit data");
            return -1;
        }
    }
    Py_DECREF(seq);
    return 0;
}

static const char *fit_status_name(int st)
{
    switch (st) {
    case VMR_FIT_USED: return "used";
    case VMR_FIT_LIQUID: return "liquid";
    case VMR_FIT_TOO_FEW: return "too_few";
    case VMR_FIT_NO_FIT: return "no_fit";
    case VMR_FIT_OUTSIDE: return "outside";
    }
    return "?";
}

/* fit_classify(files) -> list of dicts, one per classified curve (vmr_fit_classify_run) */
static PyObject *py_fit_classify(PyObject *mod, PyObject *args)
{
    PyObject *files;
    if (!PyArg_ParseTuple(args, "O:fit_classify", &files))
        return NULL;
    vmr_fit_data d;
    if (fit_data_from(files, &d) < 0)
        return NULL;
    vmr_fit_classify_opts o;
    vmr_fit_classify_opts_default(&o);
    vmr_fit_classify_result r;
    memset(&r, 0, sizeof r);
    int st;
    Py_BEGIN_ALLOW_THREADS
    st = vmr_fit_classify_run(&d, &o, &r);
    Py_END_ALLOW_THREADS
    vmr_fit_data_free(&d);
    if (st) {
        vmr_fit_classify_result_free(&r);
        return raise_status(st, "fit classify");
    }
    PyObject *l = PyList_New(0);
    for (size_t i = 0; l && i < r.n; i++) {
        const vmr_fit_classified *c = &r.curve[i];
        int used = c->status == VMR_FIT_USED;
        PyObject *e = Py_BuildValue("{s:d,s:d,s:s,s:s,s:s,s:d,s:d,s:d,s:d,s:d,s:n,s:O,s:s}", "p0", c->p0, "T", c->T,
                                    "control", c->control == VMR_FIT_STRESS ? "stress" : "rate", "status",
                                    fit_status_name(c->status), "class", used ? vmr_model_class_name(c->c.cls) : "",
                                    "G_max", used ? c->c.G_max : NAN, "G_lo", used ? c->c.G_lo : NAN, "G_hi",
                                    used ? c->c.G_hi : NAN, "from", used ? c->c.from : NAN, "to",
                                    used ? c->c.to : NAN, "npoints", (Py_ssize_t)c->c.npoints, "uncertain",
                                    used && c->c.uncertain ? Py_True : Py_False, "detail", c->detail);
        if (!e || PyList_Append(l, e) < 0)
            Py_CLEAR(l);
        Py_XDECREF(e);
    }
    vmr_fit_classify_result_free(&r);
    return l;
}

static PyObject *py_fit_all(PyObject *mod, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"files", "relax", NULL};
    PyObject *files, *relax = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|O:fit_all", kwlist, &files, &relax))
        return NULL;
    vmr_fit_data d;
    if (fit_data_from(files, &d) < 0)
        return NULL;
    vmr_fit_relax_data rd;
    memset(&rd, 0, sizeof rd);
    PyArrayObject *ra[4] = {NULL, NULL, NULL, NULL};
    if (relax != Py_None) {
        static const char *const cols[] = {"p0", "T", "tau", "tau_err"};
        for (int k = 0; k < 4; k++)
            if (!(ra[k] = relax_col(relax, cols[k], k ? PyArray_SIZE(ra[0]) : -1))) {
                for (int j = 0; j < 4; j++)
                    Py_XDECREF(ra[j]);
                vmr_fit_data_free(&d);
                return NULL;
            }
        rd.n = (size_t)PyArray_SIZE(ra[0]);
        rd.p0 = PyArray_DATA(ra[0]);
        rd.T = PyArray_DATA(ra[1]);
        rd.tau = PyArray_DATA(ra[2]);
        rd.tau_err = PyArray_DATA(ra[3]);
    }
    vmr_fit_all_opts o;
    vmr_fit_all_opts_default(&o);
    vmr_fit_all_result r;
    memset(&r, 0, sizeof r);
    vmr_model_params mp, err;
    vmr_model_params_default(&mp);
    vmr_model_params_default(&err);
    vmr_fit_errors_clear(&err);
    int st;
    Py_BEGIN_ALLOW_THREADS
    st = vmr_fit_all_run(&d, relax != Py_None ? &rd : NULL, &o, &mp, &err, &r);
    Py_END_ALLOW_THREADS
    vmr_fit_data_free(&d);
    for (int j = 0; j < 4; j++)
        Py_XDECREF(ra[j]);
    PyObject *ret = NULL;
    if (st)
        raise_status(st, "fit");
    else {
        PyObject *steps = PyDict_New();
        for (int k = 0; steps && k < VMR_FIT_STEP_COUNT; k++) {
            PyObject *t = Py_BuildValue("(is)", r.status[k], r.detail[k]);
            if (!t || PyDict_SetItemString(steps, vmr_fit_step_name(k), t) < 0)
                Py_CLEAR(steps);
            Py_XDECREF(t);
        }
        PyObject *hb = PyList_New(0);
        for (size_t k = 0; hb && k < r.hb.ncurves; k++) {
            const vmr_fit_hb_curve *c = &r.hb.curve[k];
            int used = c->status == VMR_FIT_USED;
            PyObject *e = Py_BuildValue("{s:d,s:d,s:s,s:n,s:d,s:d,s:d,s:d,s:d,s:d,s:s}", "p0", c->p0, "T", c->T,
                                        "status", fit_status_name(c->status), "npoints", (Py_ssize_t)c->npoints,
                                        "sigma_y", used ? c->fit.par[VMR_HB_SIGMA_Y] : NAN, "sigma_y_err",
                                        used ? c->fit.err[VMR_HB_SIGMA_Y] : NAN, "B", used ? c->fit.par[VMR_HB_B] : NAN,
                                        "B_err", used ? c->fit.err[VMR_HB_B] : NAN, "n", used ? c->fit.par[VMR_HB_N] : NAN,
                                        "n_err", used ? c->fit.err[VMR_HB_N] : NAN, "detail", c->detail);
            if (!e || PyList_Append(hb, e) < 0)
                Py_CLEAR(hb);
            Py_XDECREF(e);
        }
        if (steps && hb)
            ret = Py_BuildValue("(NNNN)", model_params_dict(&mp), model_params_dict(&err), steps, hb);
        else {
            Py_XDECREF(steps);
            Py_XDECREF(hb);
        }
    }
    vmr_fit_all_result_free(&r);
    return ret;
}

/* ------------------------------------------------- the rheometer protocols */

/* Options of the oscillation and the transient tests: each a typed value
 * with the CLI's range (cli/config.c), read from the call's options (the
 * Python layer puts Params.program's [oscillate] ... [reversal] and [run]
 * keys there first). An out-of-range value raises ValueError naming it. */
typedef struct rheo_key {
    const char *opt;
    int kind; /* 0 double, 1 long, 2 int */
    void *dst;
    double lo, hi;
} rheo_key;

static int rheo_keys_apply(PyObject *opts, const rheo_key *k, size_t n, const char *fn)
{
    for (size_t i = 0; i < n; i++) {
        int r = k[i].kind == 0 ? opt_double(opts, k[i].opt, k[i].dst)
                : k[i].kind == 1 ? opt_long(opts, k[i].opt, k[i].dst)
                                 : opt_int(opts, k[i].opt, k[i].dst);
        if (r < 0)
            return -1;
        double x = k[i].kind == 0 ? *(double *)k[i].dst : k[i].kind == 1 ? (double)*(long *)k[i].dst
                                                                         : (double)*(int *)k[i].dst;
        if (!(x >= k[i].lo && x <= k[i].hi)) {
            char b[200];
            snprintf(b, sizeof b, "%s: %s = %.17g is outside [%g, %g]", fn, k[i].opt, x, k[i].lo, k[i].hi);
            PyErr_SetString(PyExc_ValueError, b);
            return -1;
        }
    }
    return 0;
}

#define SEGMENT_KEYS "checkpoint_every", "checkpoint_wall", "check_every"

/* The segment of a protocol as the CLI's (vmr_cli_segment_opts with the
 * [run] defaults); output_every when out_every is not NULL. */
static int rheo_segment_from(PyObject *opts, vmr_segment_opts *seg, int with_output_every, const char *fn)
{
    vmr_segment_opts_default(seg);
    seg->steps = 0;
    seg->strain = 0;
    seg->output_every = 100;
    seg->checkpoint_steps = 0;
    seg->checkpoint_wall = 600;
    seg->check_every = 10000;
    rheo_key k[] = {{"checkpoint_every", 1, &seg->checkpoint_steps, 0, 1e15},
                    {"checkpoint_wall", 0, &seg->checkpoint_wall, 0, 1e9},
                    {"check_every", 1, &seg->check_every, 0, 1e15},
                    {"output_every", 1, &seg->output_every, 1, 1e15}};
    return rheo_keys_apply(opts, k, with_output_every ? 4 : 3, fn);
}

/* The protocol's start: a copy of start or prepared from the parameters,
 * saved as out/prepared.state (as the CLI saves it). */
static int rheo_start(PyObject *start, const vmr_params *p, PyObject *program, PyObject *opts, const char *dir,
                      int resume, vmr_sim **s, const char *fn)
{
    char prep[4096];
    snprintf(prep, sizeof prep, "%s/prepared.state", dir);
    if (resume) {
        /* continuing: the start state is the one the first call saved */
        int st = vmr_sim_load(prep, s);
        if (st) {
            char ctx[160];
            snprintf(ctx, sizeof ctx, "%s: continuing from prepared.state", fn);
            raise_status(st, ctx);
            return -1;
        }
        return 0;
    }
    if (protocol_start(start, p, program, opts, s) < 0)
        return -1;
    int st = vmr_mkdirs(dir);
    if (!st)
        st = vmr_sim_save(*s, prep);
    if (st) {
        vmr_sim_free(s);
        char ctx[160];
        snprintf(ctx, sizeof ctx, "%s: saving prepared.state", fn);
        raise_status(st, ctx);
        return -1;
    }
    return 0;
}

static PyArrayObject *rheo_values(PyObject *v, const char *name)
{
    PyArrayObject *a =
        (PyArrayObject *)PyArray_FROMANY(v, NPY_DOUBLE, 1, 1, NPY_ARRAY_C_CONTIGUOUS | NPY_ARRAY_ALIGNED);
    if (a && PyArray_SIZE(a) < 1) {
        PyErr_Format(PyExc_ValueError, "%s: at least one value", name);
        Py_CLEAR(a);
    }
    return a;
}

/* oscillate(params, out, amplitudes, omegas, start=None, resume=False, **options) ->
 * path of out/oscillate.csv (vmr_oscillate_sweep: point i in out/points/p%03d;
 * resume: from out/prepared.state, the done points skipped, the stopped one
 * continued from its checkpoint). */
static PyObject *py_oscillate(PyObject *mod, PyObject *args, PyObject *kw)
{
    static const char *const known[] = {"control", "cycles", "transient_cycles", "samples_per_cycle", "harmonics",
                                        SEGMENT_KEYS, PREPARE_KEYS, NULL};
    PyObject *pobj, *pathobj, *av, *wv, *start = Py_None;
    int resume = 0;
    if (!PyArg_ParseTuple(args, "OO&OO|Op:oscillate", &pobj, PyUnicode_FSConverter, &pathobj, &av, &wv, &start,
                          &resume))
        return NULL;
    PyObject *opts = kw, *ret = NULL;
    PyArrayObject *aa = NULL, *wa = NULL;
    vmr_sim *s = NULL;
    vmr_oscillate_result *res = NULL;
    int *state = NULL;
    vmr_params p;
    PyObject *program = PyObject_TypeCheck(pobj, &ParamsType) ? ((ParamsObject *)pobj)->program : NULL;
    const char *dir = PyBytes_AS_STRING(pathobj);
    vmr_oscillate_opts oo;
    vmr_oscillate_opts_default(&oo);
    if (opt_known(opts, known, "oscillate") < 0 || params_from_obj(pobj, &p) < 0)
        goto out;
    {
        static const char *const ctl[] = {"strain", "stress", NULL};
        static const int ctlv[] = {VMR_SHEAR_OSCILLATORY, VMR_SHEAR_OSC_STRESS};
        int c = VMR_SHEAR_OSCILLATORY;
        if (opt_choice(opts, "control", ctl, ctlv, &c) < 0)
            goto out;
        oo.control = c;
        rheo_key k[] = {{"cycles", 2, &oo.cycles, 1, 1e6},
                        {"transient_cycles", 2, &oo.transient_cycles, 0, 1e6},
                        {"samples_per_cycle", 2, &oo.samples_per_cycle, 4, 1e7},
                        {"harmonics", 2, &oo.nmax, 1, 15}};
        if (rheo_keys_apply(opts, k, 4, "oscillate") < 0 || rheo_segment_from(opts, &oo.segment, 0, "oscillate") < 0)
            goto out;
    }
    if (!(aa = rheo_values(av, "amplitudes")) || !(wa = rheo_values(wv, "frequencies")))
        goto out;
    int n = (int)PyArray_SIZE(aa);
    if (PyArray_SIZE(wa) != n) {
        PyErr_SetString(PyExc_ValueError, "oscillate: as many amplitudes as frequencies");
        goto out;
    }
    const double *amp = PyArray_DATA(aa), *om = PyArray_DATA(wa);
    for (int i = 0; i < n; i++) {
        vmr_oscillate_opts po = oo;
        po.amplitude = amp[i];
        po.omega = om[i];
        int st = vmr_oscillate_check(&p, &po);
        if (st) {
            char ctx[160];
            snprintf(ctx, sizeof ctx, "oscillate (point %d of %d: amplitude %g, frequency %g)", i + 1, n, amp[i],
                     om[i]);
            raise_status(st, ctx);
            goto out;
        }
    }
    res = calloc((size_t)n, sizeof *res);
    state = calloc((size_t)n, sizeof *state);
    if (!res || !state) {
        PyErr_NoMemory();
        goto out;
    }
    if (rheo_start(start, &p, program, opts, dir, resume, &s, "oscillate") < 0)
        goto out;
    nogil g;
    oo.segment.stop = stop_poll;
    oo.segment.stop_user = &g;
    char csv[4096];
    snprintf(csv, sizeof csv, "%s/oscillate.csv", dir);
    nogil_begin(&g);
    int st = vmr_oscillate_sweep(s, dir, &oo, amp, om, n, NULL, res, state);
    if (!st)
        st = vmr_oscillate_csv(csv, res, n);
    nogil_end(&g);
    if (st == VMR_ERR_INTERRUPTED)
        interrupted(&g, "oscillate");
    else if (st)
        raise_status(st, "oscillate");
    else
        ret = PyUnicode_DecodeFSDefault(csv);
out:
    free(res);
    free(state);
    Py_XDECREF(aa);
    Py_XDECREF(wa);
    vmr_sim_free(&s);
    Py_DECREF(pathobj);
    return ret;
}

enum { RK_CREEP, RK_STARTUP, RK_STEP, RK_REVERSAL };

/* rheometer(kind, params, out, values, start=None, resume=False, **options) -> path of the
 * summary table: kind 'creep' (values: the stresses sigma0), 'startup' (the
 * rates), 'step_strain' (one gamma0), 'reversal' (one rate); test i in
 * out/points/p%03d with its series table, as vmrheo creep ... writes them;
 * resume: from out/prepared.state, each test continued (vmr_creep_run ...
 * with resume = 1: completed phases skipped, a stopped one from its
 * checkpoint), as the CLI continues. */
static PyObject *py_rheometer(PyObject *mod, PyObject *args, PyObject *kw)
{
    static const char *const kinds[] = {"creep", "startup", "step_strain", "reversal"};
    static const char *const known_creep[] = {"recovery_time", "time", "B", "late_fraction", "flow_strain",
                                              "output_every", SEGMENT_KEYS, PREPARE_KEYS, NULL};
    static const char *const known_startup[] = {"strain", "linear_strain", "peak_window", "late_fraction",
                                                "output_every", SEGMENT_KEYS, PREPARE_KEYS, NULL};
    static const char *const known_step[] = {"time", "late_fraction", "output_every", SEGMENT_KEYS, PREPARE_KEYS,
                                             NULL};
    static const char *const known_rev[] = {"strain_forward", "strain_reverse", "late_fraction", "recover_fraction",
                                            "output_every", SEGMENT_KEYS, PREPARE_KEYS, NULL};
    const char *kname;
    PyObject *pobj, *pathobj, *vv, *start = Py_None;
    int resume = 0;
    if (!PyArg_ParseTuple(args, "sOO&O|Op:rheometer", &kname, &pobj, PyUnicode_FSConverter, &pathobj, &vv, &start,
                          &resume))
        return NULL;
    int kind = -1;
    for (int i = 0; i < 4; i++)
        if (strcmp(kname, kinds[i]) == 0)
            kind = i;
    if (kind < 0) {
        Py_DECREF(pathobj);
        PyErr_Format(PyExc_ValueError, "rheometer: unknown test %s", kname);
        return NULL;
    }
    const char *fn = kinds[kind];
    PyObject *opts = kw, *ret = NULL;
    PyArrayObject *va = NULL;
    vmr_sim *s = NULL;
    void *res = NULL;
    int n = 0;
    vmr_params p;
    PyObject *program = PyObject_TypeCheck(pobj, &ParamsType) ? ((ParamsObject *)pobj)->program : NULL;
    const char *dir = PyBytes_AS_STRING(pathobj);
    vmr_segment_opts seg;
    vmr_creep_opts co;
    vmr_startup_opts so;
    vmr_step_strain_opts to;
    vmr_reversal_opts ro;
    vmr_creep_opts_default(&co);
    vmr_startup_opts_default(&so);
    vmr_step_strain_opts_default(&to);
    vmr_reversal_opts_default(&ro);
    /* the CLI's defaults (cli/config.c) */
    so.peak_window = 11;
    const char *const *known = kind == RK_CREEP ? known_creep : kind == RK_STARTUP ? known_startup
                               : kind == RK_STEP ? known_step : known_rev;
    if (opt_known(opts, known, fn) < 0 || params_from_obj(pobj, &p) < 0 ||
        rheo_segment_from(opts, &seg, 1, fn) < 0 || !(va = rheo_values(vv, "values")))
        goto out;
    n = (int)PyArray_SIZE(va);
    const double *v = PyArray_DATA(va);
    int st = 0;
    if (kind == RK_CREEP) {
        co.t_creep = 500;
        co.t_recovery = 500;
        co.B = 0;
        co.late_fraction = 0.5;
        co.flow_strain = 0.02;
        rheo_key k[] = {{"time", 0, &co.t_creep, 1e-9, 1e12}, {"recovery_time", 0, &co.t_recovery, 0, 1e12},
                        {"B", 0, &co.B, 0, 1e9}, {"late_fraction", 0, &co.late_fraction, 1e-6, 1},
                        {"flow_strain", 0, &co.flow_strain, 0, 1e9}};
        if (rheo_keys_apply(opts, k, 5, fn) < 0)
            goto out;
        for (int i = 0; i < n; i++) {
            if (v[i] == 0 || !(fabs(v[i]) <= 1e6)) {
                {
                char b[300];
                snprintf(b, sizeof b, "creep: stress %.17g must be nonzero, within [-1e6, 1e6] (a creep at "
                             "sigma0 = 0 has no compliance)", v[i]);
                PyErr_SetString(PyExc_ValueError, b);
            }
                goto out;
            }
            vmr_params q = p;
            if (co.B > 0)
                q.B = co.B;
            if ((st = vmr_point_check(&q, VMR_SHEAR_STRESS, v[i])) != 0)
                break;
        }
    } else if (kind == RK_STARTUP) {
        so.strain = 2;
        so.linear_strain = 0.02;
        so.late_fraction = 0.5;
        rheo_key k[] = {{"strain", 0, &so.strain, 1e-9, 1e9}, {"linear_strain", 0, &so.linear_strain, 1e-9, 1e9},
                        {"peak_window", 2, &so.peak_window, 1, 100001},
                        {"late_fraction", 0, &so.late_fraction, 1e-6, 1}};
        if (rheo_keys_apply(opts, k, 4, fn) < 0)
            goto out;
        if (so.peak_window % 2 == 0) {
            PyErr_Format(PyExc_ValueError, "startup: peak_window = %d must be odd (a centred moving average)",
                         so.peak_window);
            goto out;
        }
        for (int i = 0; i < n; i++) {
            if (v[i] == 0 || !(fabs(v[i]) <= 1e6)) {
                {
                char b[300];
                snprintf(b, sizeof b, "startup: rate %.17g must be nonzero, within [-1e6, 1e6]", v[i]);
                PyErr_SetString(PyExc_ValueError, b);
            }
                goto out;
            }
            if ((st = vmr_point_check(&p, VMR_SHEAR_RATE, v[i])) != 0)
                break;
        }
    } else if (kind == RK_STEP) {
        to.t_relax = 200;
        to.late_fraction = 0.5;
        rheo_key k[] = {{"time", 0, &to.t_relax, 1e-9, 1e12}, {"late_fraction", 0, &to.late_fraction, 1e-6, 1}};
        if (rheo_keys_apply(opts, k, 2, fn) < 0)
            goto out;
        if (n != 1 || v[0] == 0 || !(fabs(v[0]) <= 1)) {
            {
                char b[300];
                snprintf(b, sizeof b, "step_strain: gamma0 = %.17g must be one nonzero strain within [-1, 1]", v[0]);
                PyErr_SetString(PyExc_ValueError, b);
            }
            goto out;
        }
    } else {
        ro.strain_forward = 2;
        ro.strain_reverse = 2;
        ro.late_fraction = 0.5;
        ro.recover_fraction = 0.9;
        rheo_key k[] = {{"strain_forward", 0, &ro.strain_forward, 1e-9, 1e9},
                        {"strain_reverse", 0, &ro.strain_reverse, 1e-9, 1e9},
                        {"late_fraction", 0, &ro.late_fraction, 1e-6, 1},
                        {"recover_fraction", 0, &ro.recover_fraction, 1e-6, 1}};
        if (rheo_keys_apply(opts, k, 4, fn) < 0)
            goto out;
        if (n != 1 || !(v[0] > 0 && v[0] <= 1e6)) {
            {
                char b[300];
                snprintf(b, sizeof b, "reversal: rate = %.17g must be one positive rate within (0, 1e6]", v[0]);
                PyErr_SetString(PyExc_ValueError, b);
            }
            goto out;
        }
        st = vmr_point_check(&p, VMR_SHEAR_RATE, v[0]);
    }
    if (st) {
        raise_status(st, fn);
        goto out;
    }
    size_t rsz = kind == RK_CREEP ? sizeof(vmr_creep_result) : kind == RK_STARTUP ? sizeof(vmr_startup_result)
                 : kind == RK_STEP ? sizeof(vmr_step_strain_result) : sizeof(vmr_reversal_result);
    if (!(res = calloc((size_t)n, rsz))) {
        PyErr_NoMemory();
        goto out;
    }
    if (rheo_start(start, &p, program, opts, dir, resume, &s, fn) < 0)
        goto out;
    char pts[4096], sum[4096];
    snprintf(pts, sizeof pts, "%s/points", dir);
    snprintf(sum, sizeof sum, "%s/%s_summary.csv", dir, fn);
    if ((st = vmr_mkdirs(pts)) != 0) {
        raise_status(st, fn);
        goto out;
    }
    nogil g;
    seg.stop = stop_poll;
    seg.stop_user = &g;
    co.segment = so.segment = to.segment = ro.segment = seg;
    nogil_begin(&g);
    for (int i = 0; i < n && !st; i++) {
        char pd[4200], csv[4300];
        snprintf(pd, sizeof pd, "%s/p%03d", pts, i);
        snprintf(csv, sizeof csv, "%s/%s.csv", pd, fn);
        if (kind == RK_CREEP) {
            vmr_creep_result *x = (vmr_creep_result *)res + i;
            co.sigma0 = v[i];
            st = vmr_creep_run(s, pd, &co, resume, x);
            if (!st)
                st = vmr_creep_write_csv(csv, x);
        } else if (kind == RK_STARTUP) {
            vmr_startup_result *x = (vmr_startup_result *)res + i;
            so.rate = v[i];
            st = vmr_startup_run(s, pd, &so, resume, x);
            if (!st)
                st = vmr_startup_write_csv(csv, x);
        } else if (kind == RK_STEP) {
            to.gamma0 = v[0];
            st = vmr_step_strain_run(s, pd, &to, resume, res);
            if (!st)
                st = vmr_step_strain_write_csv(csv, res);
        } else {
            ro.rate = v[0];
            st = vmr_reversal_run(s, pd, &ro, resume, res);
            if (!st)
                st = vmr_reversal_write_csv(csv, res);
        }
    }
    if (!st)
        st = kind == RK_CREEP     ? vmr_creep_table_csv(sum, res, n)
             : kind == RK_STARTUP ? vmr_startup_table_csv(sum, res, n)
             : kind == RK_STEP    ? vmr_step_strain_table_csv(sum, res, 1)
                                  : vmr_reversal_table_csv(sum, res, 1);
    nogil_end(&g);
    if (st == VMR_ERR_INTERRUPTED)
        interrupted(&g, fn);
    else if (st)
        raise_status(st, fn);
    else
        ret = PyUnicode_DecodeFSDefault(sum);
out:
    if (res) {
        for (int i = 0; i < n; i++) {
            if (kind == RK_CREEP)
                vmr_creep_result_free((vmr_creep_result *)res + i);
            else if (kind == RK_STARTUP)
                vmr_startup_result_free((vmr_startup_result *)res + i);
            else if (kind == RK_STEP && i == 0)
                vmr_step_strain_result_free(res);
            else if (kind == RK_REVERSAL && i == 0)
                vmr_reversal_result_free(res);
        }
        free(res);
    }
    Py_XDECREF(va);
    vmr_sim_free(&s);
    Py_DECREF(pathobj);
    return ret;
}

/* hexagonal_shear_modulus(params, convention) -> G of the relaxed hexagonal tissue */
static PyObject *py_hexagonal_shear_modulus(PyObject *mod, PyObject *args)
{
    PyObject *pobj, *co = Py_None;
    if (!PyArg_ParseTuple(args, "O|O:hexagonal_shear_modulus", &pobj, &co))
        return NULL;
    vmr_params p;
    if (params_from_obj(pobj, &p) < 0)
        return NULL;
    int c = p.stress_convention;
    if (co != Py_None && conv_arg(co, &c) < 0)
        return NULL;
    return PyFloat_FromDouble(vmr_hexagonal_shear_modulus(&p, c));
}

/* ------------------------------------------------------------------ module */

static PyObject *py_version(PyObject *m, PyObject *noargs) { return PyUnicode_FromString(vmr_version()); }
static PyObject *py_simd(PyObject *m, PyObject *noargs) { return PyUnicode_FromString(vmr_simd()); }

static PyObject *py_cell_field_names(PyObject *m, PyObject *noargs)
{
    PyObject *l = PyList_New(0);
    for (int i = 0; l; i++) {
        const char *n = vmr_cell_field_name(i);
        if (!n)
            break;
        PyObject *s = PyUnicode_FromString(n);
        if (!s || PyList_Append(l, s) < 0)
            Py_CLEAR(l);
        Py_XDECREF(s);
    }
    return l;
}

/* bench_step(sim, n): n calls of vmr_sim_step from C, for the overhead benchmark */
static PyObject *py_bench_c_steps(PyObject *m, PyObject *args)
{
    PyObject *so;
    long n;
    if (!PyArg_ParseTuple(args, "O!l", &SimType, &so, &n))
        return NULL;
    SimObject *self = (SimObject *)so;
    if (sim_ready(self) < 0)
        return NULL;
    double t0 = mono_now();
    for (long i = 0; i < n; i++) {
        int st = vmr_sim_step(self->s);
        if (st)
            return raise_status(st, "step");
    }
    return PyFloat_FromDouble(mono_now() - t0);
}

static PyMethodDef module_methods[] = {
    {"version", py_version, METH_NOARGS, "The library's version."},
    {"simd", py_simd, METH_NOARGS, "The SIMD level of the hot kernels."},
    {"cell_field_names", py_cell_field_names, METH_NOARGS, "The library's per-cell field names."},
    {"steady_point", (PyCFunction)(void (*)(void))py_steady_point, METH_VARARGS | METH_KEYWORDS, NULL},
    {"flow_curve", (PyCFunction)(void (*)(void))py_flow_curve, METH_VARARGS | METH_KEYWORDS, NULL},
    {"relax", (PyCFunction)(void (*)(void))py_relax, METH_VARARGS | METH_KEYWORDS, NULL},
    {"sweep_point", (PyCFunction)(void (*)(void))py_sweep_point, METH_VARARGS | METH_KEYWORDS, NULL},
    {"sweep_merge", py_sweep_merge, METH_VARARGS, NULL},
    {"oscillate", (PyCFunction)(void (*)(void))py_oscillate, METH_VARARGS | METH_KEYWORDS, NULL},
    {"rheometer", (PyCFunction)(void (*)(void))py_rheometer, METH_VARARGS | METH_KEYWORDS, NULL},
    {"hexagonal_shear_modulus", py_hexagonal_shear_modulus, METH_VARARGS,
     "hexagonal_shear_modulus(params, convention=None)\n\nThe analytic shear modulus of the relaxed hexagonal tissue "
     "(vmr_hexagonal_shear_modulus)."},
    {"model_params", py_model_params, METH_VARARGS, NULL},
    {"model_flowcurve", py_model_flowcurve, METH_VARARGS, NULL},
    {"model_ratecurve", py_model_ratecurve, METH_VARARGS, NULL},
    {"model_classify", py_model_classify, METH_VARARGS, NULL},
    {"model_dst", py_model_dst, METH_VARARGS, NULL},
    {"model_phase", (PyCFunction)(void (*)(void))py_model_phase, METH_VARARGS | METH_KEYWORDS, NULL},
    {"model_scalars", py_model_scalars, METH_VARARGS, NULL},
    {"fit_all", (PyCFunction)(void (*)(void))py_fit_all, METH_VARARGS | METH_KEYWORDS, NULL},
    {"fit_classify", py_fit_classify, METH_VARARGS, NULL},
    {"_bench_c_steps", py_bench_c_steps, METH_VARARGS, NULL},
    {NULL}};

static struct PyModuleDef moduledef = {PyModuleDef_HEAD_INIT, .m_name = "vmrheo._core",
                                       .m_doc = "The C extension over libvmrheo (docs/python.md).", .m_size = -1,
                                       .m_methods = module_methods};

PyMODINIT_FUNC PyInit__core(void);
PyMODINIT_FUNC PyInit__core(void)
{
    import_array();
    if (PyType_Ready(&ParamsType) < 0 || PyType_Ready(&SimType) < 0)
        return NULL;
    PyObject *m = PyModule_Create(&moduledef);
    if (!m)
        return NULL;
    Py_INCREF(&ParamsType);
    Py_INCREF(&SimType);
    if (PyModule_AddObject(m, "Params", (PyObject *)&ParamsType) < 0 ||
        PyModule_AddObject(m, "Simulation", (PyObject *)&SimType) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
