/* Helpers shared by the tests. */
#ifndef VMR_TESTUTIL_H
#define VMR_TESTUTIL_H
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include "vmrheo/sim.h"

/* Make a fresh temporary directory under the build tree; returns its path (static buffer per call index). */
char *vmr_test_tmpdir(const char *tag);
/* Run a shell command, return its exit status (or -1). */
int vmr_test_system(const char *fmt, ...);
/* Whether the bytes b[0..len) contain the string s (a record name in a state file). */
int vmr_test_has_bytes(const unsigned char *b, size_t len, const char *s);
/* Relative difference |a-b| / max(|a|,|b|,floor). */
double vmr_test_reldiff(double a, double b, double floor);
/* Regular hexagons: periodic Voronoi tessellation of a triangular lattice of
 * nx x ny points with spacing a (ny even), one species of A0 = 1. */
vmr_sim *vmr_test_hex_tissue(double p0, int nx, int ny, double a);
/* Largest error of the forces against central finite differences (step h)
 * of the energy, relative to the largest force. */
double vmr_test_force_fd_error(vmr_sim *s, double h);
#endif

/* The simulation through its state file's bytes (vmr_sim_serialize, then
 * vmr_sim_deserialize): a new one as a resumed run would load it, or NULL. */
vmr_sim *vmr_test_reload(vmr_sim *s);
/* A disordered tissue of N cells with the paper's defaults, p0 and seed set. */
vmr_sim *vmr_test_sim(int N, double p0, uint64_t seed);
