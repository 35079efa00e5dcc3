# SPDX-License-Identifier: MIT
# Shared by the MPI tests (sourced): mpirun on loopback, a work directory, and
# checks.  Skips (exit 77) loudly when mpirun is missing.
set -u
: "${LUMX:?}"
if ! command -v mpirun >/dev/null 2>&1; then
    echo "SKIP: mpirun not found (install openmpi-bin: .ci/setup mpi)"
    exit 77
fi
# as root (CI), OpenMPI wants both of these
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# loopback only, shared memory between the ranks, no single-copy (ptrace
# may be forbidden in containers), no binding (2 cores, 3 ranks)
export OMPI_MCA_btl=self,vader,tcp OMPI_MCA_btl_tcp_if_include=lo OMPI_MCA_oob_tcp_if_include=lo
export OMPI_MCA_btl_vader_single_copy_mechanism=none OMPI_MCA_hwloc_base_binding_policy=none
export OMPI_MCA_rmaps_base_oversubscribe=1
MPIRUN="mpirun --oversubscribe -np"
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-mpi.XXXXXX")
trap 'rm -rf "$work"' EXIT
# OpenMPI's session directory per test: two tests under make -j share
# /tmp/ompi.HOST.UID otherwise, and the first mpirun to finish removes it
# under the other ("mkdir ... No such file or directory", orte_init failed)
mkdir "$work/ompi"
export OMPI_MCA_orte_tmpdir_base="$work/ompi"
cd "$work" || exit 1
fails=0 n=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
bad() { n=$((n + 1)); fails=$((fails + 1)); echo "FAIL $n - $1"; }
# same NP NAME CMD...: run "lumx CMD" in dir one/ (one process) and in dir
# npNP/ under mpirun -np NP, both writing NAME; the bytes must be identical.
# Identical bytes would also come from rank 0 computing everything alone, so
# the job is run once more with the last rank made to die after its first
# unit of work (LUMX_MPI_DIE_AFTER): that must fail, i.e. the last rank had
# work.  With HELD=1 the product is one that is held whole, computed by rank
# 0 alone: then that run must succeed (no rank has a unit).  With NODEAL=why
# that run is left out (the hook only fires where units are saved as parts).
same() {
    np=$1 name=$2
    shift 2
    mkdir -p one "np$np"
    (cd one && { [ -f "$name" ] || "$LUMX" "$@"; }) || { bad "one process: $*"; return; }
    (cd "np$np" && rm -f "$name" && $MPIRUN "$np" "$LUMX" "$@") ||
        { bad "mpirun -np $np: $*"; return; }
    if cmp -s "one/$name" "np$np/$name"; then ok "-np $np: $* (bytes identical)"
    else bad "-np $np: $*: bytes differ"; cmp "one/$name" "np$np/$name" | head -3; fi
    if [ -n "${NODEAL:-}" ]; then
        echo "# -np $np: $*: not checked whether dealt out: $NODEAL"
        return
    fi
    mkdir -p dealt
    (cd dealt && rm -rf "$name" ".$name.lumx-work" &&
        LUMX_MPI_DIE_AFTER=1 LUMX_MPI_DIE_RANK=$((np - 1)) $MPIRUN "$np" "$LUMX" "$@") \
        > dealt.txt 2>&1
    rc=$?
    if [ "${HELD:-0}" = 1 ]; then
        if [ $rc = 0 ]; then ok "-np $np: $*: held whole, rank 0 alone"
        else bad "-np $np: $*: expected rank 0 alone, but rank $((np - 1)) had work (exit $rc)"; fi
    elif [ $rc != 0 ] && grep -q 'signal 6' dealt.txt; then
        ok "-np $np: $*: dealt out (rank $((np - 1)) had work)"
    else
        bad "-np $np: $*: not dealt out: rank $((np - 1)) had no unit (exit $rc)"
        tail -3 dealt.txt
    fi
    rm -rf dealt dealt.txt
}
finish() {
    echo "$n tests, $fails failed"
    [ "$fails" = 0 ]
}
