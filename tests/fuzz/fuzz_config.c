/* Fuzz target: the CLI's configuration parser (cli/config.c over inih).
 *
 * The input is INI text. It is parsed over the defaults and validated; then
 * each of its lines is also applied as a --set override. Whatever state
 * either path leaves, the configuration text vmrheo writes from it (the one
 * stored in checkpoints and compared by flowcurve manifests) must read back
 * to the very same text: a checkpoint must resume with the configuration it
 * was written with.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config.h"
#include "fuzz.h"

static void round_trip(const vmr_cli_config *c)
{
    char *t1 = vmr_cli_config_text(c);
    if (!t1)
        return;
    vmr_cli_config d;
    char err[1024];
    vmr_cli_config_default(&d);
    if (vmr_cli_config_load_string(&d, t1, "written config", err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        fuzz_fail("the configuration text vmrheo writes does not read back");
    }
    char *t2 = vmr_cli_config_text(&d);
    if (t2 && strcmp(t1, t2) != 0)
        fuzz_fail("the configuration text changes when read back");
    free(t1);
    free(t2);
}

static void count_key(const char *sec, const char *key, const char *val, void *u)
{
    (void)sec;
    (void)key;
    *(size_t *)u += strlen(val);
}

static void use(const vmr_cli_config *c)
{
    char err[1024];
    (void)vmr_cli_config_validate(c, err, sizeof err);
    round_trip(c);
    size_t total = 0;
    vmr_cli_config_foreach(c, count_key, &total);
    FILE *devnull = fopen("/dev/null", "w");
    if (devnull) {
        vmr_cli_config_print(c, devnull, 1);
        fclose(devnull);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text)
        return 0;
    memcpy(text, data, size);
    text[size] = '\0';

    vmr_cli_config c;
    char err[1024];
    vmr_cli_config_default(&c);
    (void)vmr_cli_config_load_string(&c, text, "fuzz", err, sizeof err);
    use(&c);

    /* every line as a command-line override */
    vmr_cli_config_default(&c);
    char *save = NULL;
    for (char *line = strtok_r(text, "\n", &save); line; line = strtok_r(NULL, "\n", &save))
        (void)vmr_cli_config_override(&c, line, err, sizeof err);
    use(&c);
    free(text);
    return 0;
}
