# SPDX-License-Identifier: MIT
"""python/lumx.py against lumx's C reader on the same files.

Run by tests/cli/python.sh with a python3 that imports numpy; $LUMX is the
lumx binary, $FIXTURES the fixtures directory, $SRCDIR the source tree.
Every check prints "ok NAME" or "FAIL NAME: why" (or "SKIP NAME: why" for a
missing facility); the exit status is 1 when one failed.

The C reader is the reference: `lumx convert --to npy` writes what it read
(a .npy file is the values' bytes, so nothing is lost), `lumx info` what it
understood of the header, `lumx convert --to csv` the labels of the axes.
Values are compared bit for bit (NaN included): both read the same bytes,
so no tolerance is needed anywhere.
"""

import ctypes
import ctypes.util
import io
import math
import os
import random
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import traceback

import numpy as np

SRCDIR = os.environ["SRCDIR"]
sys.path.insert(0, os.path.join(SRCDIR, "python"))
import lumx  # noqa: E402

LUMX = os.environ["LUMX"]
FIX = os.environ["FIXTURES"]
WORK = tempfile.mkdtemp(prefix="lumx-py.")
results = {"ok": 0, "fail": 0, "skip": 0}


class Skip(Exception):
    pass


def check(fn):
    """Run one check; its docstring's first line is its name."""
    name = fn.__name__[6:] if fn.__name__.startswith("check_") else fn.__name__
    t = time.time()
    try:
        fn()
    except Skip as e:
        results["skip"] += 1
        print("SKIP %s: %s" % (name, e))
    except Exception:
        results["fail"] += 1
        print("FAIL %s:" % name)
        print("  " + traceback.format_exc().replace("\n", "\n  "))
    else:
        results["ok"] += 1
        print("ok   %s (%.1f s)" % (name, time.time() - t))
    sys.stdout.flush()
    return fn


def run(*args, stdin=None, ok=True):
    p = subprocess.run([LUMX] + list(args), cwd=WORK, stdin=stdin, stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE)
    if ok and p.returncode:
        raise AssertionError("lumx %s: exit %d: %s" % (" ".join(args), p.returncode,
                                                       p.stderr.decode(errors="replace")))
    return p


def w(name):
    return os.path.join(WORK, name)


def same(a, b):
    """Bitwise equal arrays (NaN payloads included), with shape and dtype."""
    a, b = np.asarray(a), np.asarray(b)
    return (a.shape == b.shape and a.dtype == b.dtype and
            a.tobytes() == np.ascontiguousarray(b).tobytes())


def outer(a, key):
    """numpy's a[key] with each index applied to its own axis: two index
    arrays select rows x columns (as lumx.Matrix does), not pairs."""
    if not isinstance(key, tuple):
        key = (key,)
    ax = 0
    for k in key:
        if isinstance(k, (int, np.integer)):
            a = np.take(a, k, axis=ax)
        else:
            a = a[(slice(None),) * ax + (k,)]
            ax += 1
    return a


def c_read(path):
    """What the C reader reads: (array, info lines) or (None, its message)."""
    out = w("c-read.npy")
    if os.path.exists(out):
        os.unlink(out)
    p = run("convert", "--allow-nonfinite", "--no-history", "--to", "npy", path, out, ok=False)
    if p.returncode:
        return None, p.stderr.decode(errors="replace")
    info = run("info", path).stdout.decode().split("\n")
    return np.load(out), info


def info_field(info, key):
    for line in info:
        if line.startswith(key + ":"):
            return line.split(":", 1)[1].strip()
    return None


def info_history(info):
    """The history lines `lumx info` prints, indented, after "history:"."""
    if "history:" not in info:
        return []
    return [l[2:] for l in info[info.index("history:") + 1:] if l.startswith("  ")]


def compare_header(m, info, what):
    dims = info_field(info, "dimensions").split(" (")[0].split(" x ")
    assert (m.nrows, m.ncols, m.ncomp) == tuple(int(x) for x in dims), (what, dims)
    assert info_field(info, "element") == ("float64" if m.dtype.itemsize == 8 else "float32")
    assert info_field(info, "units") == m.units, (what, m.units)
    assert info_field(info, "components") == m.components, (what, m.components)
    assert info_field(info, "rows").split()[0] == m.rows.kind, (what, m.rows.kind)
    assert info_field(info, "columns").split()[0] == m.cols.kind, (what, m.cols.kind)
    assert info_history(info) == m.history, (what, info_history(info), m.history)


def pipe_open(path, fn):
    """fn(file object) on a real pipe fed with the file's bytes (no seeking)."""
    r, wfd = os.pipe()
    data = open(path, "rb").read()

    def feed():
        with os.fdopen(wfd, "wb") as f:
            try:
                f.write(data)
            except BrokenPipeError:
                pass

    t = threading.Thread(target=feed)
    t.start()
    try:
        with os.fdopen(r, "rb") as f:
            return fn(f)
    finally:
        t.join()


def accepts(path, c_arr, c_info, what):
    """Python reads path (from the file and from a pipe) as the C reader did."""
    with lumx.open(path) as m:
        a = m.read()
        assert same(a, c_arr), "%s: values differ from the C reader's" % what
        compare_header(m, c_info, what)
        assert m.shape == c_arr.shape
    b = pipe_open(path, lumx.load)
    assert same(b, c_arr), "%s: values from a pipe differ" % what


def refuses(path, c_msg, what):
    """Python refuses path (from the file and from a pipe) as the C reader did."""
    for how in ("file", "pipe"):
        try:
            if how == "file":
                lumx.load(path)
            else:
                pipe_open(path, lumx.load)
        except lumx.LumxError as e:
            msg = str(e)
            if how == "file":
                assert os.path.basename(path) in msg, "%s: %r does not name the file" % (what, msg)
            continue
        raise AssertionError("%s (%s): Python reads what the C reader refuses: %s"
                             % (what, how, c_msg.strip()))


# ---- every fixture: the same decision as the C reader, the same values ----------


@check
def check_fixtures():
    # BSDF XML files are no matrix files: the C reader makes a Klems matrix of
    # them (as rmtxop does), which is `lumx bsdf`'s work, not the module's
    names = sorted(n for n in os.listdir(FIX) if not n.endswith(".xml"))
    assert names, "no fixtures"
    read = 0
    for n in names:
        p = os.path.join(FIX, n)
        arr, info = c_read(p)
        if arr is not None:
            accepts(p, arr, info, n)
            read += 1
        else:
            refuses(p, info, n)
    # the C reader reads the ok-* matrices; the rest it refuses
    assert read >= 7, read
    print("     %d fixtures, %d read by both, %d refused by both" % (len(names), read,
                                                                  len(names) - read))


@check
def check_damaged_fixtures_raise_what_they_are():
    cases = [("bad-checksum.lmx", lumx.CorruptError, "tile 0,0 (2 x 3) at byte 119: checksum "
              "mismatch"),
             ("truncated-no-end.lmx", lumx.TruncatedError, "no end record"),
             ("tile-claims-1tb.lmx", lumx.CorruptError, "payload of 1099511627776 bytes is "
              "impossible"),
             ("bad-magic.lmx", lumx.LumxError, "unknown format"),
             ("truncated.mtx", lumx.TruncatedError, "truncated"),
             ("npy-bigendian.npy", lumx.UnsupportedError, "big-endian"),
             ("npy-truncated.npy", lumx.TruncatedError, "truncated")]
    for name, cls, text in cases:
        try:
            lumx.load(os.path.join(FIX, name))
        except cls as e:
            assert text in str(e), (name, str(e))
        else:
            raise AssertionError("%s: no %s" % (name, cls.__name__))
    # a stream is checked as it comes: the damaged tile, then the missing end
    for name, cls, text in [("bad-checksum.lmx", lumx.CorruptError, "checksum mismatch"),
                            ("truncated-no-end.lmx", lumx.TruncatedError, "end record")]:
        try:
            pipe_open(os.path.join(FIX, name), lumx.load)
        except cls as e:
            assert text in str(e), (name, str(e))
        else:
            raise AssertionError("%s from a pipe: no %s" % (name, cls.__name__))


# ---- files lumx makes: tilings, types, components, codecs, axes, streams ---------

GEN = {
    "one.lmx": ["gen", "--shape", "1x1x1"],
    "row.lmx": ["gen", "--shape", "1x7x3", "--tile", "1x2"],
    "primes.lmx": ["gen", "--shape", "37x53x3", "--tile", "8x16"],
    "raw64.lmx": ["gen", "--shape", "37x53x1", "--dtype", "float64", "--tile", "5x7", "--level",
                  "0", "--night"],
    "zrows.lmx": ["gen", "--shape", "50x60x5", "--zero-rows", "0.5", "--tile", "7x11"],
    "wide.lmx": ["gen", "--shape", "300x2500x3"],
    "sky.lmx": ["gen", "--shape", "146x48x3", "--rows", "sky mf=1 ground=first", "--cols",
                "time n=48 start=06-21T00:30 step=60 year=2024 tz=-8 lat=37.72 lon=-122.22 "
                "elev=3", "--units", "radiance", "--components", "rgb", "--tile", "20x10"],
    "klems.lmx": ["gen", "--shape", "145x145x1", "--rows",
                  "klems basis=full normal=0,-1,0 up=0,0,1", "--cols", "klems basis=full",
                  "--units", "coefficient", "--components", "y"],
}


def make_generated():
    for name, args in GEN.items():
        if not os.path.exists(w(name)):
            run(*(args + [name]))
    # a selection of a time axis (rows.select), the history of two commands
    run("slice", "--months", "6-6", "--hours", "9-17", "sky.lmx", "-o", "sel.lmx")
    # sensors with points, a pixel axis with a view, explicit times: lumx.* lines of a
    # Radiance file, the way lumx keeps structure through Radiance
    with open(w("struct.txt"), "w") as f:
        f.write("#?RADIANCE\nsome command line\nlumx.rows=sensor n=2\n"
                "lumx.rows.points=0 0 0.8 0 0 1 1.5 2 0.8 0 0 1\n"
                "lumx.cols=time n=3 year=2023\nlumx.cols.times=30 90 1470.5\n"
                "lumx.units=illuminance\nlumx.meta.site=oakland\nNROWS=2\nNCOLS=3\nNCOMP=1\n"
                "FORMAT=ascii\n\n1 2 3\n4 5 6\n")
    run("convert", "struct.txt", "struct.lmx")
    # a backslash and a newline in a value are escaped in the LMX metadata (lmx.md 4)
    run("convert", "--no-history", "--meta", "path=C:\\lumx\\new", "--meta", "note=two\nlines",
        "struct.lmx", "meta.lmx")
    with open(w("pix.txt"), "w") as f:
        f.write("#?RADIANCE\nlumx.rows=pixel width=3 height=2\n"
                "lumx.rows.view=-vtv -vp 0 0 1 -vd 0 1 0 -vu 0 0 1 -vh 45 -vv 30\n"
                "NROWS=6\nNCOLS=1\nNCOMP=3\nFORMAT=ascii\n\n" +
                " ".join(str(k / 4) for k in range(18)) + "\n")
    run("convert", "pix.txt", "pix.lmx")
    # streams of unknown length: Radiance float without NROWS= through a pipe
    rng = np.random.default_rng(5)
    data = rng.random((45, 17, 3)).astype("<f4")
    head = b"#?RADIANCE\nNCOLS=17\nNCOMP=3\nFORMAT=float\n\n"
    for name, tile in (("unknown.lmx", "8x5"), ("unknown1.lmx", "45x17")):
        p = subprocess.run([LUMX, "convert", "--tile", tile, "-", name], cwd=WORK,
                           input=head + data.tobytes(), stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE)
        assert p.returncode == 0, p.stderr
    assert open(w("unknown.lmx"), "rb").read()[17] & 1, "not a stream of unknown length"


make_generated()
GENERATED = sorted(n for n in os.listdir(WORK) if n.endswith(".lmx"))


@check
def check_generated_files():
    for n in GENERATED:
        arr, info = c_read(w(n))
        assert arr is not None, (n, info)
        accepts(w(n), arr, info, n)


@check
def check_random_access():
    rnd = random.Random(7)
    # (wide.lmx's tiles of 1 MiB are checked by the other checks: here small
    # tiles, so that many selections cost little)
    for n in ("primes.lmx", "raw64.lmx", "zrows.lmx", "unknown.lmx", "row.lmx"):
        full, _ = c_read(w(n))
        with lumx.open(w(n)) as m:
            R, C = m.nrows, m.ncols
            keys = [(0, 0), (-1, -1), (R // 2,), (slice(None), C - 1), (slice(1, None, 3),
                                                                         slice(None, None, -2)),
                    (np.array([R - 1, 0, 0]), np.array([C // 2, 0])),
                    (np.arange(R) % 3 == 1, slice(2, 5)), (slice(R, R), slice(None))]
            for _ in range(25):
                ri = [rnd.randrange(-R, R) for _ in range(rnd.randint(1, 4))]
                ci = [rnd.randrange(-C, C) for _ in range(rnd.randint(1, 4))]
                keys.append((np.array(ri), np.array(ci)) if rnd.random() < 0.5 else
                            (ri[0], slice(min(ci[0] % C, C - 1), None, rnd.randint(1, 4))))
            if m.ncomp > 1:
                keys += [(slice(None), slice(None), 1), (0, 0, -1), (slice(2), 3, [0, 2])]
            for k in keys:
                got, want = m[k], outer(full, k)
                assert same(got, want), (n, k, got.shape, want.shape)
            assert same(m.read(rows=[2, 0], cols=slice(1, 3)) if R > 2 and C > 2 else m.read(),
                        full[[2, 0]][:, 1:3] if R > 2 and C > 2 else full)
            assert same(m.read(rows=1 % R, cols=[0]), full[[1 % R]][:, [0]])
            for bad in ((R, 0), (0, C), (-R - 1, 0)):
                try:
                    m[bad]
                except IndexError:
                    pass
                else:
                    raise AssertionError("%s: %s does not raise IndexError" % (n, bad))


@check
def check_only_the_tiles_asked_for():
    """A region reads, checks and decodes only the tiles it overlaps."""
    m = lumx.open(w("primes.lmx"))  # 37 x 53 in tiles of 8 x 16: 5 x 4 tiles
    seen = []
    orig = m._lmx._pread

    def counting(off, n, what):
        if what == "tile payload":
            seen.append(off)
        return orig(off, n, what)

    m._lmx._pread = counting
    m[9, 17]
    assert len(seen) == 1, seen
    del seen[:]
    m[8:16, 30:40]  # tile row 1, tile columns 1 and 2
    assert len(seen) == 2, seen
    del seen[:]
    m[:, 0]
    assert len(seen) == 5, seen
    m.close()


@check
def check_axes():
    m = lumx.open(w("sky.lmx"))
    assert m.rows.kind == "sky" and m.rows.mf == 1 and m.rows.ground == "first"
    assert m.rows.size == 146 and m.units == "radiance" and m.components == "rgb"
    t = m.cols
    assert t.kind == "time" and t.n == 48 and t.year == 2024 and t.step == 60
    assert t.site == (-8.0, 37.72, -122.22, 3.0), t.site
    # 2024 is a leap year: June 21 is day 172 (0-based)
    assert t.minutes[0] == (172 * 24 + 0.5) * 60, t.minutes[0]
    assert str(t.times[0]) == "2024-06-21T00:30:00" and str(t.times[-1]) == "2024-06-22T23:30:00"
    s = lumx.open(w("sel.lmx"))
    assert s.cols.kind == "time" and s.cols.size == s.ncols == 16, s.cols.select
    assert s.cols.select == [(9, 8), (33, 8)], s.cols.select
    assert [str(x)[11:16] for x in s.cols.times[:2]] == ["09:30", "10:30"]
    assert len(s.history) == 2 and s.history[1].startswith("lumx slice")
    k = lumx.open(w("klems.lmx"))
    assert k.rows.basis == "full" and k.rows.nbins == 145 and k.rows.normal == (0, -1, 0)
    assert k.rows.up == (0, 0, 1) and k.cols.normal is None and k.shape == (145, 145)
    st = lumx.open(w("struct.lmx"))
    assert st.rows.kind == "sensor" and st.rows.points.shape == (2, 6)
    assert list(st.rows.points[1]) == [1.5, 2, 0.8, 0, 0, 1]
    assert list(st.cols.minutes) == [30, 90, 1470.5] and st.cols.year == 2023
    assert st.meta == {"site": "oakland"} and st.units == "illuminance"
    assert st.radiance == ["some command line"], st.radiance
    mt = lumx.open(w("meta.lmx"))
    assert mt.meta == {"site": "oakland", "path": "C:\\lumx\\new", "note": "two\nlines"}, mt.meta
    assert b"meta.path=C:\\\\lumx\\\\new\nmeta.note=two\\nlines\n" in open(w("meta.lmx"),
                                                                                  "rb").read()
    p = lumx.open(w("pix.lmx"))
    assert (p.rows.width, p.rows.height) == (3, 2) and p.rows.view.startswith("-vtv")
    # the labels are the ones lumx writes as CSV column titles
    for n, ax in (("sky.lmx", "cols"), ("sel.lmx", "cols"), ("klems.lmx", "cols"),
                  ("pix.lmx", "rows"), ("struct.lmx", "rows"), ("primes.lmx", "cols")):
        src = n
        if ax == "rows":
            run("transpose", n, "-o", "t-" + n)
            src = "t-" + n
        head = run("convert", "--to", "csv", src, "-").stdout.decode().split("\n", 1)[0]
        mm = lumx.open(w(src))
        cells = head.split(",")[1:]
        if mm.ncomp > 1:
            cells = [c.rsplit(" ", 1)[0] for c in cells[::mm.ncomp]]
        assert cells == mm.cols.labels(), (n, cells[:4], mm.cols.labels()[:4])


# ---- Radiance matrices and .npy files ------------------------------------------------


@check
def check_radiance_and_npy():
    for to, name in (("ascii", "p.txt"), ("float", "p.mtx"), ("double", "p.dbl"),
                     ("npy", "p.npy")):
        run("convert", "--to", to, "sky.lmx", name)
        arr, info = c_read(w(name))
        accepts(w(name), arr, info, name)
        m = lumx.open(w(name))
        # the structure comes back from the lumx.* lines (not in .npy); the
        # history is kept as Radiance header lines
        if to != "npy":
            assert m.rows.kind == "sky" and m.cols.kind == "time" and m.cols.year == 2024
            assert m.radiance[0].startswith("lumx gen --shape 146x48x3"), m.radiance
            assert m.radiance[-1].startswith("lumx convert --to " + to), m.radiance
    # EXPOSURE and COLORCORR are divided out, as the C reader does
    with open(w("exp.txt"), "w") as f:
        f.write("#?RADIANCE\nEXPOSURE=2.5\nCOLORCORR= 1 0.5 3\nNROWS=2\nNCOLS=2\nNCOMP=3\n"
                "FORMAT=ascii\n\n" + " ".join(str(k * 0.37) for k in range(12)) + "\n")
    arr, info = c_read(w("exp.txt"))
    accepts(w("exp.txt"), arr, info, "exp.txt")
    # float64 reading of ascii, as --dtype float64
    run("convert", "--dtype", "float64", "--to", "npy", "exp.txt", "exp64.npy")
    assert same(lumx.load(w("exp.txt"), dtype=np.float64), np.load(w("exp64.npy")))


# ---- the pure-Python zstd decoder ------------------------------------------------------


def libzstd():
    for name in (ctypes.util.find_library("zstd"), "libzstd.so.1"):
        try:
            lib = ctypes.CDLL(name)
        except (OSError, TypeError):
            continue
        lib.ZSTD_compress.restype = ctypes.c_size_t
        lib.ZSTD_compress.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p,
                                      ctypes.c_size_t, ctypes.c_int]
        lib.ZSTD_compressBound.restype = ctypes.c_size_t
        lib.ZSTD_compressBound.argtypes = [ctypes.c_size_t]
        return lib
    raise Skip("no libzstd to compress with")


@check
def check_python_zstd_on_lumx_files():
    saved = lumx._ZSTD, lumx._ZSTD_NAME, os.environ.get("LUMX_PY_ZSTD")
    os.environ["LUMX_PY_ZSTD"] = "python"
    lumx._ZSTD = None
    try:
        assert lumx.zstd_backend() == "python"
        for n in ("row.lmx", "primes.lmx", "zrows.lmx", "unknown.lmx", "sky.lmx", "klems.lmx"):
            arr, info = c_read(w(n))
            accepts(w(n), arr, info, n + " (zstd in Python)")
        arr, info = c_read(os.path.join(FIX, "ok-night.lmx"))
        accepts(os.path.join(FIX, "ok-night.lmx"), arr, info, "ok-night.lmx")
    finally:
        lumx._ZSTD, lumx._ZSTD_NAME = saved[0], saved[1]
        if saved[2] is None:
            del os.environ["LUMX_PY_ZSTD"]
        else:
            os.environ["LUMX_PY_ZSTD"] = saved[2]


def geometric_bytes(seed, p, n):
    x = seed * 2654435761 % 2 ** 32 or 1
    out = bytearray()
    for _ in range(n):
        x = (1103515245 * x + 12345) % 2 ** 31
        out.append(min(255, int(math.log((x + 0.5) / 2 ** 31) / math.log(1 - p))))
    return bytes(out)


@check
def check_python_zstd_on_frames():
    """Frames of libzstd at several levels and kinds of content: the raw,
    RLE and compressed blocks, Huffman literals (1 and 4 streams, direct and
    FSE-coded weights, treeless), every sequence table mode, repeat offsets."""
    lib = libzstd()
    rng = np.random.default_rng(3)
    # sizes: a few blocks of 128 KiB at most (the decoder does some 2 MB/s)
    contents = [b"", b"x", b"ab" * 5000, os.urandom(3000),
                bytes(rng.integers(0, 4, 140000, dtype=np.uint8)),
                bytes(rng.geometric(0.05, 60000).clip(0, 255).astype(np.uint8)),
                np.sort(rng.random(10000)).astype("<f4").tobytes(),
                (b"the quick brown fox " * 300 + bytes(range(256)) * 20) * 2,
                bytes(rng.integers(0, 256, 20000, dtype=np.uint8) & 0xF0),
                # skewed bytes whose FSE-coded Huffman weights run out on the
                # first of the two states (a deterministic generator of our own)
                geometric_bytes(1, 0.08, 6000)]
    for level in (1, 4, 19, -3):
        for c in contents:
            cap = lib.ZSTD_compressBound(len(c))
            out = ctypes.create_string_buffer(cap)
            k = lib.ZSTD_compress(out, cap, c, len(c), level)
            frame = out.raw[:k]
            got = lumx._zstd_python(frame, len(c))
            assert bytes(got) == c, (level, len(c))
    # modes libzstd rarely picks, in a frame made by hand from RFC 8878: RLE
    # literals with RLE tables for all three codes (2 sequences of 2
    # literals and a 3-byte match at repeat offset 1), then a block of raw
    # literals whose sequence repeats those tables
    blk1 = bytes([0x29, 0x61, 0x02, 0x54, 0x02, 0x00, 0x00, 0x01])
    blk2 = bytes([0x10, 0x62, 0x63, 0x01, 0xFC, 0x01])
    frame = (b"\x28\xb5\x2f\xfd\x20\x10" + ((len(blk1) << 3) | 4).to_bytes(3, "little") + blk1
             + ((len(blk2) << 3) | 5).to_bytes(3, "little") + blk2)
    assert bytes(lumx._zstd_python(frame, 16)) == b"a" * 11 + b"bcccc"
    lib.ZSTD_decompress.restype = ctypes.c_size_t
    lib.ZSTD_decompress.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p,
                                    ctypes.c_size_t]
    out = ctypes.create_string_buffer(64)
    assert lib.ZSTD_decompress(out, 64, frame, len(frame)) == 16 and out.raw[:16] == (
        b"a" * 11 + b"bcccc"), "libzstd reads the hand-made frame otherwise"
    # damaged frames: an error of the module's own, never another exception
    base = []
    for c in (contents[2], contents[3], contents[5][:8000], contents[7][:9000]):
        cap = lib.ZSTD_compressBound(len(c))
        out = ctypes.create_string_buffer(cap)
        k = lib.ZSTD_compress(out, cap, c, len(c), 3)
        base.append((out.raw[:k], len(c)))
    rnd = random.Random(11)
    for _ in range(400):
        frame, size = base[rnd.randrange(len(base))]
        b = bytearray(frame)
        for _ in range(rnd.randint(1, 3)):
            b[rnd.randrange(len(b))] ^= 1 << rnd.randrange(8)
        if rnd.random() < 0.2:
            b = b[:rnd.randrange(len(b))]
        try:
            lumx._zstd_python(bytes(b), size)
        except lumx.LumxError:
            pass


# ---- XXH64 ------------------------------------------------------------------------------


@check
def check_xxh64():
    # the published values of the xxHash test suite
    assert lumx.xxh64(b"") == 0xEF46DB3751D8E999
    assert lumx.xxh64(b"a") == 0xD24EC4F1A98C6E5B
    assert lumx.xxh64(b"abc") == 0x44BC2CF5AD770999
    # libxxhash, an independent implementation, when present: every length
    # class (tails of 0..31 bytes, one stripe, many) and the numpy batches
    for name in (ctypes.util.find_library("xxhash"), "libxxhash.so.0"):
        try:
            lib = ctypes.CDLL(name)
            break
        except (OSError, TypeError):
            lib = None
    if lib is None:
        raise Skip("no libxxhash: the LMX checksums of the other checks still test XXH64")
    lib.XXH64.restype = ctypes.c_uint64
    lib.XXH64.argtypes = [ctypes.c_char_p, ctypes.c_size_t, ctypes.c_uint64]
    rnd = random.Random(5)
    msgs = [os.urandom(n) for n in list(range(70)) + [rnd.randrange(2049, 90000)
                                                      for _ in range(20)]]
    for m in msgs:
        assert lumx.xxh64(m) == lib.XXH64(m, len(m), 0), len(m)
        assert lumx.xxh64(m, 99) == lib.XXH64(m, len(m), 99), len(m)
    got = lumx._xxh64_many(msgs)
    pre = [os.urandom(32) for _ in msgs]
    got2 = lumx._xxh64_many(msgs, pre)
    for m, p, g, g2 in zip(msgs, pre, got, got2):
        assert g == lib.XXH64(m, len(m), 0) and g2 == lib.XXH64(p + m, len(m) + 32, 0), len(m)


# ---- damage: every flipped bit and every truncation is an error ------------------------


@check
def check_damage_is_detected():
    rnd = random.Random(13)
    for n in ("primes.lmx", "unknown.lmx"):
        good = open(w(n), "rb").read()
        with lumx.open(w(n)) as m:
            hdr, tile0, ioff = m._lmx.hdr_len, int(m._lmx.index[0]), m._lmx.index_off
        # every checksum field (header, a tile, index, end), every record's
        # tag, fields of the fixed header, and places at random
        positions = sorted(set([0, 9, 17, 30, 56, hdr - 4, tile0, tile0 + 20, tile0 + 36, ioff,
                                ioff + 9, len(good) - 52, len(good) - 40, len(good) - 12,
                                len(good) - 1] + [rnd.randrange(len(good)) for _ in range(20)]))
        for pos in positions:
            b = bytearray(good)
            b[pos] ^= 1 << rnd.randrange(8)
            with open(w("bad.lmx"), "wb") as f:
                f.write(b)
            c = run("convert", "--to", "npy", "bad.lmx", "bad.npy", ok=False)
            for how in ("file", "pipe"):
                try:
                    if how == "file":
                        lumx.load(w("bad.lmx"))
                    else:
                        pipe_open(w("bad.lmx"), lumx.load)
                except lumx.LumxError:
                    continue
                raise AssertionError("%s: a flipped bit at byte %d is not detected (%s; C "
                                     "exit %d)" % (n, pos, how, c.returncode))
            assert c.returncode == 1, (n, pos)
        for cut in sorted(set([0, 3, 20, 56, len(good) // 2, len(good) - 48, len(good) - 1]
                              + [rnd.randrange(len(good)) for _ in range(6)])):
            with open(w("cut.lmx"), "wb") as f:
                f.write(good[:cut])
            for how in ("file", "pipe"):
                try:
                    if how == "file":
                        lumx.load(w("cut.lmx"))
                    else:
                        pipe_open(w("cut.lmx"), lumx.load)
                except lumx.TruncatedError:
                    continue
                except lumx.LumxError as e:
                    # a cut inside the header is "not LMX" or a bad header too
                    assert cut < 64 or "LMX" in str(e) or "truncated" in str(e), str(e)
                    continue
                raise AssertionError("%s cut at %d is read (%s)" % (n, cut, how))


@check
def check_damaged_tile_is_reported_where_read():
    """The index gives random access: a damaged tile fails the reads that
    touch it, with its position, and no other."""
    good = bytearray(open(w("primes.lmx"), "rb").read())
    m = lumx.open(w("primes.lmx"))
    off = int(m._lmx.index[0])
    m.close()
    good[off + 45] ^= 4
    with open(w("bad0.lmx"), "wb") as f:
        f.write(good)
    full, _ = c_read(w("primes.lmx"))
    with lumx.open(w("bad0.lmx")) as m:
        assert same(m[36, 52], full[36, 52])
        try:
            m[0, 0]
        except lumx.CorruptError as e:
            assert "tile 0,0 (8 x 16) at byte %d: checksum mismatch" % off in str(e), str(e)
        else:
            raise AssertionError("the damaged tile was read")


# ---- the API -----------------------------------------------------------------------------


@check
def check_api():
    full, _ = c_read(w("raw64.lmx"))
    with lumx.open(w("raw64.lmx")) as m:
        assert m.shape == (37, 53) and full.shape == (37, 53) and m.dtype == np.float64
        assert np.asarray(m).shape == (37, 53) and same(np.asarray(m), full)
        assert m[3].shape == (53,) and m[:, 4].shape == (37,) and np.ndim(m[3, 4]) == 0
        assert m.tile_shape == (5, 7) and m.format == "lmx" and len(m) == 37
        assert "37 x 53 x 1" in m.info()
    assert m._own is None, "the file was not closed"
    a32 = lumx.load(w("raw64.lmx"), dtype=np.float32)
    assert a32.dtype == np.float32 and same(a32, full.astype(np.float32))
    # a file object, and '-' for standard input
    with open(w("primes.lmx"), "rb") as f:
        assert same(lumx.load(f), c_read(w("primes.lmx"))[0])
    p = subprocess.run([sys.executable, "-c", "import sys; sys.path.insert(0, %r); import lumx; "
                        "a = lumx.load('-'); print(a.shape, a.dtype)"
                        % os.path.join(SRCDIR, "python")], stdin=open(w("unknown.lmx"), "rb"),
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert p.stdout.decode().strip() == "(45, 17, 3) float32", (p.stdout, p.stderr)
    t = lumx.time_format(0.5 * 60 + 24 * 60 * 31, 0)
    assert t == "02-01T00:30", t


shutil.rmtree(WORK, ignore_errors=True)
print("python/lumx.py: %d ok, %d failed, %d skipped (zstd: %s)" % (
    results["ok"], results["fail"], results["skip"], lumx.zstd_backend()))
sys.exit(1 if results["fail"] else 0)
