/* Export of configurations as VTK XML PolyData (.vtp, ASCII) for ParaView.
 *
 * Every cell gets its own unwrapped copy of its vertices, so a cell that
 * crosses the periodic boundary is one whole polygon (it sticks out of the
 * box) instead of a polygon with edges across the whole box. Plain text: in
 * the core library (libvmrheo), no backend needed.
 */
#include "vmrheo/export.h"

#include <stdlib.h>

#include "buf.h"
#include "export_cells.h"

/* Field names are checked for control characters; the XML specials remain. */
static void xml_name(vmr_buf *b, const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '&': vmr_buf_printf(b, "&amp;"); break;
        case '<': vmr_buf_printf(b, "&lt;"); break;
        case '>': vmr_buf_printf(b, "&gt;"); break;
        case '"': vmr_buf_printf(b, "&quot;"); break;
        default: vmr_buf_printf(b, "%c", *s);
        }
    }
}

/* Full precision, so that a round trip through the file is exact. */
static void doubles(vmr_buf *b, const double *v, int n, int per_line)
{
    for (int i = 0; i < n; i++)
        vmr_buf_printf(b, "%.17g%s", v[i], (i + 1) % per_line == 0 || i + 1 == n ? "\n" : " ");
}

int vmr_sim_write_vtp(vmr_sim *s, const vmr_field *fields, int nfields, const char *path)
{
    if (!s || !path || !path[0])
        return vmr_fail(VMR_ERR_INVALID, "vtp: no simulation or path");
    int st = vmr_export_check_fields(fields, nfields, 1);
    if (st)
        return st;
    int N = vmr_sim_ncells(s);
    int *off = NULL, *ids = NULL;
    double *px = NULL, *py = NULL;
    st = vmr_export_cell_lists(s, &off, &ids);
    if (!st)
        st = vmr_export_cell_polygons(s, off, &px, &py);
    if (st) {
        free(off);
        free(ids);
        return st;
    }
    int P = off[N];
    double Lx, Ly, sh;
    vmr_sim_box(s, &Lx, &Ly, &sh);
    vmr_buf b = {0};
    vmr_buf_printf(&b, "<?xml version=\"1.0\"?>\n"
                  "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                  "<PolyData>\n<FieldData>\n");
    /* TimeValue is the name ParaView takes as the time of a file */
    vmr_buf_printf(&b, "<DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" "
                  "format=\"ascii\">%.17g</DataArray>\n", vmr_sim_time(s));
    vmr_buf_printf(&b, "<DataArray type=\"Float64\" Name=\"strain\" NumberOfTuples=\"1\" "
                  "format=\"ascii\">%.17g</DataArray>\n", vmr_sim_strain(s));
    vmr_buf_printf(&b, "<DataArray type=\"Int64\" Name=\"step\" NumberOfTuples=\"1\" "
                  "format=\"ascii\">%ld</DataArray>\n", vmr_sim_step_count(s));
    vmr_buf_printf(&b, "<DataArray type=\"Float64\" Name=\"box\" NumberOfComponents=\"3\" "
                  "NumberOfTuples=\"1\" format=\"ascii\">%.17g %.17g %.17g</DataArray>\n",
              Lx, Ly, sh);
    vmr_buf_printf(&b, "</FieldData>\n<Piece NumberOfPoints=\"%d\" NumberOfVerts=\"0\" "
                  "NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"%d\">\n",
              P, N);
    vmr_buf_printf(&b, "<Points>\n<DataArray type=\"Float64\" Name=\"Points\" "
                  "NumberOfComponents=\"3\" format=\"ascii\">\n");
    for (int i = 0; i < P; i++)
        vmr_buf_printf(&b, "%.17g %.17g 0\n", px[i], py[i]);
    vmr_buf_printf(&b, "</DataArray>\n</Points>\n");
    vmr_buf_printf(&b, "<PointData>\n<DataArray type=\"Int32\" Name=\"vertex_id\" format=\"ascii\">\n");
    for (int i = 0; i < P; i++)
        vmr_buf_printf(&b, "%d%s", ids[i], (i + 1) % 12 == 0 || i + 1 == P ? "\n" : " ");
    vmr_buf_printf(&b, "</DataArray>\n</PointData>\n");
    /* every polygon owns its points, so connectivity is simply 0 .. P-1 */
    vmr_buf_printf(&b, "<Polys>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for (int i = 0; i < P; i++)
        vmr_buf_printf(&b, "%d%s", i, (i + 1) % 12 == 0 || i + 1 == P ? "\n" : " ");
    vmr_buf_printf(&b, "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for (int c = 0; c < N; c++)
        vmr_buf_printf(&b, "%d%s", off[c + 1], (c + 1) % 12 == 0 || c + 1 == N ? "\n" : " ");
    vmr_buf_printf(&b, "</DataArray>\n</Polys>\n");

    /* the active scalars are what ParaView colours by when the file opens */
    vmr_buf_printf(&b, "<CellData Scalars=\"");
    xml_name(&b, nfields > 0 ? fields[0].name : "species");
    vmr_buf_printf(&b, "\">\n");
    vmr_buf_printf(&b, "<DataArray type=\"Int32\" Name=\"cell_id\" format=\"ascii\">\n");
    for (int c = 0; c < N; c++)
        vmr_buf_printf(&b, "%d%s", c, (c + 1) % 12 == 0 || c + 1 == N ? "\n" : " ");
    vmr_buf_printf(&b, "</DataArray>\n<DataArray type=\"Int32\" Name=\"species\" format=\"ascii\">\n");
    for (int c = 0; c < N; c++)
        vmr_buf_printf(&b, "%d%s", vmr_sim_cell_species(s, c), (c + 1) % 12 == 0 || c + 1 == N ? "\n" : " ");
    vmr_buf_printf(&b, "</DataArray>\n");
    static const char *const geo[2] = {"area", "perimeter"};
    for (int g = 0; g < 2; g++) {
        vmr_buf_printf(&b, "<DataArray type=\"Float64\" Name=\"%s\" format=\"ascii\">\n", geo[g]);
        for (int c = 0; c < N; c++) {
            double v = g == 0 ? vmr_sim_cell_area(s, c) : vmr_sim_cell_perimeter(s, c);
            vmr_buf_printf(&b, "%.17g%s", v, (c + 1) % 6 == 0 || c + 1 == N ? "\n" : " ");
        }
        vmr_buf_printf(&b, "</DataArray>\n");
    }
    for (int i = 0; i < nfields; i++) {
        vmr_buf_printf(&b, "<DataArray type=\"Float64\" Name=\"");
        xml_name(&b, fields[i].name);
        vmr_buf_printf(&b, "\" format=\"ascii\">\n");
        doubles(&b, fields[i].data, N, 6);
        vmr_buf_printf(&b, "</DataArray>\n");
    }
    vmr_buf_printf(&b, "</CellData>\n</Piece>\n</PolyData>\n</VTKFile>\n");
    free(off);
    free(ids);
    free(px);
    free(py);
    if (b.failed) {
        vmr_buf_free(&b);
        return vmr_fail(VMR_ERR_NOMEM, "cannot write %s: out of memory", path);
    }
    st = vmr_write_file_atomic(path, b.data, b.len);
    vmr_buf_free(&b);
    return st;
}
