/* SPDX-License-Identifier: MIT */
/*
 * Writing a Klems BSDF as WINDOW6-style XML (the layout of LBNL's files, so
 * Radiance, WINDOW and lumx read it): one Layer, the angle bases it uses,
 * a WavelengthData element per present block.  Values are printed with 9
 * significant digits, which round-trips single precision exactly.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../src/common/lumx_internal.h"
#include "lumx/lumx_bsdf.h"

static void put_escaped(lumx_sbuf *b, const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '&': lumx_sbuf_puts(b, "&amp;"); break;
        case '<': lumx_sbuf_puts(b, "&lt;"); break;
        case '>': lumx_sbuf_puts(b, "&gt;"); break;
        case '"': lumx_sbuf_puts(b, "&quot;"); break;
        default:
            if ((unsigned char)*s >= 0x20 || *s == '\t')
                lumx_sbuf_putc(b, *s);
        }
    }
}

static void put_basis(lumx_sbuf *b, const lumx_klems_basis *kb)
{
    lumx_sbuf_puts(b, "\t\t\t\t<AngleBasis>\n\t\t\t\t\t<AngleBasisName>");
    put_escaped(b, kb->name);
    lumx_sbuf_puts(b, "</AngleBasisName>\n");
    for (int i = 0; i < kb->nbands; i++) {
        double lo = kb->theta[i] * 180 / M_PI, hi = kb->theta[i + 1] * 180 / M_PI;
        /* the band edges are tenths of degrees in every basis in use: print
         * what was declared, not the radians' rounding */
        lo = round(lo * 1e6) / 1e6;
        hi = round(hi * 1e6) / 1e6;
        lumx_sbuf_printf(b,
                         "\t\t\t\t\t<AngleBasisBlock>\n\t\t\t\t\t\t<Theta>%.9g</Theta>\n"
                         "\t\t\t\t\t\t<nPhis>%d</nPhis>\n\t\t\t\t\t\t<ThetaBounds>\n"
                         "\t\t\t\t\t\t\t<LowerTheta>%.9g</LowerTheta>\n"
                         "\t\t\t\t\t\t\t<UpperTheta>%.9g</UpperTheta>\n"
                         "\t\t\t\t\t\t</ThetaBounds>\n\t\t\t\t\t</AngleBasisBlock>\n",
                         i == 0 ? 0.0 : (lo + hi) / 2, kb->nphi[i], lo, hi);
    }
    lumx_sbuf_puts(b, "\t\t\t\t</AngleBasis>\n");
}

int lumx_bsdf_write_xml(const lumx_bsdf *bs, lumx_stream *s)
{
    static const char *const dirs[4] = {"Transmission Front", "Transmission Back",
                                        "Reflection Front", "Reflection Back"};
    static const char *const bands[2] = {"Visible", "Solar"};
    lumx_sbuf b;
    lumx_sbuf_init(&b);
    lumx_sbuf_puts(&b, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                       "<WindowElement xmlns=\"http://windows.lbl.gov\" "
                       "xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
                       "xsi:schemaLocation=\"http://windows.lbl.gov BSDF-v1.4.xsd\">\n"
                       "<!-- written by lumx -->\n"
                       "\t<WindowElementType>System</WindowElementType>\n"
                       "\t<FileType>BSDF</FileType>\n\t<Optical>\n\t\t<Layer>\n"
                       "\t\t\t<Material>\n\t\t\t\t<Name>");
    put_escaped(&b, bs->material[0] ? bs->material : "lumx");
    lumx_sbuf_puts(&b, "</Name>\n\t\t\t\t<Manufacturer>lumx</Manufacturer>\n"
                       "\t\t\t\t<DeviceType>Other</DeviceType>\n\t\t\t</Material>\n"
                       "\t\t\t<DataDefinition>\n"
                       "\t\t\t\t<IncidentDataStructure>Columns</IncidentDataStructure>\n");
    /* every distinct basis once */
    const lumx_klems_basis *seen[16];
    int nseen = 0;
    for (int band = 0; band < 2; band++)
        for (int k = 0; k < 4; k++) {
            const lumx_bsdf_data *d = &bs->d[band][k];
            if (!d->present)
                continue;
            const lumx_klems_basis *two[2] = {&d->in, &d->out};
            for (int j = 0; j < 2; j++) {
                int dup = 0;
                for (int i = 0; i < nseen; i++)
                    dup |= !strcmp(seen[i]->name, two[j]->name);
                if (!dup && nseen < 16) {
                    seen[nseen++] = two[j];
                    put_basis(&b, two[j]);
                }
            }
        }
    lumx_sbuf_puts(&b, "\t\t\t</DataDefinition>\n");
    for (int band = 0; band < 2; band++)
        for (int k = 0; k < 4; k++) {
            const lumx_bsdf_data *d = &bs->d[band][k];
            if (!d->present)
                continue;
            lumx_sbuf_printf(&b,
                             "\t\t\t<WavelengthData>\n\t\t\t\t<LayerNumber>System</LayerNumber>\n"
                             "\t\t\t\t<Wavelength unit=\"Integral\">%s</Wavelength>\n"
                             "\t\t\t\t<SourceSpectrum>CIE Illuminant D65 1nm.ssp</SourceSpectrum>\n"
                             "\t\t\t\t<DetectorSpectrum>ASTM E308 1931 Y.dsp</DetectorSpectrum>\n"
                             "\t\t\t\t<WavelengthDataBlock>\n"
                             "\t\t\t\t\t<WavelengthDataDirection>%s</WavelengthDataDirection>\n"
                             "\t\t\t\t\t<ColumnAngleBasis>",
                             bands[band], dirs[k]);
            put_escaped(&b, d->in.name);
            lumx_sbuf_puts(&b, "</ColumnAngleBasis>\n\t\t\t\t\t<RowAngleBasis>");
            put_escaped(&b, d->out.name);
            lumx_sbuf_printf(&b, "</RowAngleBasis>\n\t\t\t\t\t<ScatteringDataType>%s"
                                 "</ScatteringDataType>\n\t\t\t\t\t<ScatteringData>\n",
                             k < 2 ? "BTDF" : "BRDF");
            for (int o = 0; o < d->out.n; o++) {
                for (int i = 0; i < d->in.n; i++)
                    lumx_sbuf_printf(&b, i ? " %.9g" : "%.9g", (double)d->v[(size_t)o * d->in.n + i]);
                lumx_sbuf_putc(&b, '\n');
            }
            lumx_sbuf_puts(&b, "\t\t\t\t\t</ScatteringData>\n\t\t\t\t</WavelengthDataBlock>\n"
                               "\t\t\t</WavelengthData>\n");
            if (b.err)
                break;
        }
    lumx_sbuf_puts(&b, "\t\t</Layer>\n\t</Optical>\n</WindowElement>\n");
    size_t len;
    char *t = lumx_sbuf_take(&b, &len);
    if (!t)
        return LUMX_ENOMEM;
    int rc = lumx_stream_write(s, t, len);
    free(t);
    return rc;
}
