# SPDX-License-Identifier: MIT
AC_PREREQ([2.69])
AC_INIT([lumx], [0.1.0], [], [lumx])
AC_CONFIG_SRCDIR([src/cli/lumx.c])
AC_CONFIG_AUX_DIR([build-aux])
AC_CONFIG_MACRO_DIR([m4])
AC_CONFIG_HEADERS([config.h])
AM_INIT_AUTOMAKE([foreign subdir-objects parallel-tests -Wall -Werror 1.16])
# the .tst lines and the cmocka tests are TAP (Makefile.am: TAP_DRIVER)
AC_REQUIRE_AUX_FILE([tap-driver.sh])
AM_SILENT_RULES([yes])

AC_PROG_CC
AS_IF([test "x$ac_cv_prog_cc_c11" = xno],
      [AC_MSG_ERROR([a C11 compiler is required])])
AM_PROG_AR
LT_INIT([pic-only])
PKG_PROG_PKG_CONFIG
PKG_INSTALLDIR

AC_SYS_LARGEFILE

# ---- required libraries, all through pkg-config -------------------------------
PKG_CHECK_MODULES([ZSTD], [libzstd >= 1.4.0])
PKG_CHECK_MODULES([XML], [libxml-2.0 >= 2.9])
PKG_CHECK_MODULES([OPENEXR], [OpenEXR >= 3.0])
# OpenEXR.pc lists the C++ libraries too; lumx uses only the C API (OpenEXRCore),
# so link that one library and nothing else.
AC_MSG_CHECKING([for the OpenEXRCore library])
exr_save_LIBS=$LIBS
exr_libdir=`$PKG_CONFIG --variable=libdir OpenEXR`
exr_suffix=`$PKG_CONFIG --variable=libsuffix OpenEXR`
OPENEXR_LIBS="-L$exr_libdir -lOpenEXRCore$exr_suffix"
LIBS="$OPENEXR_LIBS $LIBS"
exr_save_CFLAGS=$CFLAGS
CFLAGS="$CFLAGS $OPENEXR_CFLAGS"
AC_LINK_IFELSE([AC_LANG_PROGRAM([[#include <openexr.h>]],
                                [[int a,b,c; exr_get_library_version(&a,&b,&c,0);]])],
               [AC_MSG_RESULT([$OPENEXR_LIBS])],
               [AC_MSG_FAILURE([cannot link OpenEXRCore ($OPENEXR_LIBS)])])
LIBS=$exr_save_LIBS
CFLAGS=$exr_save_CFLAGS
AC_SUBST([OPENEXR_LIBS])

# cairo: the drawn previews (PNG, SVG, PDF), heat maps and plans (images area).
# Required: without it there would be no picture one can read.  The text is
# drawn in the system's fonts (fontconfig); Debian's fonts-dejavu-core
# provides DejaVu Sans.
PKG_CHECK_MODULES([CAIRO], [cairo >= 1.14 cairo-png cairo-svg cairo-pdf fontconfig])

PKG_CHECK_MODULES([BLAS], [openblas], [],
  [PKG_CHECK_MODULES([BLAS], [cblas], [],
    [AC_MSG_ERROR([a CBLAS is required: install libopenblas-dev])])])

AX_SAVE_CFLAGS=$CFLAGS
CFLAGS="$CFLAGS -pthread"
AC_CHECK_FUNC([pthread_create], [], [AC_MSG_ERROR([pthreads are required])])
CFLAGS=$AX_SAVE_CFLAGS
PTHREAD_CFLAGS=-pthread
PTHREAD_LIBS=-pthread
AC_SUBST([PTHREAD_CFLAGS])
AC_SUBST([PTHREAD_LIBS])
AC_SEARCH_LIBS([sqrt], [m])

# ---- Python (optional): `make install` puts python/lumx.py where it finds it ---
# Prefer a python3 that imports numpy (the module needs it); PYTHON=... chooses.
AS_IF([test -z "$PYTHON"],
  [for lumx_py in python3 /usr/bin/python3; do
     AS_IF([command -v $lumx_py >/dev/null 2>&1 && $lumx_py -c 'import numpy' >/dev/null 2>&1],
           [PYTHON=`command -v $lumx_py`; break])
   done])
AM_PATH_PYTHON([3.7], [], [PYTHON=:])
AM_CONDITIONAL([HAVE_PYTHON], [test "x$PYTHON" != x:])
# A directory the interpreter searches, under the prefix, when there is one
# (Debian's python3 searches PREFIX/lib/python3.X/dist-packages for /usr/local,
# not the site-packages that automake derives); --with-pythondir=DIR sets it.
AC_ARG_WITH([pythondir],
  [AS_HELP_STRING([--with-pythondir=DIR],
    [install lumx.py in DIR @<:@a directory on sys.path under the prefix, else pythondir@:>@])],
  [pythondir=$withval],
  [AS_IF([test "x$PYTHON" != x:],
    [lumx_prefix=$prefix
     test "x$lumx_prefix" = xNONE && lumx_prefix=$ac_default_prefix
     lumx_pydir=`$PYTHON -c "import sys
p = '$lumx_prefix'.rstrip('/') + '/'
print(next((d for d in sys.path if d.startswith(p) and d.endswith(('-packages',))), ''))" 2>/dev/null`
     AS_IF([test -n "$lumx_pydir"],
       [pythondir='${prefix}/'`echo "$lumx_pydir" | sed "s,^$lumx_prefix/*,,"`])])])
AC_SUBST([pythondir])

# cmocka is needed only by `make check`.
PKG_CHECK_MODULES([CMOCKA], [cmocka >= 1.1], [have_cmocka=yes], [have_cmocka=no])
AM_CONDITIONAL([HAVE_CMOCKA], [test "x$have_cmocka" = xyes])

# ---- MPI (optional, issue 9): OpenMPI's pkg-config module, else mpicc --showme --
AC_ARG_WITH([mpi],
  [AS_HELP_STRING([--with-mpi@<:@=auto|yes|no@:>@],
    [run matmul/timestep/trace on MPI ranks (OpenMPI: libopenmpi-dev) @<:@auto@:>@])],
  [], [with_mpi=auto])
have_mpi=no
AS_IF([test "x$with_mpi" != xno],
  [PKG_CHECK_MODULES([MPI], [ompi-c], [have_mpi=yes],
    [AS_IF([command -v mpicc >/dev/null 2>&1],
      [MPI_CFLAGS=`mpicc --showme:compile 2>/dev/null`
       MPI_LIBS=`mpicc --showme:link 2>/dev/null`
       AS_IF([test -n "$MPI_LIBS"], [have_mpi=yes])])])])
AS_IF([test "x$have_mpi" = xyes],
  [mpi_save_CFLAGS=$CFLAGS
   mpi_save_LIBS=$LIBS
   CFLAGS="$CFLAGS $MPI_CFLAGS"
   LIBS="$MPI_LIBS $LIBS"
   AC_LINK_IFELSE([AC_LANG_PROGRAM([[#include <mpi.h>]],
                                   [[int f; MPI_Initialized(&f); return MPI_VERSION < 3;]])],
                  [], [have_mpi=no])
   CFLAGS=$mpi_save_CFLAGS
   LIBS=$mpi_save_LIBS])
AS_IF([test "x$with_mpi" = xyes && test "x$have_mpi" = xno],
  [AC_MSG_ERROR([--with-mpi: no usable MPI 3 (install libopenmpi-dev)])])
AC_MSG_CHECKING([whether to build the MPI glue])
AC_MSG_RESULT([$have_mpi])
AS_IF([test "x$have_mpi" = xyes],
  [AC_DEFINE([LUMX_HAVE_MPI], [1], [Built with MPI (src/mpi)])],
  [MPI_CFLAGS= MPI_LIBS=])
AC_SUBST([MPI_CFLAGS])
AC_SUBST([MPI_LIBS])
AM_CONDITIONAL([HAVE_MPI], [test "x$have_mpi" = xyes])

# ---- options -------------------------------------------------------------------
AC_ARG_ENABLE([sanitizers],
  [AS_HELP_STRING([--enable-sanitizers], [build with AddressSanitizer and UBSan])],
  [], [enable_sanitizers=no])
AS_IF([test "x$enable_sanitizers" = xyes],
  [SAN_CFLAGS="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
   SAN_LDFLAGS="-fsanitize=address,undefined"])
AC_SUBST([SAN_CFLAGS])
AC_SUBST([SAN_LDFLAGS])

AC_ARG_ENABLE([fuzzing],
  [AS_HELP_STRING([--enable-fuzzing], [build libFuzzer targets (needs CC=clang)])],
  [], [enable_fuzzing=no])
AM_CONDITIONAL([ENABLE_FUZZING], [test "x$enable_fuzzing" = xyes])
# Fuzzing instruments the whole library for coverage (and ASan/UBSan); only
# the fuzz targets themselves link libFuzzer's main.
AS_IF([test "x$enable_fuzzing" = xyes],
  [SAN_CFLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -g"
   SAN_LDFLAGS="-fsanitize=address,undefined"])

AC_ARG_ENABLE([gcov],
  [AS_HELP_STRING([--enable-gcov], [build with coverage instrumentation])],
  [], [enable_gcov=no])
AS_IF([test "x$enable_gcov" = xyes], [GCOV_CFLAGS="--coverage -O0"])
AC_SUBST([GCOV_CFLAGS])

WARN_CFLAGS="-Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes -Wpointer-arith -Wvla -Wformat=2"
AC_SUBST([WARN_CFLAGS])

AC_CONFIG_FILES([Makefile lumx.pc])
AC_OUTPUT

AS_ECHO(["
lumx $PACKAGE_VERSION configured
  compiler:    $CC $CFLAGS
  zstd:        $ZSTD_LIBS
  libxml2:     $XML_LIBS
  OpenEXRCore: $OPENEXR_LIBS
  BLAS:        $BLAS_LIBS
  cmocka:      $have_cmocka
  MPI:         $have_mpi
  Python:      $PYTHON (lumx.py into $pythondir)
  sanitizers:  $enable_sanitizers   fuzzing: $enable_fuzzing
"])
