#!/bin/sh
# SPDX-License-Identifier: MIT
# The README's commands on a fresh machine: a minimal Debian chroot
# (debootstrap --variant=minbase, the release this machine runs: no gcc, no
# make, nothing but apt and a shell) that gets only what .ci/setup installs,
# a clean clone of the committed branch as ci/main and ../shared beside it as
# ci/shared (CI's layout), /proc and /dev but no /dev/pts (no pseudo-terminal,
# as in a container started without -t) and no /sys.  Then, as root inside,
# the stages asked for:
#
#     demo        .ci/setup demo: the default job (it builds first)
#     check       .ci/setup check: the whole test suite (the README's command)
#     distcheck   .ci/setup build, then make -C build distcheck
#     sanitize, fuzz, valgrind, mpi   the .ci/setup stage of that name
#
# Run by hand, as root, never from make check.  Measured on 2 cores: the
# base system once (debootstrap, a few minutes), then demo 1 to 3 minutes
# and check 2 to 4 (depending on the load), downloading 115 MB from Debian's
# registry (package lists and what .ci/setup installs), mpi 25 MB more and
# 8 minutes; the root grows to 1.2 GB.
#
#     tests/fresh-machine.sh [-k] [-r ROOT] [STAGE...]
#
# STAGE defaults to demo check, run in the order given, all in the same
# root (check reuses demo's build); the first that fails ends the run
# (exit 1), or with -k every stage runs and the exit status says whether
# one failed.  ROOT defaults to fresh-root beside the worktree (outside it:
# never commit it).  The first run keeps the bootstrapped base as
# ROOT.base.tar; every run starts again from it, so nothing of a previous
# run (packages, build) is left over.  Each stage's output is in
# ROOT.STAGE.log.  The mirror is $MIRROR (http://deb.debian.org/debian).
# Uncommitted changes are not tested: the clone has only the commits.  The
# environment inside is PATH and HOME only, plus OPENBLAS_CORETYPE,
# FUZZ_SECONDS and FUZZ_TOTAL when set (e.g. FUZZ_SECONDS=3 FUZZ_TOTAL=60
# for a quick fuzz stage).
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
ROOT=$(dirname "$top")/fresh-root
keep=0
while getopts kr: o; do
    case $o in
    k) keep=1 ;;
    r) ROOT=$OPTARG ;;
    *) echo "usage: $0 [-k] [-r ROOT] [demo|check|distcheck|sanitize|fuzz|valgrind|mpi]..." >&2
       exit 2 ;;
    esac
done
shift $((OPTIND - 1))
[ $# -gt 0 ] || set -- demo check
for s in "$@"; do
    case $s in
    demo | check | distcheck | sanitize | fuzz | valgrind | mpi) ;;
    *) echo "$0: unknown stage $s" >&2; exit 2 ;;
    esac
done
MIRROR=${MIRROR:-http://deb.debian.org/debian}
[ "$(id -u)" = 0 ] || { echo "$0: needs root (debootstrap, chroot, mount)" >&2; exit 2; }
case $ROOT in
/*) ;;
*) ROOT=$(pwd)/$ROOT ;;
esac
case $ROOT/ in
"$top"/*) echo "$0: $ROOT is inside the worktree" >&2; exit 2 ;;
esac
codename=$(. /etc/os-release && echo "$VERSION_CODENAME")
[ -n "$codename" ] || { echo "$0: no VERSION_CODENAME in /etc/os-release" >&2; exit 2; }
git -C "$top" diff --quiet HEAD 2>/dev/null ||
    echo "fresh-machine: the worktree has uncommitted changes; only the commits are tested" >&2

mounted() { grep -q " $1 " /proc/self/mounts; }
umount_all() {
    for m in dev/shm dev proc; do
        if mounted "$ROOT/$m"; then umount "$ROOT/$m" || umount -l "$ROOT/$m"; fi
    done
}
trap umount_all EXIT
trap 'exit 130' INT TERM HUP

# --- the base system, bootstrapped once --------------------------------------
if [ ! -f "$ROOT.base.tar" ]; then
    command -v debootstrap > /dev/null ||
        { apt-get install -y -q --no-install-recommends debootstrap ||
            { apt-get update -q && apt-get install -y -q --no-install-recommends debootstrap; }; }
    umount_all
    rm -rf "$ROOT.tmp"
    debootstrap --variant=minbase "$codename" "$ROOT.tmp" "$MIRROR"
    # as a container image: the package lists are not kept
    rm -rf "$ROOT.tmp"/var/lib/apt/lists/* "$ROOT.tmp"/var/cache/apt/archives/*.deb
    tar -C "$ROOT.tmp" -cf "$ROOT.base.tar.tmp" .
    mv "$ROOT.base.tar.tmp" "$ROOT.base.tar"
    rm -rf "$ROOT.tmp"
fi

# --- a fresh copy of it, the project and ../shared ----------------------------
umount_all
for m in proc dev dev/shm; do
    ! mounted "$ROOT/$m" || { echo "$0: $ROOT/$m is still mounted" >&2; exit 1; }
done
rm -rf "$ROOT"
mkdir -p "$ROOT"
tar -C "$ROOT" -xf "$ROOT.base.tar"
cp /etc/resolv.conf "$ROOT/etc/resolv.conf"
mkdir -p "$ROOT/ci"
git clone -q --no-local "$top" "$ROOT/ci/main"
if [ -d "$top/../shared" ]; then
    cp -a "$top/../shared" "$ROOT/ci/shared"
else
    echo "fresh-machine: no ../shared beside the worktree: its tests will SKIP" >&2
fi
git -C "$ROOT/ci/main" log -1 --format='fresh-machine: testing %h %s' >&2

mount -t proc proc "$ROOT/proc"
# not recursive: /dev/pts stays an empty directory (no pseudo-terminal)
mount --bind /dev "$ROOT/dev"
mount -t tmpfs -o mode=1777,size=512m tmpfs "$ROOT/dev/shm"

# --- the stages, as root, with a clean environment and no terminal -----------
failed=
for s in "$@"; do
    case $s in
    distcheck) cmd='.ci/setup build && make -C build -j"$(nproc)" distcheck' ;;
    *) cmd=".ci/setup $s" ;;
    esac
    echo "fresh-machine: $s: $cmd (log: $ROOT.$s.log)" >&2
    start=$(date +%s)
    if env -i PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin HOME=/root \
        ${OPENBLAS_CORETYPE:+OPENBLAS_CORETYPE=$OPENBLAS_CORETYPE} \
        ${FUZZ_SECONDS:+FUZZ_SECONDS=$FUZZ_SECONDS} ${FUZZ_TOTAL:+FUZZ_TOTAL=$FUZZ_TOTAL} \
        setsid chroot "$ROOT" /bin/sh -c "cd /ci/main && $cmd" < /dev/null > "$ROOT.$s.log" 2>&1; then
        echo "fresh-machine: $s: ok ($(($(date +%s) - start)) s)" >&2
    else
        echo "fresh-machine: $s: FAILED ($(($(date +%s) - start)) s); the end of $ROOT.$s.log:" >&2
        tail -40 "$ROOT.$s.log" >&2
        [ $keep = 1 ] || exit 1
        failed="$failed $s"
    fi
done
[ -z "$failed" ] || { echo "fresh-machine: failed:$failed" >&2; exit 1; }
