/* The commands' option parser (options.h): getopt_long in its "return
 * positional arguments in order" mode, messages in the program's format. */
#define _POSIX_C_SOURCE 200809L
#include "options.h"
#include <string.h>
#include "cli.h"
#include "config.h"

void vmr_cli_parser_init(vmr_cli_parser *p, int argc, char **argv, const vmr_cli_option *opts)
{
    memset(p, 0, sizeof *p);
    p->argc = argc;
    p->argv = argv;
    /* '-': positional arguments come back in order (as 1), whatever
     * POSIXLY_CORRECT says; ':': a missing value is told from an unknown option */
    size_t ns = 0, nl = 0;
    p->shortopts[ns++] = '-';
    p->shortopts[ns++] = ':';
    p->shortopts[ns++] = 'h';
    for (size_t i = 0; opts && opts[i].name; i++) {
        if (nl == VMR_CLI_MAX_OPTIONS) {
            p->too_many = 1;
            break;
        }
        p->longopts[nl++] = (struct option){opts[i].name, opts[i].arg ? required_argument : no_argument,
                                            NULL, opts[i].key};
        int k = opts[i].key;
        if (k > 0 && k < 128 && k != 'h' && ns + 3 < sizeof p->shortopts) {
            p->shortopts[ns++] = (char)k;
            if (opts[i].arg)
                p->shortopts[ns++] = ':';
        }
    }
    p->longopts[nl++] = (struct option){"help", no_argument, NULL, 'h'};
    p->longopts[nl] = (struct option){NULL, 0, NULL, 0};
    p->shortopts[ns] = '\0';
    /* glibc: 0 re-initialises getopt completely (a second parse in the process) */
    optind = 0;
    opterr = 0;
}

/* "--name" of the option with key k (a short option's long name). */
static const char *name_of_key(vmr_cli_parser *p, int k)
{
    for (const struct option *o = p->longopts; o->name; o++)
        if (o->val == k) {
            snprintf(p->namebuf, sizeof p->namebuf, "--%s", o->name);
            return p->namebuf;
        }
    snprintf(p->namebuf, sizeof p->namebuf, "-%c", k);
    return p->namebuf;
}

/* Say what is wrong with the option text (an element of argv). */
static void report_bad(vmr_cli_parser *p, const char *text, int missing)
{
    const char *cmd = p->argv[0];
    if (missing) {
        vmr_cli_error("option '%s' needs a value (try 'vmrheo %s --help')", text, cmd);
        return;
    }
    if (strncmp(text, "--", 2) == 0) {
        const char *eq = strchr(text, '=');
        size_t n = eq ? (size_t)(eq - text - 2) : strlen(text + 2);
        int matches = 0;
        char list[512] = "";
        for (const struct option *o = p->longopts; o->name; o++) {
            if (strncmp(o->name, text + 2, n) != 0)
                continue;
            if (strlen(o->name) == n && eq && o->has_arg == no_argument) {
                vmr_cli_error("option '--%s' takes no value (try 'vmrheo %s --help')", o->name, cmd);
                return;
            }
            size_t l = strlen(list);
            snprintf(list + l, sizeof list - l, "%s--%s", matches ? ", " : "", o->name);
            matches++;
        }
        if (matches > 1) {
            vmr_cli_error("option '%.*s' is ambiguous: %s (try 'vmrheo %s --help')", (int)(n + 2), text, list,
                          cmd);
            return;
        }
        vmr_cli_error("unknown option '%.*s' (try 'vmrheo %s --help')", (int)(n + 2), text, cmd);
        return;
    }
    vmr_cli_error("unknown option '%s' (try 'vmrheo %s --help')", text, cmd);
}

int vmr_cli_parser_next(vmr_cli_parser *p)
{
    p->value = p->name = NULL;
    if (p->too_many) {
        vmr_cli_error("internal error: more than %d options (VMR_CLI_MAX_OPTIONS)", VMR_CLI_MAX_OPTIONS);
        return VMR_CLI_OPT_BAD;
    }
    if (p->rest) {
        if (p->rest >= p->argc)
            return VMR_CLI_OPT_END;
        p->value = p->argv[p->rest++];
        return VMR_CLI_OPT_ARG;
    }
    int idx = -1;
    int k = getopt_long(p->argc, p->argv, p->shortopts, p->longopts, &idx);
    switch (k) {
    case -1:
        /* only "--" stops this mode early: what follows is positional */
        if (optind < p->argc) {
            p->rest = optind;
            return vmr_cli_parser_next(p);
        }
        return VMR_CLI_OPT_END;
    case 1:
        p->value = optarg;
        return VMR_CLI_OPT_ARG;
    case 'h':
        return VMR_CLI_OPT_HELP;
    case ':':
    case '?': {
        /* the element read last: a long option (also one given a value it
         * does not take: optopt is its key then), or a short one alone */
        const char *text = optind > 0 && optind <= p->argc ? p->argv[optind - 1] : "?";
        char shortname[3] = {'-', (char)optopt, '\0'};
        if (k == '?' && optopt > 0 && optopt < 128 && strncmp(text, "--", 2) != 0)
            text = shortname;
        report_bad(p, text, k == ':');
        return VMR_CLI_OPT_BAD;
    }
    default:
        p->value = optarg;
        p->name = idx >= 0 ? (snprintf(p->namebuf, sizeof p->namebuf, "--%s", p->longopts[idx].name), p->namebuf)
                           : name_of_key(p, k);
        return k;
    }
}

int vmr_cli_parser_number(const vmr_cli_parser *p, double lo, double hi, double *out)
{
    return vmr_cli_option_number(p->argv[0], p->name, p->value, lo, hi, out) ? VMR_EXIT_USAGE : VMR_EXIT_OK;
}

int vmr_cli_parser_integer(const vmr_cli_parser *p, long lo, long hi, long *out)
{
    return vmr_cli_option_integer(p->argv[0], p->name, p->value, lo, hi, out) ? VMR_EXIT_USAGE : VMR_EXIT_OK;
}

int vmr_cli_parser_choice(const vmr_cli_parser *p, const char *const *names, int *index)
{
    for (int i = 0; names[i]; i++)
        if (strcmp(p->value, names[i]) == 0) {
            *index = i;
            return VMR_EXIT_OK;
        }
    char list[512] = "";
    for (int i = 0; names[i]; i++) {
        size_t l = strlen(list);
        snprintf(list + l, sizeof list - l, "%s%s", i == 0 ? "" : names[i + 1] ? ", " : " or ", names[i]);
    }
    vmr_cli_error("%s: '%s' is not %s", p->name, p->value, list);
    return VMR_EXIT_USAGE;
}

/* Where the help texts of options start. */
#define HELP_COLUMN 24

/* One entry: the option column, then the help from HELP_COLUMN on (on the next
 * line when the column is too wide), continuation lines aligned with it. */
static void print_entry(FILE *f, int key, const char *name, const char *arg, const char *help)
{
    char col[256];
    int n = key > 0 && key < 128 ? snprintf(col, sizeof col, "  -%c, --%s", key, name)
                                 : snprintf(col, sizeof col, "  --%s", name);
    if (arg && n > 0 && (size_t)n < sizeof col)
        n += snprintf(col + n, sizeof col - (size_t)n, " %s", arg);
    fputs(col, f);
    /* two blanks at least between the option column and its text */
    if (n + 2 > HELP_COLUMN)
        fprintf(f, "\n%*s", HELP_COLUMN, "");
    else
        fprintf(f, "%*s", HELP_COLUMN - n, "");
    for (const char *h = help ? help : ""; *h; h++) {
        fputc(*h, f);
        if (*h == '\n')
            fprintf(f, "%*s", HELP_COLUMN, "");
    }
    fputc('\n', f);
}

void vmr_cli_options_print(FILE *f, const vmr_cli_option *opts)
{
    for (size_t i = 0; opts && opts[i].name; i++)
        print_entry(f, opts[i].key, opts[i].name, opts[i].arg, opts[i].help);
    print_entry(f, 'h', "help", NULL, "this text");
}
