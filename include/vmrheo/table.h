/* vmrheo: a CSV table read by column name.
 *
 * The fits (vmrheo/fit.h), `vmrheo plot` and the resume of a flow curve read
 * the CSV files that vmrheo writes through this one reader: the first line
 * names the columns, fields are separated by commas, cells are read as text
 * or as finite numbers, and every failure names file, line and column.
 */
#ifndef VMRHEO_TABLE_H
#define VMRHEO_TABLE_H

#include <stddef.h>
#include "vmrheo/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A CSV file held in memory, read by column name. */
typedef struct vmr_table vmr_table;

/* Read a CSV file whose first line names the columns. */
VMR_API int vmr_table_read(const char *path, vmr_table **out);

/* Free a table and set *t to NULL. */
VMR_API void vmr_table_free(vmr_table **t);

/* Number of data rows. */
VMR_API size_t vmr_table_rows(const vmr_table *t);

/* Index of a column, or -1 when absent. */
VMR_API int vmr_table_column(const vmr_table *t, const char *name);

/* Text of a cell. */
VMR_API const char *vmr_table_text(const vmr_table *t, size_t row, int col);

/* Cell as a finite number; with allow_missing, an empty or "nan" cell gives
 * NaN. The detail names file, line and column on failure. */
VMR_API int vmr_table_number(const vmr_table *t, size_t row, int col, int allow_missing,
                             double *v);

/* Line number in the file of a data row (for messages). */
VMR_API size_t vmr_table_line(const vmr_table *t, size_t row);

/* Path the table was read from. */
VMR_API const char *vmr_table_path(const vmr_table *t);

/* The reader's former names (when it lived in model.h as the fits' reader),
 * kept as aliases so that code written against them still builds. New code
 * uses the vmr_table_* names. */
#ifndef VMR_NO_DEPRECATED_NAMES
#define vmr_fit_table vmr_table
#define vmr_fit_table_read vmr_table_read
#define vmr_fit_table_free vmr_table_free
#define vmr_fit_table_rows vmr_table_rows
#define vmr_fit_table_column vmr_table_column
#define vmr_fit_table_text vmr_table_text
#define vmr_fit_table_number vmr_table_number
#define vmr_fit_table_line vmr_table_line
#define vmr_fit_table_path vmr_table_path
#endif

#ifdef __cplusplus
}
#endif
#endif
