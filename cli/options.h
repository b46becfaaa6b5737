/* The one option parser of the commands: getopt_long behind a table of the
 * command's options, which also prints the options part of its --help; the
 * standard -h/--help, the program's message format for unknown options and
 * missing values, and strict numbers.
 *
 *     enum { OPT_OUT = VMR_CLI_OPT_LONG, OPT_PNG };
 *     static const vmr_cli_option opts[] = {
 *         {"out", "BASE", OPT_OUT, "write BASE.png"}, {"png", NULL, OPT_PNG, "only PNG"},
 *         {NULL, NULL, 0, NULL}};
 *     vmr_cli_parser p;
 *     vmr_cli_parser_init(&p, argc, argv, opts);
 *     for (int k; (k = vmr_cli_parser_next(&p)) != VMR_CLI_OPT_END;)
 *         switch (k) {
 *         case VMR_CLI_OPT_HELP: printf("usage: ...\n"); vmr_cli_options_print(stdout, opts); return VMR_EXIT_OK;
 *         case VMR_CLI_OPT_ARG: ... p.value is a positional argument ...
 *         case OPT_OUT: out = p.value; break;
 *         ...
 *         default: return VMR_EXIT_USAGE; (VMR_CLI_OPT_BAD: already reported)
 *         }
 *
 * Options and positional arguments may come in any order ("--" ends the
 * options); a value is "--name VALUE" or "--name=VALUE"; a long option may be
 * abbreviated to any unique prefix (getopt_long's rule). */
#ifndef VMR_CLI_OPTIONS_H
#define VMR_CLI_OPTIONS_H
#include <getopt.h>
#include <stdio.h>

/* What vmr_cli_parser_next returns besides an option's key. */
enum {
    VMR_CLI_OPT_END = -1, /* no arguments left */
    VMR_CLI_OPT_ARG = 1,  /* a positional argument, in value */
    VMR_CLI_OPT_HELP = 2, /* -h or --help: print the help on stdout, exit VMR_EXIT_OK */
    VMR_CLI_OPT_BAD = 3,  /* an unknown option or a missing value, already reported: exit VMR_EXIT_USAGE */
    /* first key free for long-only options (short ones use their letter) */
    VMR_CLI_OPT_LONG = 256
};

/* One option: --name, the name of its value, and the key vmr_cli_parser_next
 * returns for it: a letter (then -letter is accepted too) or a code >=
 * VMR_CLI_OPT_LONG. A table ends with a NULL name; help (-h) is added by the
 * parser and by vmr_cli_options_print. */
typedef struct vmr_cli_option {
    const char *name; /* without the "--" */
    const char *arg;  /* the value's name in the help ("FILE", "lines|points"); NULL: a flag */
    int key;
    const char *help; /* its line in --help; a '\n' starts a continuation line */
} vmr_cli_option;

#define VMR_CLI_MAX_OPTIONS 64

/* The parser's state: value and name describe what the last call returned. */
typedef struct vmr_cli_parser {
    const char *value; /* the option's value, or the positional argument */
    const char *name;  /* the option as messages name it ("--out") */
    /* private */
    int argc;
    char **argv;
    int rest;     /* after "--": the next positional argument */
    int too_many; /* the table has more than VMR_CLI_MAX_OPTIONS options */
    struct option longopts[VMR_CLI_MAX_OPTIONS + 2];
    char shortopts[3 * VMR_CLI_MAX_OPTIONS + 8];
    char namebuf[128];
} vmr_cli_parser;

/* Start parsing argv[1..argc-1] (argv[0] is the command's name) against opts.
 * Resets getopt's state, so commands may parse in turn. */
void vmr_cli_parser_init(vmr_cli_parser *p, int argc, char **argv, const vmr_cli_option *opts);
/* The next option's key, or VMR_CLI_OPT_ARG, _HELP, _BAD (after the message
 * "vmrheo CMD: error: unknown option '--x' (try 'vmrheo CMD --help')"), _END. */
int vmr_cli_parser_next(vmr_cli_parser *p);
/* The current option's value as a finite number in [lo, hi] or an integer in
 * [lo, hi] (vmr_cli_option_number / _integer of config.h: the whole text must
 * be the number); 0, or VMR_EXIT_USAGE after a message naming the option. */
int vmr_cli_parser_number(const vmr_cli_parser *p, double lo, double hi, double *out);
int vmr_cli_parser_integer(const vmr_cli_parser *p, long lo, long hi, long *out);
/* The options part of a --help text: one "  --name ARG  help" entry per
 * option of the table, then -h, --help. */
void vmr_cli_options_print(FILE *f, const vmr_cli_option *opts);
/* The index of the current option's value in the NULL-terminated names;
 * VMR_EXIT_USAGE after a message listing them when it is none of them. */
int vmr_cli_parser_choice(const vmr_cli_parser *p, const char *const *names, int *index);
#endif
