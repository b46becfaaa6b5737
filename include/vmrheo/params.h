/* vmrheo: parameter descriptors.
 *
 * One descriptor (vmr_param) says everything about one parameter: its
 * configuration key (section.key), its C type and place in a struct
 * (offset), its default, its allowed range, unit and meaning, the names of
 * a choice mapped to enum values, and its record in the state file. A table
 * of descriptors drives defaults, single-key checks, get and set by name
 * (text in, shortest round-trip text out), a typed visitor, the state file's
 * parameter records, the program's configuration sections, run.json and
 * docs/config.md: a parameter is written down once.
 *
 * The library's table describes every field of vmr_params
 * (vmr_params_table); a program describes its own options with the same type
 * over its own struct (the vmrheo program does, cli/config.c), and the
 * functions vmr_param_* work on any such table.
 */
#ifndef VMRHEO_PARAMS_H
#define VMRHEO_PARAMS_H

#include <stddef.h>
#include <stdint.h>
#include "vmrheo/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The C type of a parameter's value. */
enum vmr_param_type {
    VMR_PARAM_INT = 0, /* int */
    VMR_PARAM_LONG,    /* long */
    VMR_PARAM_DOUBLE,  /* double */
    VMR_PARAM_UINT64,  /* uint64_t; text read by strtoull (decimal, 0x hex, leading 0 octal) */
    VMR_PARAM_LIST,    /* double[max_count] at offset, the number of entries an int at count_offset */
    VMR_PARAM_CHOICE,  /* int holding the enum value of one of the named choices */
    VMR_PARAM_NAMES    /* char[size]: a name or a comma-separated list of names (registries) */
};

/* flags */
#define VMR_PARAM_LO_OPEN 1u     /* the range excludes lo */
#define VMR_PARAM_HI_OPEN 2u     /* the range excludes hi */
#define VMR_PARAM_REC_OPTIONAL 4u /* state record added later: absent in a file means the default */
#define VMR_PARAM_REC_SPARSE 8u  /* state record written only when the value is not the default */
/* state record added later with a default that changes the results (dynamics.noise): absent in a
 * file means lo, what the files from before the record ran; written only when the value is not lo,
 * so such files keep their bytes. For INT parameters. */
#define VMR_PARAM_REC_LEGACY_LO 16u

/* One name of a choice and the enum value it stands for. */
typedef struct vmr_param_choice {
    const char *name;
    int value;
} vmr_param_choice;

typedef struct vmr_param vmr_param;
struct vmr_param {
    const char *section, *key; /* configuration key "section.key" */
    int type;                  /* enum vmr_param_type */
    size_t offset;             /* of the value in the described struct */
    double def;                /* default of a number, or the enum value of a choice */
    const char *def_text;      /* default of a LIST or NAMES parameter, as text */
    double lo, hi;             /* range of a number or of each list entry (+-HUGE_VAL: unbounded);
                                * values must be finite; UINT64 is not range-checked */
    unsigned flags;            /* VMR_PARAM_* above */
    const char *unit;          /* in simulation units (docs/config.md); "-": none */
    const char *doc;           /* meaning, one or more sentences */
    const vmr_param_choice *choices; /* CHOICE: the names, ended by {NULL, 0} */
    size_t count_offset;       /* LIST: offset of the int number of entries */
    int min_count, max_count;  /* LIST: allowed number of entries (max: the array's length) */
    size_t size;               /* NAMES: size of the char buffer, terminator included */
    /* extra check of a value that the range cannot say (e.g. names known to a
     * registry); NULL: none. 0, or a vmr_status with a detail naming the key */
    int (*check)(const vmr_param *d, const void *base);
    const char *record;        /* state-file record of the value; NULL: not saved */
    const char *count_record;  /* LIST: state-file record of the number of entries */
    int record_count;          /* values in the record (an array holding this parameter); 0: 1 */
};

/* A value as the visitor sees it. */
typedef struct vmr_param_value {
    int type;            /* enum vmr_param_type */
    long long i;         /* INT, LONG, CHOICE (the enum value) */
    uint64_t u;          /* UINT64 */
    double d;            /* DOUBLE */
    const double *list;  /* LIST: count entries */
    int count;
    const char *text;    /* CHOICE: the choice's name; NAMES: the text */
} vmr_param_value;

/* ---- any table over any struct (base: the struct's address) ---- */

/* Set the default of d in base (a LIST or NAMES default is parsed from def_text). */
VMR_API void vmr_param_set_default(const vmr_param *d, void *base);
/* Set every default of a table of n descriptors. */
VMR_API void vmr_param_table_defaults(const vmr_param *t, int n, void *base);
/* Parse text into the value of d in base: 0, or VMR_ERR_INVALID with a detail
 * naming the key ("shear.rate: 'x' is not a number", "tissue.N = 3 is out of
 * range [4, 5e+07]"); base is unchanged then. The range and the check hook
 * are applied; choices are case-insensitive; lists are comma-separated. */
VMR_API int vmr_param_set_text(const vmr_param *d, void *base, const char *text);
/* The value of d in base as text into buf (size n): numbers in the shortest
 * of %.15g / %.17g that reads back as the same double, integers in decimal,
 * lists as "a, b", a choice by its name. Returns the length (as snprintf). */
VMR_API int vmr_param_get_text(const vmr_param *d, const void *base, char *buf, size_t n);
/* Check the value of d in base against its range, count and check hook:
 * 0, or VMR_ERR_INVALID with a detail naming the key. */
VMR_API int vmr_param_check(const vmr_param *d, const void *base);
/* The typed value of d in base (pointers into base). */
VMR_API void vmr_param_value_of(const vmr_param *d, const void *base, vmr_param_value *v);
/* Name of the choice of d with enum value v, or NULL; the enum value of a name (case-insensitive) into *v: 0 or -1. */
VMR_API const char *vmr_param_choice_name(const vmr_param *d, int v);
VMR_API int vmr_param_choice_value(const vmr_param *d, const char *name, int *v);
/* The allowed values of d as text: "[4, 5e+07]", "(0, 20)", "one of rate, stress",
 * "list of 1 to 8 numbers in (0, inf)", ... Returns the length (as snprintf). */
VMR_API int vmr_param_range_text(const vmr_param *d, char *buf, size_t n);
/* Format a double as the shortest of %.15g / %.17g that reads back the same. */
VMR_API void vmr_param_fmt_double(double x, char *buf, size_t n);
/* The descriptor of "section.key" in a table of n, or NULL. */
VMR_API const vmr_param *vmr_param_table_find(const vmr_param *t, int n, const char *name);

/* ---- the library's table of vmr_params ---- */

struct vmr_params;
/* Every field of vmr_params, in the order of the configuration and the state
 * file; *count (may be NULL) receives the number of descriptors. */
VMR_API const vmr_param *vmr_params_table(int *count);
/* The descriptor of "section.key" ("tissue.p0"), or NULL. */
VMR_API const vmr_param *vmr_params_find(const char *name);
/* Set one parameter by name from text: 0, or VMR_ERR_INVALID with a detail
 * naming the key (an unknown key too). Cross-key checks are left to
 * vmr_params_check. */
VMR_API int vmr_params_set(struct vmr_params *p, const char *name, const char *text);
/* One parameter by name as text into buf (size n): its length, or -1 (detail set) for an unknown key. */
VMR_API int vmr_params_get(const struct vmr_params *p, const char *name, char *buf, size_t n);
/* Call fn for every parameter, in table order, with its typed value. */
VMR_API void vmr_params_visit(const struct vmr_params *p,
                              void (*fn)(const vmr_param *d, const vmr_param_value *v, void *user), void *user);

#ifdef __cplusplus
}
#endif
#endif
