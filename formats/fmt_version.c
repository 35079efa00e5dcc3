/* SPDX-License-Identifier: MIT */
#include <cairo.h>
#include <cblas.h>
#include <libxml/xmlversion.h>
#include <openexr.h>
#include <stdio.h>
#include <zstd.h>

#include "config.h"
#include "lumx/lumx.h"

const char *lumx_version(void) { return PACKAGE_VERSION; }

const char *lumx_library_versions(void)
{
    static char buf[512];
    int a, b, c;
    const char *extra;
    exr_get_library_version(&a, &b, &c, &extra);
    const char *blas = "CBLAS";
#ifdef OPENBLAS_VERSION
    blas = openblas_get_config();
#endif
    snprintf(buf, sizeof buf, "zstd %s, libxml2 %s, OpenEXRCore %d.%d.%d, cairo %s, %s",
             ZSTD_versionString(), LIBXML_DOTTED_VERSION, a, b, c, cairo_version_string(), blas);
    return buf;
}
