/* SPDX-License-Identifier: MIT */
/* lumx: the umbrella header of liblumx. */
#ifndef LUMX_H
#define LUMX_H

#include "lumx_basis.h"
#include "lumx_bsdf.h"
#include "lumx_err.h"
#include "lumx_formats.h"
#include "lumx_image.h"
#include "lumx_ops.h"
#include "lumx_parse.h"
#include "lumx_sky.h"
#include "lumx_source.h"
#include "lumx_stream.h"
#include "lumx_trace.h"
#include "lumx_types.h"
#include "lumx_view.h"

#ifdef __cplusplus
extern "C" {
#endif

/* "0.1.0" */
LUMX_API
const char *lumx_version(void);
/* One line naming the versions of the libraries lumx was built with and runs
 * with (zstd, libxml2, OpenEXR, BLAS). */
LUMX_API
const char *lumx_library_versions(void);

#ifdef __cplusplus
}
#endif
#endif
