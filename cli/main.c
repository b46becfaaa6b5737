/* vmrheo: the program's entry point. The commands are in the table of
 * commands.c, which also dispatches; docs/architecture.md, "The program". */
#include "cli.h"

int main(int argc, char **argv) { return vmr_cli_dispatch(argc, argv); }
