/* Fuzz target: the CSV table reader of `vmrheo fit` (vmr_table_read and
 * the cell accessors, src/model_io.c).
 *
 * The reader takes a path, so the input goes to a scratch file. Every cell is
 * then read as text and as a number (with and without missing values
 * allowed), the column names the fit commands look for are looked up, and
 * out-of-range rows and columns are asked for. A number the reader accepts
 * must be finite, or NaN where missing values are allowed.
 */
#include <math.h>
#include <string.h>

#include "fuzz.h"
#include "vmrheo/table.h"

static const char *const columns[] = {
    "sigma", "gdot", "sigma_err", "gdot_err", "control", "steady", "p0", "T", "tau",
    "tau_err", "pstar", "pstar_err", "point", "direction", "target", "seed", "",
};

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_scratch_file(data, size);
    if (!path)
        return 0;
    vmr_table *t = NULL;
    if (vmr_table_read(path, &t) != VMR_OK) {
        if (t)
            fuzz_fail("vmr_table_read failed but returned a table");
        return 0;
    }
    if (!t)
        fuzz_fail("vmr_table_read succeeded without a table");
    size_t rows = vmr_table_rows(t);
    for (size_t i = 0; i < sizeof columns / sizeof columns[0]; i++) {
        int c = vmr_table_column(t, columns[i]);
        if (c >= 0 && rows > 0 && !vmr_table_text(t, 0, c))
            fuzz_fail("a column found by name has no cell");
    }
    for (size_t r = 0; r <= rows; r++) {
        if (r < rows && vmr_table_line(t, r) == 0)
            fuzz_fail("a row has no line number");
        for (int c = -1;; c++) {
            const char *s = vmr_table_text(t, r, c);
            double v;
            int st0 = vmr_table_number(t, r, c, 0, &v);
            if (st0 == VMR_OK && !isfinite(v))
                fuzz_fail("a cell read as a non-finite number");
            int st1 = vmr_table_number(t, r, c, 1, &v);
            if (st1 == VMR_OK && !isfinite(v) && !isnan(v))
                fuzz_fail("a cell read as an infinite number");
            if (!s) {
                if (st0 == VMR_OK || st1 == VMR_OK)
                    fuzz_fail("a missing cell read as a number");
                if (c >= 0)
                    break;
                continue;
            }
            (void)strlen(s);
        }
    }
    (void)vmr_table_path(t);
    vmr_table_free(&t);
    if (t)
        fuzz_fail("vmr_table_free did not clear the pointer");
    return 0;
}
