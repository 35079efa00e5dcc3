# SPDX-License-Identifier: MIT
# One non-recursive Makefile for the library, the front end, the tests,
# the fuzz targets and the benchmarks.
ACLOCAL_AMFLAGS = -I m4

AM_CPPFLAGS = -D_GNU_SOURCE -I$(top_srcdir)/src/include -I$(top_builddir)
AM_CFLAGS = -std=c11 -O2 $(WARN_CFLAGS) $(PTHREAD_CFLAGS) $(SAN_CFLAGS) $(GCOV_CFLAGS)
AM_LDFLAGS = $(SAN_LDFLAGS) $(GCOV_CFLAGS)
DEP_CFLAGS = $(ZSTD_CFLAGS) $(XML_CFLAGS) $(OPENEXR_CFLAGS) $(BLAS_CFLAGS)
DEP_LIBS = $(ZSTD_LIBS) $(XML_LIBS) $(OPENEXR_LIBS) $(BLAS_LIBS) $(PTHREAD_LIBS) -lm

# ---- the library -----------------------------------------------------------------
# Everything is built once into a convenience library, with hidden
# visibility: the installed liblumx exports exactly the declarations marked
# LUMX_API in src/include/lumx/*.h (tests/cli/exports.sh compares the two).
# The front end links the shared liblumx, as any client would, so a call it
# makes into the internals fails to link; the unit tests and fuzz targets
# link the convenience library and may test internals.
noinst_LTLIBRARIES = liblumx_core.la
liblumx_core_la_CFLAGS = $(AM_CFLAGS) -fvisibility=hidden $(DEP_CFLAGS)
liblumx_core_la_LIBADD = $(DEP_LIBS)
liblumx_core_la_SOURCES = \
	src/common/lumx_internal.h \
	src/common/source_internal.h \
	src/common/common_err.c \
	src/common/common_mem.c \
	src/common/common_xxh64.c \
	src/common/common_str.c \
	src/common/common_pool.c \
	src/common/common_stream.c \
	src/common/common_time.c \
	src/common/common_header.c \
	src/common/common_source.c \
	src/common/common_values.c \
	src/basis/basis_sky.c \
	src/basis/basis_klems.c \
	formats/fmt_lmx.h \
	formats/fmt_lmx_codec.c \
	formats/fmt_lmx_meta.c \
	formats/fmt_lmx_writer.c \
	formats/fmt_lmx_reader.c \
	formats/fmt_rad.h \
	formats/fmt_rad_header.c \
	formats/fmt_rad_matrix.c \
	formats/fmt_hdr_read.c \
	formats/fmt_open.c \
	formats/fmt_npy.h \
	formats/fmt_npy.c \
	formats/fmt_csv.c \
	formats/fmt_version.c \
	src/ops/op_cmp.c \
	src/ops/op_stats.c \
	src/ops/op_random.c

lib_LTLIBRARIES = liblumx.la
liblumx_la_SOURCES =
liblumx_la_LIBADD = liblumx_core.la
liblumx_la_LDFLAGS = -version-info 0:0:0

lumxincludedir = $(includedir)/lumx
lumxinclude_HEADERS = \
	src/include/lumx/lumx.h \
	src/include/lumx/lumx_err.h \
	src/include/lumx/lumx_types.h \
	src/include/lumx/lumx_stream.h \
	src/include/lumx/lumx_source.h \
	src/include/lumx/lumx_formats.h \
	src/include/lumx/lumx_ops.h \
	src/include/lumx/lumx_basis.h \
	src/include/lumx/lumx_parse.h

pkgconfig_DATA = lumx.pc

# ---- the front end ----------------------------------------------------------------
bin_PROGRAMS = lumx
lumx_SOURCES = \
	src/cli/cli.h \
	src/cli/cli.c \
	src/cli/cli_opt.c \
	src/cli/lumx.c \
	src/cli/cmd_info.c \
	src/cli/cmd_convert.c \
	src/cli/cmd_cmp.c \
	src/cli/cmd_gen.c \
	src/cli/cli_man.c
lumx_LDADD = liblumx.la -lm

# ---- manual pages: installed, and built into lumx for `lumx help CMD` ------------------
dist_man_MANS = man/lumx.1 \
	man/lumx-info.1 man/lumx-convert.1 man/lumx-cmp.1 man/lumx-gen.1 \
	man/lumx-transpose.1 man/lumx-concat.1 man/lumx-slice.1 \
	man/lumx-matmul.1 man/lumx-timestep.1 man/lumx-shade.1 \
	man/lumx-add.1 man/lumx-sub.1 man/lumx-mul.1 man/lumx-div.1 man/lumx-scale.1 \
	man/lumx-lux.1 man/lumx-comp.1 \
	man/lumx-sum.1 man/lumx-mean.1 man/lumx-max.1 man/lumx-min.1 \
	man/lumx-metrics.1 man/lumx-weather.1 \
	man/lumx-sky.1 man/lumx-bsdf.1 man/lumx-trace.1 man/lumx-view.1 man/lumx-image.1 \
	man/lumx-mpi.7
nodist_lumx_SOURCES = man_pages.c
BUILT_SOURCES = man_pages.c
CLEANFILES = man_pages.c
man_pages.c: $(dist_man_MANS) $(srcdir)/man/man2c.sh
	$(AM_V_GEN)cd $(srcdir) && $(SHELL) man/man2c.sh $(dist_man_MANS) > $(abs_builddir)/$@.tmp && \
	mv $(abs_builddir)/$@.tmp $(abs_builddir)/$@

# ---- tests ------------------------------------------------------------------------
# Every line of a .tst file (tests/cli/run_tst.sh) and every cmocka test
# (tests/unit/tap.sh) is a TAP test of its own, so that the summary counts
# them and their skips; .sh tests skip as a whole (exit 77).
TEST_EXTENSIONS = .tst .sh
TAP_DRIVER = env AM_TAP_AWK='$(AWK)' $(SHELL) $(top_srcdir)/build-aux/tap-driver.sh
TST_LOG_DRIVER = $(TAP_DRIVER)
# run_tst.sh exits 1 when a line failed, which its "not ok" lines already say
AM_TST_LOG_DRIVER_FLAGS = --ignore-exit
TST_LOG_COMPILER = $(SHELL) $(srcdir)/tests/cli/run_tst.sh
LOG_DRIVER = $(TAP_DRIVER)
LOG_COMPILER = $(SHELL) $(srcdir)/tests/unit/tap.sh
SH_LOG_COMPILER = $(SHELL)
# `make check SHARED=/nonexistent` runs the suite as without ../shared/
SHARED = $(abs_srcdir)/../shared
# lumx is linked with the shared liblumx; in the build tree libtool makes
# ./lumx a wrapper script around .libs/lumx.  The tests run the program
# itself with the library's directory in LD_LIBRARY_PATH: the wrapper costs
# tens of milliseconds a run, and it, not lumx, would be what the LD_PRELOAD
# shims and the signals of the tests reach.  (Built --disable-shared, ./lumx
# is the program.)
AM_TESTS_ENVIRONMENT = \
	LUMX='$(abs_builddir)/lumx'; \
	if test -f '$(abs_builddir)/.libs/lumx'; then \
	  LUMX='$(abs_builddir)/.libs/lumx'; \
	  LD_LIBRARY_PATH='$(abs_builddir)/.libs'$${LD_LIBRARY_PATH:+:$$LD_LIBRARY_PATH}; \
	  export LD_LIBRARY_PATH; \
	fi; export LUMX; \
	SRCDIR='$(abs_srcdir)'; export SRCDIR; \
	BUILDDIR='$(abs_builddir)'; export BUILDDIR; \
	SHARED='$(SHARED)'; export SHARED; \
	FIXTURES='$(abs_srcdir)/fixtures'; export FIXTURES;

unit_tests = \
	tests/unit/test_common \
	tests/unit/test_header \
	tests/unit/test_lmx \
	tests/unit/test_rad \
	tests/unit/test_basis \
	tests/unit/test_parse

cli_tests = \
	tests/cli/harness.sh \
	tests/cli/usage.tst \
	tests/cli/convert.tst \
	tests/cli/badinput.tst \
	tests/cli/shared.sh \
	tests/cli/atomic.sh \
	tests/cli/progress.sh \
	tests/cli/progress_tty.sh

if HAVE_CMOCKA
check_PROGRAMS = $(unit_tests)
TESTS = $(unit_tests) $(cli_tests)
else
TESTS = tests/cli/no_cmocka.sh $(cli_tests)
endif

UNIT_CFLAGS = $(AM_CFLAGS) $(CMOCKA_CFLAGS) $(DEP_CFLAGS)
UNIT_LDADD = liblumx_core.la $(CMOCKA_LIBS) $(DEP_LIBS)
tests_unit_test_parse_SOURCES = tests/unit/test_parse.c tests/unit/testutil.h
tests_unit_test_parse_CFLAGS = $(UNIT_CFLAGS)
tests_unit_test_parse_LDADD = $(UNIT_LDADD)
tests_unit_test_common_SOURCES = tests/unit/test_common.c tests/unit/testutil.h
tests_unit_test_common_CFLAGS = $(UNIT_CFLAGS)
tests_unit_test_common_LDADD = $(UNIT_LDADD)
tests_unit_test_header_SOURCES = tests/unit/test_header.c tests/unit/testutil.h
tests_unit_test_header_CFLAGS = $(UNIT_CFLAGS)
tests_unit_test_header_LDADD = $(UNIT_LDADD)
tests_unit_test_lmx_SOURCES = tests/unit/test_lmx.c tests/unit/testutil.h
tests_unit_test_lmx_CFLAGS = $(UNIT_CFLAGS)
tests_unit_test_lmx_LDADD = $(UNIT_LDADD)
tests_unit_test_rad_SOURCES = tests/unit/test_rad.c tests/unit/testutil.h
tests_unit_test_rad_CFLAGS = $(UNIT_CFLAGS)
tests_unit_test_rad_LDADD = $(UNIT_LDADD)
tests_unit_test_basis_SOURCES = tests/unit/test_basis.c tests/unit/testutil.h
tests_unit_test_basis_CFLAGS = $(UNIT_CFLAGS)
tests_unit_test_basis_LDADD = $(UNIT_LDADD)

EXTRA_DIST = README.md formats/lmx.md formats/radiance.md tests/cli/run_tst.sh tests/cli/trace_lib.sh tests/unit/tap.sh \
	$(cli_tests) tests/cli/no_cmocka.sh .ci/setup .ci/run man/man2c.sh

# ---- fuzz targets (./configure --enable-fuzzing CC=clang) -------------------------
if ENABLE_FUZZING
FUZZ_CFLAGS_ = $(AM_CFLAGS) $(DEP_CFLAGS)
FUZZ_LDFLAGS_ = -fsanitize=fuzzer,address,undefined
noinst_PROGRAMS = tests/fuzz/fuzz_lmx tests/fuzz/fuzz_radhdr
tests_fuzz_fuzz_lmx_SOURCES = tests/fuzz/fuzz_lmx.c
tests_fuzz_fuzz_lmx_CFLAGS = $(FUZZ_CFLAGS_)
tests_fuzz_fuzz_lmx_LDFLAGS = $(FUZZ_LDFLAGS_)
tests_fuzz_fuzz_lmx_LDADD = liblumx_core.la $(DEP_LIBS)
tests_fuzz_fuzz_radhdr_SOURCES = tests/fuzz/fuzz_radhdr.c
tests_fuzz_fuzz_radhdr_CFLAGS = $(FUZZ_CFLAGS_)
tests_fuzz_fuzz_radhdr_LDFLAGS = $(FUZZ_LDFLAGS_)
tests_fuzz_fuzz_radhdr_LDADD = liblumx_core.la $(DEP_LIBS)
endif

# ---- the default job ---------------------------------------------------------------
demo: lumx
	@$(SHELL) $(srcdir)/examples/default/run.sh '$(abs_builddir)/lumx' '$(abs_builddir)/demo-out'
.PHONY: demo
# every manual page renders, documents every option of its command, and its
# examples run, with README's (tests/doc/examples.sh)
cli_tests += tests/doc/examples.sh
EXTRA_DIST += tests/doc/sandbox.sh
# the examples (run by tests/cli/examples.sh) and the scene they share
cli_tests += tests/cli/examples.sh
EXTRA_DIST += examples/lib.sh examples/default/run.sh \
	examples/room/grid.pts examples/room/outside.rad examples/room/room.mat \
	examples/room/room.rad examples/room/room.vf examples/room/window.rad \
	examples/one-window/run.sh examples/one-window/sensors.pts examples/one-window/roof.pts \
	examples/two-facades/run.sh examples/two-facades/room2.rad \
	examples/two-facades/windows.rad examples/two-facades/sensors.pts \
	examples/bands/run.sh examples/bands/bands.rad examples/bands/overhang.rad

# =====================================================================================
# Per-area sections.  Each area appends its files here, in its own block, with +=
# (library sources, front-end sources, unit tests, CLI tests, fuzz targets).
# =====================================================================================

# ---- matrix algebra: filters, matmul, timestep (src/ops, src/kern) ------------------
liblumx_core_la_SOURCES += \
	src/kern/kern.h \
	src/kern/kern_gemm.c \
	src/ops/op_matmul.c \
	src/ops/op_sunprod.c \
	src/ops/op_fivephase.c \
	src/ops/ops_internal.h \
	src/ops/op_arith.c \
	src/ops/op_comp.c \
	src/ops/op_reduce.c \
	src/ops/op_slice.c \
	src/ops/op_concat.c \
	src/ops/op_transpose.c \
	src/ops/op_metrics.c \
	src/ops/op_shade.c
lumx_SOURCES += src/cli/cmd_metrics.c src/cli/cmd_weather.c src/cli/cmd_shade.c
lumx_SOURCES += src/cli/cmd_matmul.c src/cli/cmd_arith.c src/cli/cmd_comp.c \
	src/cli/cmd_reduce.c src/cli/cmd_slice.c src/cli/cmd_concat.c src/cli/cmd_transpose.c
cli_tests += tests/cli/algebra.tst tests/cli/threephase.sh tests/cli/fivephase.sh \
	tests/cli/metrics.tst tests/cli/shade.tst \
	tests/cli/threads.sh
cli_tests += tests/cli/lux.sh
cli_tests += tests/cli/report.sh
unit_tests += tests/unit/test_ops
tests_unit_test_ops_SOURCES = tests/unit/test_ops.c tests/unit/testutil.h
tests_unit_test_ops_CFLAGS = $(UNIT_CFLAGS)
tests_unit_test_ops_LDADD = $(UNIT_LDADD)
unit_tests += tests/unit/test_matmul
tests_unit_test_matmul_SOURCES = tests/unit/test_matmul.c tests/unit/testutil.h
tests_unit_test_matmul_CFLAGS = $(UNIT_CFLAGS)
tests_unit_test_matmul_LDADD = $(UNIT_LDADD)
unit_tests += tests/unit/test_kern
tests_unit_test_kern_SOURCES = tests/unit/test_kern.c tests/unit/testutil.h
tests_unit_test_kern_CFLAGS = $(UNIT_CFLAGS)
tests_unit_test_kern_LDADD = $(UNIT_LDADD)

# ---- sky, weather files, BSDF (src/sky, src/bsdf) -----------------------------------
liblumx_core_la_SOURCES += \
	formats/fmt_weather.h \
	formats/fmt_weather.c \
	formats/fmt_epw.c \
	formats/fmt_wea.c \
	src/sky/sky_internal.h \
	src/sky/sky_sun.c \
	src/sky/sky_perez.c \
	src/sky/sky_matrix.c \
	src/sky/sky_suns.c \
	src/sky/sky_vec.c
liblumx_core_la_SOURCES += \
	formats/fmt_bsdf_xml.c \
	formats/fmt_bsdf_xml_write.c \
	src/bsdf/bsdf_matrix.c \
	src/bsdf/bsdf_glazing.c
lumxinclude_HEADERS += src/include/lumx/lumx_sky.h src/include/lumx/lumx_bsdf.h
lumx_SOURCES += src/cli/cmd_sky.c src/cli/cmd_bsdf.c
unit_tests += tests/unit/test_sky
tests_unit_test_sky_SOURCES = tests/unit/test_sky.c tests/unit/testutil.h
tests_unit_test_sky_CFLAGS = $(UNIT_CFLAGS)
tests_unit_test_sky_LDADD = $(UNIT_LDADD)
cli_tests += tests/cli/sky.tst tests/cli/sky_golden.sh tests/cli/suns.sh
unit_tests += tests/unit/test_bsdf
tests_unit_test_bsdf_SOURCES = tests/unit/test_bsdf.c tests/unit/testutil.h
tests_unit_test_bsdf_CFLAGS = $(UNIT_CFLAGS)
tests_unit_test_bsdf_LDADD = $(UNIT_LDADD)
cli_tests += tests/cli/bsdf.tst tests/cli/bsdf_golden.sh
EXTRA_DIST += bench/bench_sky.sh bench/bench_suns.sh tests/fuzz/fuzz_weather.h tests/fuzz/fuzz_bsdf_xml.dict \
	tests/fuzz/fuzz_epw.dict tests/fuzz/fuzz_wea.dict
if ENABLE_FUZZING
noinst_PROGRAMS += tests/fuzz/fuzz_bsdf_xml tests/fuzz/fuzz_epw tests/fuzz/fuzz_wea
tests_fuzz_fuzz_bsdf_xml_SOURCES = tests/fuzz/fuzz_bsdf_xml.c
tests_fuzz_fuzz_bsdf_xml_CFLAGS = $(FUZZ_CFLAGS_)
tests_fuzz_fuzz_bsdf_xml_LDFLAGS = $(FUZZ_LDFLAGS_)
tests_fuzz_fuzz_bsdf_xml_LDADD = liblumx_core.la $(DEP_LIBS)
tests_fuzz_fuzz_epw_SOURCES = tests/fuzz/fuzz_epw.c tests/fuzz/fuzz_weather.h
tests_fuzz_fuzz_epw_CFLAGS = $(FUZZ_CFLAGS_)
tests_fuzz_fuzz_epw_LDFLAGS = $(FUZZ_LDFLAGS_)
tests_fuzz_fuzz_epw_LDADD = liblumx_core.la $(DEP_LIBS)
tests_fuzz_fuzz_wea_SOURCES = tests/fuzz/fuzz_wea.c tests/fuzz/fuzz_weather.h
tests_fuzz_fuzz_wea_CFLAGS = $(FUZZ_CFLAGS_)
tests_fuzz_fuzz_wea_LDFLAGS = $(FUZZ_LDFLAGS_)
tests_fuzz_fuzz_wea_LDADD = liblumx_core.la $(DEP_LIBS)
endif

# ---- images: HDR, EXR, views, image assembly (src/image) ----------------------------
DEP_CFLAGS += $(CAIRO_CFLAGS)
DEP_LIBS += $(CAIRO_LIBS)
liblumx_core_la_SOURCES += \
	formats/fmt_picture.c \
	formats/fmt_view.c \
	src/image/image_core.c \
	src/image/image_plot.c \
	src/image/plot_internal.h \
	src/image/image_set.c \
	src/image/image_rays.c \
	formats/fmt_hdr_write.c \
	formats/fmt_exr.c
lumxinclude_HEADERS += \
	src/include/lumx/lumx_view.h \
	src/include/lumx/lumx_image.h
lumx_SOURCES += src/cli/cmd_view.c src/cli/cmd_image.c
unit_tests += tests/unit/test_view
tests_unit_test_view_SOURCES = tests/unit/test_view.c tests/unit/testutil.h
tests_unit_test_view_CFLAGS = $(UNIT_CFLAGS)
tests_unit_test_view_LDADD = $(UNIT_LDADD)
unit_tests += tests/unit/test_image
tests_unit_test_image_SOURCES = tests/unit/test_image.c tests/unit/testutil.h
tests_unit_test_image_CFLAGS = $(UNIT_CFLAGS)
tests_unit_test_image_LDADD = $(UNIT_LDADD)
unit_tests += tests/unit/test_plot
tests_unit_test_plot_SOURCES = tests/unit/test_plot.c tests/unit/testutil.h
tests_unit_test_plot_CFLAGS = $(UNIT_CFLAGS)
tests_unit_test_plot_LDADD = $(UNIT_LDADD)
cli_tests += tests/cli/image.tst
if ENABLE_FUZZING
noinst_PROGRAMS += tests/fuzz/fuzz_hdr tests/fuzz/fuzz_exr tests/fuzz/fuzz_view
tests_fuzz_fuzz_hdr_SOURCES = tests/fuzz/fuzz_hdr.c
tests_fuzz_fuzz_hdr_CFLAGS = $(FUZZ_CFLAGS_)
tests_fuzz_fuzz_hdr_LDFLAGS = $(FUZZ_LDFLAGS_)
tests_fuzz_fuzz_hdr_LDADD = liblumx_core.la $(DEP_LIBS)
tests_fuzz_fuzz_exr_SOURCES = tests/fuzz/fuzz_exr.c
tests_fuzz_fuzz_exr_CFLAGS = $(FUZZ_CFLAGS_)
tests_fuzz_fuzz_exr_LDFLAGS = $(FUZZ_LDFLAGS_)
tests_fuzz_fuzz_exr_LDADD = liblumx_core.la $(DEP_LIBS)
tests_fuzz_fuzz_view_SOURCES = tests/fuzz/fuzz_view.c
tests_fuzz_fuzz_view_CFLAGS = $(FUZZ_CFLAGS_)
tests_fuzz_fuzz_view_LDFLAGS = $(FUZZ_LDFLAGS_)
tests_fuzz_fuzz_view_LDADD = liblumx_core.la $(DEP_LIBS)
endif

# ---- the tracer (src/trace) ----------------------------------------------------------
liblumx_core_la_SOURCES += \
	formats/fmt_scene.h \
	formats/fmt_scene.c \
	src/trace/trace_internal.h \
	src/trace/trace_sample.c \
	src/trace/trace_geom.c \
	src/trace/trace_klems.c \
	src/trace/trace_run.c \
	src/trace/trace_sun.c
lumxinclude_HEADERS += src/include/lumx/lumx_trace.h
lumx_SOURCES += src/cli/cmd_trace.c
unit_tests += tests/unit/test_trace
tests_unit_test_trace_SOURCES = tests/unit/test_trace.c tests/unit/testutil.h
tests_unit_test_trace_CFLAGS = $(UNIT_CFLAGS)
tests_unit_test_trace_LDADD = $(UNIT_LDADD)
unit_tests += tests/unit/test_trace_ref
tests_unit_test_trace_ref_SOURCES = tests/unit/test_trace_ref.c tests/unit/testutil.h
tests_unit_test_trace_ref_CFLAGS = $(UNIT_CFLAGS)
tests_unit_test_trace_ref_LDADD = $(UNIT_LDADD)
cli_tests += tests/cli/trace.tst tests/cli/suns_trace.sh tests/cli/suns_view.sh \
	tests/cli/direct.sh tests/cli/dc.sh tests/cli/dc_ref.sh tests/cli/bsdf_trace.sh \
	tests/cli/bsdf_ref.sh
EXTRA_DIST += bench/bench_trace.sh bench/trace_err.c
if ENABLE_FUZZING
noinst_PROGRAMS += tests/fuzz/fuzz_scene
tests_fuzz_fuzz_scene_SOURCES = tests/fuzz/fuzz_scene.c
tests_fuzz_fuzz_scene_CFLAGS = $(FUZZ_CFLAGS_)
tests_fuzz_fuzz_scene_LDFLAGS = $(FUZZ_LDFLAGS_)
tests_fuzz_fuzz_scene_LDADD = liblumx_core.la $(DEP_LIBS)
endif

# ---- hardening: sanitizers, fault injection (tests/fault) ---------------------------
# LD_PRELOAD shims of the fault-injection tests (tests/fault/faultinj.c,
# faultmem.c).  Built only for `make check`, as plain shared objects without
# the sanitizer or fuzzing flags, so that they can be preloaded into any build.
check_LTLIBRARIES = tests/fault/faultinj.la tests/fault/faultmem.la
FAULT_SO_CFLAGS = -std=c11 -O2 $(WARN_CFLAGS)
FAULT_SO_LDFLAGS = -module -avoid-version -shared -rpath /nowhere
tests_fault_faultinj_la_SOURCES = tests/fault/faultinj.c
tests_fault_faultinj_la_CFLAGS = $(FAULT_SO_CFLAGS)
tests_fault_faultinj_la_LDFLAGS = $(FAULT_SO_LDFLAGS)
tests_fault_faultinj_la_LIBADD = -ldl
tests_fault_faultmem_la_SOURCES = tests/fault/faultmem.c
tests_fault_faultmem_la_CFLAGS = $(FAULT_SO_CFLAGS)
tests_fault_faultmem_la_LDFLAGS = $(FAULT_SO_LDFLAGS)
tests_fault_faultmem_la_LIBADD = -ldl
unit_tests += tests/unit/test_hard
tests_unit_test_hard_SOURCES = tests/unit/test_hard.c tests/unit/testutil.h
tests_unit_test_hard_CFLAGS = $(UNIT_CFLAGS)
tests_unit_test_hard_LDADD = $(UNIT_LDADD)
cli_tests += \
	tests/fault/fault_io.sh \
	tests/fault/fault_mem.sh \
	tests/fault/signals.sh \
	tests/fault/cmdexec.sh
EXTRA_DIST += tests/fault/fi_lib.sh

# Fuzz targets of the foundation parsers beyond fuzz_lmx and fuzz_radhdr.
if ENABLE_FUZZING
noinst_PROGRAMS += tests/fuzz/fuzz_meta tests/fuzz/fuzz_time tests/fuzz/fuzz_scan \
	tests/fuzz/fuzz_pic tests/fuzz/fuzz_lmxfix tests/fuzz/fuzz_npy
tests_fuzz_fuzz_meta_SOURCES = tests/fuzz/fuzz_meta.c
tests_fuzz_fuzz_meta_CFLAGS = $(FUZZ_CFLAGS_)
tests_fuzz_fuzz_meta_LDFLAGS = $(FUZZ_LDFLAGS_)
tests_fuzz_fuzz_meta_LDADD = liblumx_core.la $(DEP_LIBS)
tests_fuzz_fuzz_time_SOURCES = tests/fuzz/fuzz_time.c
tests_fuzz_fuzz_time_CFLAGS = $(FUZZ_CFLAGS_)
tests_fuzz_fuzz_time_LDFLAGS = $(FUZZ_LDFLAGS_)
tests_fuzz_fuzz_time_LDADD = liblumx_core.la $(DEP_LIBS)
tests_fuzz_fuzz_scan_SOURCES = tests/fuzz/fuzz_scan.c
tests_fuzz_fuzz_scan_CFLAGS = $(FUZZ_CFLAGS_)
tests_fuzz_fuzz_scan_LDFLAGS = $(FUZZ_LDFLAGS_)
tests_fuzz_fuzz_scan_LDADD = liblumx_core.la $(DEP_LIBS)
tests_fuzz_fuzz_pic_SOURCES = tests/fuzz/fuzz_pic.c
tests_fuzz_fuzz_pic_CFLAGS = $(FUZZ_CFLAGS_)
tests_fuzz_fuzz_pic_LDFLAGS = $(FUZZ_LDFLAGS_)
tests_fuzz_fuzz_pic_LDADD = liblumx_core.la $(DEP_LIBS)
tests_fuzz_fuzz_lmxfix_SOURCES = tests/fuzz/fuzz_lmxfix.c
tests_fuzz_fuzz_lmxfix_CFLAGS = $(FUZZ_CFLAGS_)
tests_fuzz_fuzz_lmxfix_LDFLAGS = $(FUZZ_LDFLAGS_)
tests_fuzz_fuzz_lmxfix_LDADD = liblumx_core.la $(DEP_LIBS)
tests_fuzz_fuzz_npy_SOURCES = tests/fuzz/fuzz_npy.c formats/fmt_npy.h
tests_fuzz_fuzz_npy_CFLAGS = $(FUZZ_CFLAGS_)
tests_fuzz_fuzz_npy_LDFLAGS = $(FUZZ_LDFLAGS_)
tests_fuzz_fuzz_npy_LDADD = liblumx_core.la $(DEP_LIBS)

# `make fuzz [FUZZ_SECONDS=60]`: fuzz every target (tests/fuzz/run.sh).
FUZZ_SECONDS = 60
fuzz: all
	bash $(srcdir)/tests/fuzz/run.sh -t $(FUZZ_SECONDS) .
endif

# Every fuzz target linked with tests/fuzz/replay.c instead of libFuzzer, so
# that `make check` replays fixtures/ (crash reproducers included) through
# each: tests/fuzz/replay.sh.  Built by a loop, so that
# targets other areas add need no entry here.  (-Wno-unused-result: the
# targets are written for clang, where a (void) cast silences it; gcc
# ignores the cast.)
check_DATA = fuzz-replay
fuzz-replay: liblumx_core.la
	@for src in $(srcdir)/tests/fuzz/fuzz_*.c; do \
	  n=`basename $$src .c`; out=tests/fuzz/$${n}_replay; \
	  if test -x $$out && test $$out -nt $$src && test $$out -nt liblumx_core.la && \
	     test $$out -nt $(srcdir)/tests/fuzz/replay.c; then continue; fi; \
	  echo "  CCLD     $$out"; \
	  $(MKDIR_P) tests/fuzz; \
	  $(LIBTOOL) --silent --tag=CC --mode=link $(CC) $(DEFS) $(DEFAULT_INCLUDES) $(AM_CPPFLAGS) \
	    $(CPPFLAGS) $(AM_CFLAGS) $(DEP_CFLAGS) -Wno-unused-result $(CFLAGS) $(AM_LDFLAGS) \
	    $(LDFLAGS) -o $$out \
	    $$src $(srcdir)/tests/fuzz/replay.c liblumx_core.la $(DEP_LIBS) || exit 1; \
	done
.PHONY: fuzz fuzz-replay
cli_tests += tests/fuzz/replay.sh
EXTRA_DIST += tests/fuzz/run.sh tests/fuzz/replay.c tests/valgrind.sh

# `make check-valgrind`: memcheck over the CLI tests, the unit tests and the
# fuzz targets replaying fixtures/ (tests/valgrind.sh); run it after any
# change to a reader.
check-valgrind: all $(check_PROGRAMS) fuzz-replay
	$(SHELL) $(srcdir)/tests/valgrind.sh .
.PHONY: check-valgrind

# ---- MPI (src/mpi) -------------------------------------------------------------------
# The front end's MPI glue is built always (stubs without MPI); the library's
# only when ./configure found MPI (--with-mpi).
lumx_SOURCES += src/cli/cli_mpi.c
EXTRA_DIST += tests/mpi/mpi_lib.sh
# what `lumx --version` must say of MPI (tests/cli/usage.tst)
if HAVE_MPI
AM_TESTS_ENVIRONMENT += LUMX_MPI_BUILT='built in'; export LUMX_MPI_BUILT;
else
AM_TESTS_ENVIRONMENT += LUMX_MPI_BUILT='not built in'; export LUMX_MPI_BUILT;
endif
if HAVE_MPI
DEP_CFLAGS += $(MPI_CFLAGS)
DEP_LIBS += $(MPI_LIBS)
liblumx_core_la_SOURCES += \
	src/mpi/mpi_internal.h \
	src/mpi/mpi_core.c \
	src/mpi/mpi_product.c \
	src/mpi/mpi_trace.c
lumxinclude_HEADERS += src/include/lumx/lumx_mpi.h
cli_tests += tests/mpi/mpi_product.sh tests/mpi/mpi_resume.sh tests/mpi/mpi_trace.sh
else
EXTRA_DIST += src/include/lumx/lumx_mpi.h src/mpi/mpi_internal.h src/mpi/mpi_core.c \
	src/mpi/mpi_product.c src/mpi/mpi_trace.c tests/mpi/mpi_product.sh tests/mpi/mpi_resume.sh \
	tests/mpi/mpi_trace.sh
endif

# ---- Python interop: .npy and CSV (formats/fmt_npy.c, fmt_csv.c), python/lumx.py -----
# `make install` puts the module where the configured python3 looks (configure.ac).
if HAVE_PYTHON
python_PYTHON = python/lumx.py
endif
EXTRA_DIST += python/lumx.py python/README.md tests/python/findpy.sh tests/python/test_lumx.py
cli_tests += tests/cli/npy.tst tests/cli/python.sh
unit_tests += tests/unit/test_npy
tests_unit_test_npy_SOURCES = tests/unit/test_npy.c tests/unit/testutil.h formats/fmt_npy.h
tests_unit_test_npy_CFLAGS = $(UNIT_CFLAGS)
tests_unit_test_npy_LDADD = $(UNIT_LDADD)
AM_TESTS_ENVIRONMENT += PYTHON='$(PYTHON)'; export PYTHON;

# ---- the public API: export list, a client built from the installed tree -------------
# tests/cli/exports.sh: nm -D of liblumx.so equals the declarations of the
# installed headers.
cli_tests += tests/cli/exports.sh
# tests/cli/api_example.sh: examples/api/matmul.c built from an installed
# tree (DESTDIR) with pkg-config lumx, run, its product checked.
cli_tests += tests/cli/api_example.sh
# tests/cli/layers.sh: calls between the library's folders are those the
# map of the source tree in README.md allows (formats/ never calls image/).
cli_tests += tests/cli/layers.sh
AM_TESTS_ENVIRONMENT += LUMX_CC='$(CC) $(SAN_CFLAGS) $(SAN_LDFLAGS)'; export LUMX_CC;
AM_TESTS_ENVIRONMENT += LUMX_CPP='$(CPP)'; export LUMX_CPP; \
	LUMX_PUBLIC_HEADERS='$(lumxinclude_HEADERS)'; export LUMX_PUBLIC_HEADERS;

# ---- the format documents -----------------------------------------------------------
# Every citation of a section of formats/radiance.md or formats/lmx.md names
# one that exists (tests/doc/citations.sh).
cli_tests += tests/doc/citations.sh

# ---- the distribution tarball (make dist, make distcheck) ---------------------------
# Data directories go in whole, so that a new fixture, seed corpus, benchmark
# or example needs no entry here.  The hook adds the loose files of tests/
# (helper scripts, fuzz targets not listed above, their dictionaries) by
# pattern, and takes out anything an in-tree build or an editor left in the
# copied directories: the tarball holds sources only.
EXTRA_DIST += fixtures tests/fuzz/seeds bench examples tests/mkfixtures.sh
dist-hook:
	@for f in $(srcdir)/tests/*.sh $(srcdir)/tests/*/*.sh $(srcdir)/tests/*/*.tst \
	    $(srcdir)/tests/fuzz/*.c $(srcdir)/tests/fuzz/*.h $(srcdir)/tests/fuzz/*.dict; do \
	  test -f "$$f" || continue; \
	  d=$(distdir)/$${f#$(srcdir)/}; \
	  test -f "$$d" || { $(MKDIR_P) "$${d%/*}" && cp -p "$$f" "$$d"; } || exit 1; \
	done
	@for d in fixtures tests/fuzz/seeds bench examples; do \
	  test -d "$(distdir)/$$d" || continue; \
	  find "$(distdir)/$$d" \( -name '*.o' -o -name '*.lo' -o -name '*.la' -o -name '*.a' \
	    -o -name '*.so' -o -name '.deps' -o -name '.libs' -o -name '.dirstamp' \
	    -o -name '*~' -o -name '*.log' -o -name '*.trs' \) -prune -exec rm -rf {} + || exit 1; \
	done
.PHONY: dist-hook
# the fuzz-replay loop builds programs automake does not know of
CLEANFILES += tests/fuzz/fuzz_*_replay

# ---- mutation testing (tests/mutants) ------------------------------------------------
# `make check-mutants`: each tests/mutants/NAME.mut, a hand-chosen change that
# gives a silently wrong answer, applied alone to a copy of the tree, must
# make the tests it names fail; prints KILLED/SURVIVED/STALE/BUILD-FAILED/
# SKIPPED per mutant and the kill rate (tests/mutants/README.md).  Run by
# hand: about 15 minutes on 2 cores.  MUTANTS="lux_weights hdr_decode" runs
# those only; MUTANTS_FLAGS passes options (--all-tests: the whole suite per
# mutant; -m DIR: the MPI build, default build-mpi/; --stale: only check that
# every mutant still applies).  check-mutants-fast: the small set for CI.
MUTANTS =
MUTANTS_FLAGS =
check-mutants: all $(check_PROGRAMS) $(check_LTLIBRARIES) $(check_DATA)
	bash $(srcdir)/tests/mutants/run.sh -b . $(MUTANTS_FLAGS) $(MUTANTS)
check-mutants-fast: all $(check_PROGRAMS) $(check_LTLIBRARIES) $(check_DATA)
	bash $(srcdir)/tests/mutants/run.sh -b . --fast $(MUTANTS_FLAGS) $(MUTANTS)
.PHONY: check-mutants check-mutants-fast
EXTRA_DIST += tests/mutants
