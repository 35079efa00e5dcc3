# SPDX-License-Identifier: MIT
"""Read lumx matrices into numpy.

lumx writes annual daylight results as LMX files (formats/lmx.md in its
sources): one dense matrix of rows x columns x components, float32 or
float64, cut into checksummed, compressed tiles, with a header that says
what the axes mean (Klems bins, sky patches, sensors, pixels, time steps),
the units, the components and the commands that made it.  This module reads
them with numpy alone: no build step, nothing to compile.

    >>> import lumx
    >>> m = lumx.open("lux.lmx")          # reads the header and the index only
    >>> m.shape                           # (rows, cols) or (rows, cols, comps)
    (15, 8760)
    >>> m.cols.kind, str(m.cols.times[0]) # the time axis as datetime64
    ('time', '2001-01-01T00:30:00')
    >>> noon = m[:, 12]                   # reads only the tiles of column 12
    >>> a = lumx.load("lux.lmx")          # the whole matrix as an ndarray

The array of a matrix with one component has shape (rows, cols); with K > 1
components (rows, cols, K) -- the shape `lumx convert M.lmx M.npy` writes.
Two index arrays select rows x columns (np.ix_), not pairs.

What is checked, as lumx's C reader checks it (formats/lmx.md section 8):
every record's XXH64 checksum (computed here, vectorised over tiles with
numpy), tags, reserved fields, tile positions and sizes against the grid and
the index, the end record; any mismatch raises CorruptError (a
TruncatedError for a short file) naming the file, the record and its byte.
A file on disk is read through its index (only the tiles a selection
touches); a pipe or any non-seekable file object is read front to back.

zstd-compressed tiles are decompressed by the first of: Python's own
compression.zstd (3.14 and later), the system's libzstd through ctypes
(the library lumx itself links, so it is there wherever lumx runs), the
zstandard package if it is installed, and a decoder in pure Python
(RFC 8878; correct but slow, about 10 MB/s).  LUMX_PY_ZSTD=python (or
libzstd) in the environment forces one.

Radiance matrices (ascii, float, double, with the header lines lumx reads,
formats/radiance.md section 1) and .npy files open too, so that lumx.load
takes what `lumx convert` takes, pictures excepted.  python/README.md is
the manual.
"""

import ctypes
import ctypes.util
import io
import math
import os
import re
import struct
import sys

import numpy as np

__all__ = [
    "open", "load", "Matrix", "Axis", "LumxError", "CorruptError", "TruncatedError",
    "UnsupportedError", "xxh64", "zstd_decompress", "zstd_backend",
]

__version__ = "0.1.0"


class LumxError(ValueError):
    """A file lumx cannot read: its message names the file and the place."""


class CorruptError(LumxError):
    """A checksum, tag, size or position that is not what the format says."""


class TruncatedError(CorruptError):
    """The input ends before the format says it does."""


class UnsupportedError(LumxError):
    """A valid file of a kind this module does not read (a picture, a
    big-endian .npy, a newer LMX major version...)."""


# ---- XXH64 (the xxHash specification, seed 0 unless given) -------------------------

_M64 = (1 << 64) - 1
_P1 = 0x9E3779B185EBCA87
_P2 = 0xC2B2AE3D27D4EB4F
_P3 = 0x165667B19E3779F9
_P4 = 0x85EBCA77C2B2AE63
_P5 = 0x27D4EB2F165667C5


def _rotl(x, r):
    return ((x << r) | (x >> (64 - r))) & _M64


def _round(acc, lane):
    return (_rotl((acc + lane * _P2) & _M64, 31) * _P1) & _M64


def _merge(h, v):
    return (((h ^ _round(0, v)) * _P1) + _P4) & _M64


def _xxh64_finish(h, tail, total):
    """The steps after the 32-byte stripes: length, tail, avalanche."""
    h = (h + total) & _M64
    n = len(tail)
    p = 0
    while p + 8 <= n:
        k = struct.unpack_from("<Q", tail, p)[0]
        h = ((_rotl(h ^ _round(0, k), 27) * _P1) + _P4) & _M64
        p += 8
    if p + 4 <= n:
        k = struct.unpack_from("<I", tail, p)[0]
        h = ((_rotl(h ^ ((k * _P1) & _M64), 23) * _P2) + _P3) & _M64
        p += 4
    while p < n:
        h = (_rotl(h ^ ((tail[p] * _P5) & _M64), 11) * _P1) & _M64
        p += 1
    h ^= h >> 33
    h = (h * _P2) & _M64
    h ^= h >> 29
    h = (h * _P3) & _M64
    h ^= h >> 32
    return h


def _xxh64_lanes(v, total, seed):
    if total >= 32:
        h = (_rotl(v[0], 1) + _rotl(v[1], 7) + _rotl(v[2], 12) + _rotl(v[3], 18)) & _M64
        for x in v:
            h = _merge(h, x)
        return h
    return (seed + _P5) & _M64


def _xxh64_small(data, seed=0):
    """XXH64 with Python integers: for short inputs and for a few long ones."""
    data = memoryview(data).cast("B")
    n = len(data)
    M, p1, p2 = _M64, _P1, _P2
    v0, v1, v2, v3 = (seed + p1 + p2) & M, (seed + p2) & M, seed & M, (seed - p1) & M
    nstripes = n // 32
    for a, b, c, d in struct.iter_unpack("<4Q", data[:32 * nstripes]):
        v0 = (v0 + a * p2) & M
        v0 = (((v0 << 31) | (v0 >> 33)) * p1) & M
        v1 = (v1 + b * p2) & M
        v1 = (((v1 << 31) | (v1 >> 33)) * p1) & M
        v2 = (v2 + c * p2) & M
        v2 = (((v2 << 31) | (v2 >> 33)) * p1) & M
        v3 = (v3 + d * p2) & M
        v3 = (((v3 << 31) | (v3 >> 33)) * p1) & M
    return _xxh64_finish(_xxh64_lanes([v0, v1, v2, v3], n, seed), bytes(data[32 * nstripes:]), n)


# Messages are hashed with Python integers when few; with numpy, many at
# once, when there are more than _FEW of at least _SMALL bytes (the 4 lanes
# of every message advance together, one 32-byte stripe per step).  The
# stripes of one message are a chain no vectorisation can shorten, so a
# batch costs about as much as its longest message: hashing the tiles of a
# read together is what makes it fast.
_SMALL = 2048
_FEW = 4
# bytes of stripe data per numpy batch
_BATCH = 256 << 20


def _xxh64_batch(msgs, out, idx, pre):
    """Hash pre[i] + msgs[i] for i in idx (pre[i] 32 bytes or none; at least
    32 bytes in all; sorted by length descending) into out[i], in groups of
    bounded memory."""
    u64 = np.uint64
    p1, p2 = u64(_P1), u64(_P2)
    s31, s33 = u64(31), u64(33)
    start = 0
    while start < len(idx):
        maxlen = (len(msgs[idx[start]]) + (32 if pre else 0)) // 32 * 32
        count = max(1, min(len(idx) - start, _BATCH // max(maxlen, 1)))
        group = idx[start:start + count]
        start += count
        p = 1 if pre else 0  # stripes of the prefix
        nst = np.array([len(msgs[i]) // 32 + p for i in group], dtype=np.int64)
        B, S = len(group), int(nst[0])
        # stripe-major, so that each step reads one contiguous block
        data = np.zeros((S, B, 4), dtype=np.uint64)
        for row, i in enumerate(group):
            k = int(nst[row]) - p
            if p:
                data[0, row, :] = np.frombuffer(pre[i], dtype="<u8", count=4)
            data[p:p + k, row, :] = np.frombuffer(msgs[i], dtype="<u8", count=4 * k).reshape(k, 4)
        acc = np.empty((B, 4), dtype=np.uint64)
        acc[:, 0] = (_P1 + _P2) & _M64
        acc[:, 1] = _P2
        acc[:, 2] = 0
        acc[:, 3] = (-_P1) & _M64
        t = np.empty_like(acc)
        # stripe s runs for the messages with more than s stripes: a
        # prefix of the group, since it is sorted by length
        ends = np.searchsorted(-nst, -np.arange(S), side="left")
        with np.errstate(over="ignore"):
            np.multiply(data, p2, out=data)
            for s in range(S):
                active = int(ends[s])
                a = acc[:active]
                tt = t[:active]
                np.add(a, data[s, :active], out=a)
                np.left_shift(a, s31, out=tt)
                np.right_shift(a, s33, out=a)
                np.bitwise_or(a, tt, out=a)
                np.multiply(a, p1, out=a)
        for row, i in enumerate(group):
            m = msgs[i]
            k = (int(nst[row]) - p) * 32
            v = [int(x) for x in acc[row]]
            total = len(m) + 32 * p
            out[i] = _xxh64_finish(_xxh64_lanes(v, total, 0), bytes(m[k:]), total)


def _xxh64_many(msgs, pre=None):
    """XXH64 (seed 0) of each bytes-like object in msgs, or of pre[i] +
    msgs[i] when pre (32-byte prefixes: LMX tile headers) is given."""
    msgs = [memoryview(m).cast("B") for m in msgs]
    out = [0] * len(msgs)
    big = [i for i, m in enumerate(msgs) if len(m) > _SMALL]
    if len(big) <= _FEW:
        big = []
    for i, m in enumerate(msgs):
        if not big or len(m) <= _SMALL:
            out[i] = _xxh64_small(bytes(pre[i]) + bytes(m) if pre else m)
    big.sort(key=lambda i: -len(msgs[i]))
    if big:
        _xxh64_batch(msgs, out, big, pre)
    return out


def xxh64(data, seed=0):
    """The 64-bit xxHash of a bytes-like object (an int)."""
    return _xxh64_small(data, seed)


# ---- zstd ---------------------------------------------------------------------------


class ZstdError(CorruptError):
    """A zstd frame that does not decode (RFC 8878)."""


def _zstd_libzstd():
    """libzstd through ctypes, or None."""
    names = [ctypes.util.find_library("zstd"), "libzstd.so.1", "libzstd.1.dylib", "libzstd.dll"]
    for name in names:
        if not name:
            continue
        try:
            lib = ctypes.CDLL(name)
            fn = lib.ZSTD_decompress
        except (OSError, AttributeError):
            continue
        fn.restype = ctypes.c_size_t
        fn.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p, ctypes.c_size_t]
        lib.ZSTD_isError.restype = ctypes.c_uint
        lib.ZSTD_isError.argtypes = [ctypes.c_size_t]
        lib.ZSTD_getErrorName.restype = ctypes.c_char_p
        lib.ZSTD_getErrorName.argtypes = [ctypes.c_size_t]

        def decompress(src, size, lib=lib, fn=fn):
            src = bytes(src)
            out = bytearray(size)
            buf = (ctypes.c_char * size).from_buffer(out) if size else None
            n = fn(buf, size, src, len(src))
            if lib.ZSTD_isError(n):
                raise ZstdError("zstd: %s" % lib.ZSTD_getErrorName(n).decode())
            if n != size:
                raise ZstdError("zstd: %d bytes decoded, %d expected" % (n, size))
            return out

        return decompress
    return None


def _zstd_stdlib():
    try:
        from compression import zstd  # Python 3.14
    except ImportError:
        return None

    def decompress(src, size):
        try:
            out = zstd.decompress(bytes(src))
        except zstd.ZstdError as e:
            raise ZstdError("zstd: %s" % e)
        if len(out) != size:
            raise ZstdError("zstd: %d bytes decoded, %d expected" % (len(out), size))
        return out

    return decompress


def _zstd_zstandard():
    try:
        import zstandard
    except ImportError:
        return None
    d = zstandard.ZstdDecompressor()

    def decompress(src, size):
        try:
            out = d.decompress(bytes(src), max_output_size=size)
        except zstandard.ZstdError as e:
            raise ZstdError("zstd: %s" % e)
        if len(out) != size:
            raise ZstdError("zstd: %d bytes decoded, %d expected" % (len(out), size))
        return out

    return decompress


# -- the decoder in pure Python (RFC 8878) --

_LL_BASE = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 18, 20, 22, 24, 28, 32,
            40, 48, 64, 128, 256, 512, 1024, 2048, 4096, 8192, 16384, 32768, 65536]
_LL_BITS = [0] * 16 + [1, 1, 1, 1, 2, 2, 3, 3, 4, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16]
_ML_BASE = [k + 3 for k in range(32)] + [35, 37, 39, 41, 43, 47, 51, 59, 67, 83, 99, 131, 259,
                                          515, 1027, 2051, 4099, 8195, 16387, 32771, 65539]
_ML_BITS = [0] * 32 + [1, 1, 1, 1, 2, 2, 3, 3, 4, 4, 5, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16]
_LL_DEFAULT = [4, 3, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 1, 1, 1, 2, 2, 2, 2, 2, 2, 2, 2, 2, 3, 2,
               1, 1, 1, 1, 1, -1, -1, -1, -1]
_ML_DEFAULT = [1, 4, 3, 2, 2, 2, 2, 2, 2, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1,
               1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, -1, -1, -1, -1, -1, -1,
               -1]
_OF_DEFAULT = [1, 1, 1, 1, 1, 1, 2, 2, 2, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, -1, -1,
               -1, -1, -1]
_BLOCK_MAX = 128 << 10


class _BackBits:
    """A bitstream read from its end (RFC 8878 4.1: the highest bit of the
    last byte marks where the data start).  `over` counts the bits read past
    the beginning (as zeros)."""

    __slots__ = ("data", "start", "pos", "acc", "n", "over")

    def __init__(self, data, start, end):
        if end <= start or data[end - 1] == 0:
            raise ZstdError("zstd: a bitstream ends in a zero byte")
        last = data[end - 1]
        hb = last.bit_length() - 1
        self.data = data
        self.start = start
        self.pos = end - 1
        self.acc = last & ((1 << hb) - 1)
        self.n = hb
        self.over = 0

    def refill(self):
        m = min(7, self.pos - self.start)
        if m:
            self.acc = (self.acc << (8 * m)) | int.from_bytes(
                self.data[self.pos - m:self.pos], "little")
            self.n += 8 * m
            self.pos -= m

    def read(self, k):
        if k == 0:
            return 0
        if self.n < k:
            self.refill()
            if self.n < k:
                self.over += k - self.n
                self.acc <<= k - self.n
                self.n = k
        self.n -= k
        v = self.acc >> self.n
        self.acc &= (1 << self.n) - 1
        return v

    def left(self):
        return self.n + 8 * (self.pos - self.start)


def _fse_read_dist(data, p, end, max_al, max_sym):
    """An FSE table description (RFC 8878 4.1.1) at data[p:end]: returns
    (probabilities, accuracy log, bytes used)."""
    bitpos = 0

    def bits(k):
        nonlocal bitpos
        b = p + (bitpos >> 3)
        v = int.from_bytes(data[b:min(b + 4, end)], "little") >> (bitpos & 7)
        bitpos += k
        return v & ((1 << k) - 1)

    if p >= end:
        raise ZstdError("zstd: missing FSE table description")
    al = bits(4) + 5
    if al > max_al:
        raise ZstdError("zstd: FSE accuracy log %d > %d" % (al, max_al))
    remaining = (1 << al) + 1
    probs = []
    while remaining > 1:
        if len(probs) > max_sym:
            raise ZstdError("zstd: FSE table with too many symbols")
        t = remaining.bit_length() - 1
        large_range = remaining - (1 << t) + 1
        large_start = (1 << t) - large_range
        v = bits(t)
        if v >= large_start and bits(1):
            v += large_range
        prob = v - 1
        probs.append(prob)
        remaining -= -prob if prob < 0 else prob
        if prob == 0:
            while True:
                r = bits(2)
                probs.extend([0] * r)
                if r != 3:
                    break
    used = (bitpos + 7) >> 3
    if remaining != 1 or len(probs) > max_sym + 1 or p + used > end:
        raise ZstdError("zstd: corrupt FSE table description")
    return probs, al, used


def _fse_table(probs, al):
    """Decoding table (symbol, bits, baseline lists) of a distribution."""
    size = 1 << al
    sym = [0] * size
    high = size - 1
    for s, pr in enumerate(probs):
        if pr == -1:
            sym[high] = s
            high -= 1
    pos = 0
    step = (size >> 1) + (size >> 3) + 3
    mask = size - 1
    for s, pr in enumerate(probs):
        for _ in range(pr if pr > 0 else 0):
            sym[pos] = s
            pos = (pos + step) & mask
            while pos > high:
                pos = (pos + step) & mask
    if pos != 0:
        raise ZstdError("zstd: FSE distribution does not fill its table")
    nxt = [pr if pr > 0 else 1 for pr in probs]
    nb = [0] * size
    base = [0] * size
    for u in range(size):
        s = sym[u]
        x = nxt[s]
        nxt[s] += 1
        b = al - (x.bit_length() - 1)
        nb[u] = b
        base[u] = (x << b) - size
    return sym, nb, base, al


_PREDEF = {}


def _predefined(kind):
    if kind not in _PREDEF:
        dist, al = {"ll": (_LL_DEFAULT, 6), "ml": (_ML_DEFAULT, 6), "of": (_OF_DEFAULT, 5)}[kind]
        _PREDEF[kind] = _fse_table(dist, al)
    return _PREDEF[kind]


def _huffman_table(data, p, end):
    """Huffman tree description (RFC 8878 4.2.1) at data[p:]: returns
    ((symbols, bits) lists indexed by max_bits peeked bits, max_bits), bytes used."""
    if p >= end:
        raise ZstdError("zstd: missing Huffman tree description")
    hb = data[p]
    if hb < 128:
        if p + 1 + hb > end or hb == 0:
            raise ZstdError("zstd: Huffman weights run past the literals section")
        probs, al, used = _fse_read_dist(data, p + 1, p + 1 + hb, 6, 15)
        sym, nb, base, al = _fse_table(probs, al)
        br = _BackBits(data, p + 1 + used, p + 1 + hb)
        s1 = br.read(al)
        s2 = br.read(al)
        weights = []
        while True:
            if len(weights) > 253:
                raise ZstdError("zstd: too many Huffman weights")
            weights.append(sym[s1])
            s1 = base[s1] + br.read(nb[s1])
            if br.over:
                weights.append(sym[s2])
                break
            weights.append(sym[s2])
            s2 = base[s2] + br.read(nb[s2])
            if br.over:
                weights.append(sym[s1])
                break
        size = 1 + hb
    else:
        nw = hb - 127
        size = 1 + (nw + 1) // 2
        if p + size > end:
            raise ZstdError("zstd: Huffman weights run past the literals section")
        weights = []
        for k in range(nw):
            byte = data[p + 1 + k // 2]
            weights.append(byte >> 4 if k % 2 == 0 else byte & 15)
    total = 0
    for w in weights:
        if w > 11:
            raise ZstdError("zstd: Huffman weight %d > 11" % w)
        if w:
            total += 1 << (w - 1)
    if total == 0:
        raise ZstdError("zstd: Huffman weights all zero")
    maxbits = total.bit_length()
    if maxbits > 11:
        raise ZstdError("zstd: Huffman code longer than 11 bits")
    rest = (1 << maxbits) - total
    if rest & (rest - 1):
        raise ZstdError("zstd: Huffman weights do not complete to a power of 2")
    weights.append(rest.bit_length())
    if len(weights) > 256:
        raise ZstdError("zstd: Huffman weights for more than 256 symbols")
    if weights.count(1) < 2 or weights.count(1) % 2:
        raise ZstdError("zstd: corrupt Huffman weights")
    tsym = [0] * (1 << maxbits)
    tnb = [0] * (1 << maxbits)
    pos = 0
    for w in range(1, maxbits + 1):
        n = 1 << (w - 1)
        b = maxbits + 1 - w
        for s, ws in enumerate(weights):
            if ws == w:
                tsym[pos:pos + n] = [s] * n
                tnb[pos:pos + n] = [b] * n
                pos += n
    return (tsym, tnb, maxbits), size


def _huffman_stream(data, start, end, count, table, out):
    """Decode count literals of one Huffman stream data[start:end] into out."""
    tsym, tnb, maxbits = table
    br = _BackBits(data, start, end)
    acc, n, pos = br.acc, br.n, br.pos
    mask = (1 << maxbits) - 1
    app = out.append
    for _ in range(count):
        if n < maxbits and pos > start:
            m = min(7, pos - start)
            acc = ((acc & ((1 << n) - 1)) << (8 * m)) | int.from_bytes(data[pos - m:pos], "little")
            n += 8 * m
            pos -= m
        idx = (acc >> (n - maxbits)) & mask if n >= maxbits else (acc << (maxbits - n)) & mask
        b = tnb[idx]
        if b > n:
            raise ZstdError("zstd: Huffman stream runs past its start")
        n -= b
        app(tsym[idx])
    if n or pos != start:
        raise ZstdError("zstd: Huffman stream not consumed exactly")


def _literals(data, p, end, st):
    """The literals section of a block: (literals, bytes used)."""
    h0 = data[p]
    ltype = h0 & 3
    sf = (h0 >> 2) & 3
    if ltype < 2:
        if sf in (0, 2):
            regen, hl = h0 >> 3, 1
        elif sf == 1:
            regen, hl = (h0 >> 4) + (data[p + 1] << 4), 2
        else:
            regen, hl = (h0 >> 4) + (data[p + 1] << 4) + (data[p + 2] << 12), 3
        if p + hl > end:
            raise ZstdError("zstd: literals header runs past the block")
        if ltype == 0:
            if p + hl + regen > end:
                raise ZstdError("zstd: raw literals run past the block")
            return bytes(data[p + hl:p + hl + regen]), hl + regen
        if p + hl >= end:
            raise ZstdError("zstd: RLE literals run past the block")
        return bytes([data[p + hl]]) * regen, hl + 1
    hl = {0: 3, 1: 3, 2: 4, 3: 5}[sf]
    if p + hl > end:
        raise ZstdError("zstd: literals header runs past the block")
    v = int.from_bytes(data[p:p + hl], "little") >> 4
    nbits = {3: 10, 4: 14, 5: 18}[hl]
    regen = v & ((1 << nbits) - 1)
    csize = v >> nbits
    streams = 1 if sf == 0 else 4
    q = p + hl
    if q + csize > end:
        raise ZstdError("zstd: compressed literals run past the block")
    lend = q + csize
    if ltype == 2:
        st["huf"], used = _huffman_table(data, q, lend)
        q += used
    elif st.get("huf") is None:
        raise ZstdError("zstd: treeless literals without a previous Huffman table")
    out = bytearray()
    if streams == 1:
        _huffman_stream(data, q, lend, regen, st["huf"], out)
    else:
        if q + 6 > lend:
            raise ZstdError("zstd: literals jump table runs past the section")
        s1, s2, s3 = struct.unpack_from("<3H", data, q)
        q += 6
        s4 = lend - q - s1 - s2 - s3
        each = (regen + 3) // 4
        last = regen - 3 * each
        if s4 < 1 or last < 0:
            raise ZstdError("zstd: corrupt literals jump table")
        for size, count in ((s1, each), (s2, each), (s3, each), (s4, last)):
            _huffman_stream(data, q, q + size, count, st["huf"], out)
            q += size
    return bytes(out), lend - p


def _seq_table(data, q, end, mode, kind, max_al, max_sym, st):
    if mode == 0:
        t = _predefined(kind)
    elif mode == 1:
        if q >= end:
            raise ZstdError("zstd: sequences header runs past the block")
        s = data[q]
        if s > max_sym:
            raise ZstdError("zstd: RLE symbol %d out of range" % s)
        q += 1
        t = ([s], [0], [0], 0)
    elif mode == 2:
        probs, al, used = _fse_read_dist(data, q, end, max_al, max_sym)
        q += used
        t = _fse_table(probs, al)
    else:
        t = st.get(kind)
        if t is None:
            raise ZstdError("zstd: repeat mode without a previous table")
    st[kind] = t
    return t, q


def _block(data, p, end, out, st):
    """Decode one compressed block data[p:end], appending to out (bytearray)."""
    lits, used = _literals(data, p, end, st)
    q = p + used
    if q >= end:
        raise ZstdError("zstd: no sequences section")
    b0 = data[q]
    if b0 < 128:
        nseq, q = b0, q + 1
    elif b0 < 255:
        if q + 2 > end:
            raise ZstdError("zstd: sequences header runs past the block")
        nseq, q = ((b0 - 128) << 8) + data[q + 1], q + 2
    else:
        if q + 3 > end:
            raise ZstdError("zstd: sequences header runs past the block")
        nseq, q = data[q + 1] + (data[q + 2] << 8) + 0x7F00, q + 3
    if nseq == 0:
        if q != end:
            raise ZstdError("zstd: bytes after an empty sequences section")
        out += lits
        return len(lits)
    if q >= end:
        raise ZstdError("zstd: sequences header runs past the block")
    modes = data[q]
    q += 1
    if modes & 3:
        raise ZstdError("zstd: reserved bits set in the sequences header")
    llt, q = _seq_table(data, q, end, modes >> 6, "ll", 9, 35, st)
    oft, q = _seq_table(data, q, end, (modes >> 4) & 3, "of", 8, 31, st)
    mlt, q = _seq_table(data, q, end, (modes >> 2) & 3, "ml", 9, 52, st)
    br = _BackBits(data, q, end)
    ll_sym, ll_nb, ll_base, ll_al = llt
    of_sym, of_nb, of_base, of_al = oft
    ml_sym, ml_nb, ml_base, ml_al = mlt
    sll = br.read(ll_al)
    sof = br.read(of_al)
    sml = br.read(ml_al)
    rep = st["rep"]
    lp = 0
    start = len(out)
    read = br.read
    for k in range(nseq):
        ofc = of_sym[sof]
        mlc = ml_sym[sml]
        llc = ll_sym[sll]
        ofv = (1 << ofc) + read(ofc)
        ml = _ML_BASE[mlc] + read(_ML_BITS[mlc])
        ll = _LL_BASE[llc] + read(_LL_BITS[llc])
        if k + 1 < nseq:
            sll = ll_base[sll] + read(ll_nb[sll])
            sml = ml_base[sml] + read(ml_nb[sml])
            sof = of_base[sof] + read(of_nb[sof])
        if ofv > 3:
            off = ofv - 3
            rep = [off, rep[0], rep[1]]
        else:
            i = ofv - 1 + (ll == 0)
            if i == 0:
                off = rep[0]
            elif i == 3:
                off = rep[0] - 1
                if off == 0:
                    raise ZstdError("zstd: repeat offset 0")
                rep = [off, rep[0], rep[1]]
            else:
                off = rep[i]
                rep = [off, rep[0], rep[2] if i == 1 else rep[1]]
        if lp + ll > len(lits):
            raise ZstdError("zstd: a sequence takes more literals than there are")
        out += lits[lp:lp + ll]
        lp += ll
        if off > len(out):
            raise ZstdError("zstd: match offset %d before the start of the frame" % off)
        if off >= ml:
            s = len(out) - off
            out += out[s:s + ml]
        else:
            pat = out[len(out) - off:]
            out += (pat * (ml // off + 1))[:ml]
    if br.over or br.left():
        raise ZstdError("zstd: sequences bitstream not consumed exactly")
    out += lits[lp:]
    st["rep"] = rep
    return len(out) - start


def _zstd_python(src, size):
    """Decompress one zstd frame (RFC 8878 3.1.1) that must decode to size bytes."""
    try:
        return _zstd_frame(bytes(src), size)
    except (IndexError, struct.error):
        # a field read past the end of a damaged frame
        raise ZstdError("zstd: the frame ends inside a field")


def _zstd_frame(data, size):
    n = len(data)
    if n < 6 or data[:4] != b"\x28\xb5\x2f\xfd":
        raise ZstdError("zstd: not a zstd frame")
    fhd = data[4]
    fcs_flag, single, checksum, did_flag = fhd >> 6, (fhd >> 5) & 1, (fhd >> 2) & 1, fhd & 3
    if fhd & 8:
        raise ZstdError("zstd: reserved bit set in the frame header")
    p = 5
    window = None
    if not single:
        wd = data[p]
        p += 1
        wlog = 10 + (wd >> 3)
        window = (1 << wlog) + ((1 << wlog) >> 3) * (wd & 7)
    did_len = (0, 1, 2, 4)[did_flag]
    if p + did_len > n:
        raise ZstdError("zstd: truncated frame header")
    if did_len and int.from_bytes(data[p:p + did_len], "little"):
        raise UnsupportedError("zstd: the frame needs a dictionary")
    p += did_len
    fcs_len = (1 if single else 0, 2, 4, 8)[fcs_flag]
    if p + fcs_len > n:
        raise ZstdError("zstd: truncated frame header")
    fcs = int.from_bytes(data[p:p + fcs_len], "little") if fcs_len else None
    if fcs_len == 2:
        fcs += 256
    p += fcs_len
    if fcs != size:
        raise ZstdError("zstd: the frame holds %s bytes, %d expected" % (fcs, size))
    if window is None:
        window = fcs
    bmax = min(window, _BLOCK_MAX)
    out = bytearray()
    st = {"rep": [1, 4, 8]}
    while True:
        if p + 3 > n:
            raise ZstdError("zstd: truncated block header")
        bh = int.from_bytes(data[p:p + 3], "little")
        p += 3
        last, btype, bsize = bh & 1, (bh >> 1) & 3, bh >> 3
        if btype == 3:
            raise ZstdError("zstd: reserved block type")
        if btype == 1:
            if p + 1 > n or bsize > bmax:
                raise ZstdError("zstd: bad RLE block")
            out += data[p:p + 1] * bsize
            p += 1
        else:
            if p + bsize > n or bsize > bmax:
                raise ZstdError("zstd: block of %d bytes runs past the frame or its maximum"
                                % bsize)
            if btype == 0:
                out += data[p:p + bsize]
            elif _block(data, p, p + bsize, out, st) > bmax:
                raise ZstdError("zstd: a block decodes to more than its maximum")
            p += bsize
        if len(out) > size:
            raise ZstdError("zstd: the frame decodes to more than %d bytes" % size)
        if last:
            break
    if checksum:
        if p + 4 > n:
            raise ZstdError("zstd: truncated content checksum")
        if struct.unpack_from("<I", data, p)[0] != xxh64(out) & 0xFFFFFFFF:
            raise ZstdError("zstd: content checksum mismatch")
        p += 4
    if p != n:
        raise ZstdError("zstd: %d bytes after the frame" % (n - p))
    if len(out) != size:
        raise ZstdError("zstd: %d bytes decoded, %d expected" % (len(out), size))
    return out


_ZSTD = None
_ZSTD_NAME = None


def zstd_backend():
    """The zstd decoder in use: 'compression.zstd', 'libzstd', 'zstandard' or
    'python'.  $LUMX_PY_ZSTD ('python', 'libzstd', 'zstandard',
    'compression.zstd') forces one (an error when it is not available)."""
    global _ZSTD, _ZSTD_NAME
    if _ZSTD is None:
        want = os.environ.get("LUMX_PY_ZSTD", "")
        cands = [("compression.zstd", _zstd_stdlib), ("libzstd", _zstd_libzstd),
                 ("zstandard", _zstd_zstandard), ("python", lambda: _zstd_python)]
        for name, make in cands:
            if want and want != name:
                continue
            fn = make()
            if fn is not None:
                _ZSTD, _ZSTD_NAME = fn, name
                break
        if _ZSTD is None:
            raise UnsupportedError("LUMX_PY_ZSTD=%s: that zstd decoder is not available" % want)
    return _ZSTD_NAME


def zstd_decompress(frame, size):
    """Decompress one zstd frame that decodes to exactly `size` bytes (as LMX
    tiles do) with the backend of zstd_backend()."""
    zstd_backend()
    return _ZSTD(frame, size)


# ---- calendar (local standard time, formats/lmx.md section 4.1) -------------------

_MDAYS = (31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31)


def _is_leap(year):
    return year > 0 and ((year % 4 == 0 and year % 100 != 0) or year % 400 == 0)


def _days_in(year, month):
    return _MDAYS[month - 1] + (month == 2 and _is_leap(year))


def _time_of(year, month, day, hours):
    d = sum(_days_in(year, m) for m in range(1, month))
    return ((d + day - 1) * 24.0 + hours) * 60.0


_TIME_RE = re.compile(r"\s*(\d{1,9})-(\d{1,9})[T ](\d{1,9}):(\d{1,9})(?::(\d+(?:\.\d*)?))?\s*$")


def _time_parse(s, year):
    """'MM-DDTHH:MM[:SS]' to minutes from Jan 1 00:00, as lumx_time_parse."""
    m = _TIME_RE.match(s)
    if not m:
        raise ValueError("bad time %r: expected MM-DDTHH:MM" % s)
    mo, dd, hh, mi = (int(x) for x in m.group(1, 2, 3, 4))
    ss = float(m.group(5)) if m.group(5) else 0.0
    if (mo < 1 or mo > 12 or dd < 1 or dd > _days_in(year if year else 2000, mo) or hh > 24 or
            mi > 59 or not 0 <= ss < 60 or (hh == 24 and (mi or ss))):
        raise ValueError("bad time %r: out of range" % s)
    if mo == 2 and dd == 29 and year and not _is_leap(year):
        raise ValueError("bad time %r: Feb 29 in %d" % (s, year))
    return _time_of(year, mo, dd, hh + mi / 60.0 + ss / 3600.0)


def time_format(minutes, year=0):
    """Minutes from Jan 1 00:00 as lumx writes them: 'MM-DDTHH:MM' (':SS'
    when not whole minutes)."""
    if not abs(minutes) <= 1e9:
        return "%.17g min" % minutes
    us = int(round(minutes * 60e6))
    usday = 86400000000
    dayn = us // usday
    rem = us - dayn * usday
    hh, mm, sus = rem // 3600000000, rem // 60000000 % 60, rem % 60000000
    ndays = 366 if _is_leap(year) else 365
    if dayn == ndays and rem == 0:
        mo, dd, hh = 12, 31, 24
    else:
        d, mo = dayn, 1
        while mo < 12 and d >= _days_in(year, mo):
            d -= _days_in(year, mo)
            mo += 1
        dd = d + 1
    if sus % 1000000:
        return "%02d-%02dT%02d:%02d:%09.6f" % (mo, dd, hh, mm, sus / 1e6)
    if sus:
        return "%02d-%02dT%02d:%02d:%02d" % (mo, dd, hh, mm, sus // 1000000)
    return "%02d-%02dT%02d:%02d" % (mo, dd, hh, mm)


# ---- axes and metadata (formats/lmx.md section 4) --------------------------------

_KLEMS = {"full": 145, "half": 77, "quarter": 41}
_UNITS = ("unknown", "radiance", "irradiance", "illuminance", "luminance", "coefficient")
_COMPS = ("unknown", "rgb", "y", "xyz", "spectral")
_NUM_RE = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?$")
MAX_DIM = 1 << 40
MAX_NCOMP = 1024


def _numbers(s, what):
    out = []
    for tok in s.split():
        if not _NUM_RE.match(tok):
            raise LumxError("%s: bad number %r" % (what, tok[:40]))
        out.append(float(tok))
    return np.array(out, dtype=np.float64)


class Axis:
    """What the rows or the columns of a matrix are (formats/lmx.md 4.1).

    Attributes, for every kind:
      kind        'index', 'klems', 'sky', 'sensor', 'sun', 'pixel' or 'time'
      descriptor  the descriptor as stored ('klems basis=full normal=0,1,0 up=0,0,1')
      size        the number of entries it describes, or None ('index', a
                  'sensor' axis without points)
    klems:  basis ('full', 'half', 'quarter' or None for a custom count),
            nbins, normal and up (3-tuples, or None)
    sky:    mf (1 = Tregenza), ground ('first', 'last' or 'none')
    sensor: points (an n x 6 array: x y z dx dy dz, or None)
    sun:    n, suns (an n x 3 array: unit directions towards the sun, x east,
            y north, z up), mf (when they are MF:mf patch centres, else None)
    pixel:  width, height, view (Radiance view options, or None)
    time:   n (steps of the full series), year (0 = a typical year), start and
            step (minutes) or the explicit list, select (the (first, count)
            ranges present, or None), site (tz, lat, lon, elev) or None,
            minutes (float64 array: minutes from Jan 1 00:00 local standard
            time, each the middle of its step), times (datetime64[s] array,
            in `year`, or in 2001 -- a year without Feb 29 -- for a typical
            year), full_index (int64 array into the full series)
    labels() gives the names lumx writes as CSV column titles.
    """

    def __init__(self, desc="index"):
        self.descriptor = desc
        self.kind = "index"
        self.basis = self.nbins = self.normal = self.up = None
        self.mf = self.ground = None
        self.points = self.suns = None
        self.width = self.height = self.view = None
        self.n = self.year = self.start = self.step = self.select = self.site = None
        self._times = None
        self._dim = None  # the matrix dimension it describes (for labels)

    # -- parsing, as lumx's parse_axis --
    @classmethod
    def _parse(cls, name, desc):
        a = cls(desc)
        toks = desc.split(" ")
        kind = toks[0]
        kv = {}
        for t in toks[1:]:
            if "=" in t:
                k, v = t.split("=", 1)
                kv.setdefault(k, v)

        def bad(why):
            return LumxError('metadata: %s="%s": %s' % (name, desc, why))

        a.kind = kind
        if kind == "index":
            pass
        elif kind == "klems":
            b = kv.get("basis")
            if b is None:
                raise bad("klems without basis=")
            if b in _KLEMS:
                a.basis, a.nbins = b, _KLEMS[b]
            elif b.isdigit() and int(b) > 0:
                a.nbins = int(b)
            else:
                raise bad("basis is not full, half, quarter or a count")
            if ("normal" in kv) != ("up" in kv):
                raise bad("normal= and up= go together")
            if "normal" in kv:
                try:
                    a.normal = tuple(float(x) for x in kv["normal"].split(","))
                    a.up = tuple(float(x) for x in kv["up"].split(","))
                except ValueError:
                    raise bad("normal/up are not x,y,z")
                if len(a.normal) != 3 or len(a.up) != 3:
                    raise bad("normal/up are not x,y,z")
        elif kind == "sky":
            mf = kv.get("mf", "")
            if not mf.strip().isdigit() or not 1 <= int(mf) <= 100:
                raise bad("sky needs mf=1..100")
            a.mf = int(mf)
            a.ground = kv.get("ground", "first")
            if a.ground not in ("first", "last", "none"):
                raise bad("ground= is first, last or none")
        elif kind == "sensor":
            pass
        elif kind == "sun":
            n = kv.get("n", "")
            if not n.strip().isdigit() or int(n) > MAX_DIM:
                raise bad("sun needs n=")
            a.n = int(n)
            if "mf" in kv:
                if not kv["mf"].strip().isdigit() or not 1 <= int(kv["mf"]) <= 100:
                    raise bad("sun mf= is 1..100")
                a.mf = int(kv["mf"])
        elif kind == "pixel":
            try:
                a.width, a.height = int(kv["width"]), int(kv["height"])
            except (KeyError, ValueError):
                raise bad("pixel needs width= and height= (1..2^20)")
            if not (0 < a.width <= 1 << 20 and 0 < a.height <= 1 << 20):
                raise bad("pixel needs width= and height= (1..2^20)")
        elif kind == "time":
            n = kv.get("n", "")
            if not n.strip().isdigit() or int(n) > MAX_DIM:
                raise bad("time needs n=")
            a.n = int(n)
            a.year = 0
            if "year" in kv:
                y = kv["year"]
                if not y.strip().isdigit() or int(y) > 9999:
                    raise bad("bad year=")
                a.year = int(y)
            if "start" in kv:
                try:
                    a.start = _time_parse(kv["start"], a.year)
                except ValueError:
                    raise bad("bad start=")
                try:
                    a.step = float(kv.get("step", ""))
                except ValueError:
                    a.step = None
                if a.step is None or not a.step > 0:
                    raise bad("start= needs a positive step= (minutes)")
            if "tz" in kv:
                try:
                    site = [float(kv["tz"]), float(kv["lat"]), float(kv["lon"])]
                except (KeyError, ValueError):
                    raise bad("tz= needs lat= and lon=")
                try:
                    site.append(float(kv.get("elev", "0")))
                except ValueError:
                    raise bad("bad elev=")
                a.site = tuple(site)
        else:
            raise bad("unknown axis kind")
        return a

    @property
    def size(self):
        if self.kind == "klems":
            return self.nbins
        if self.kind == "sky":
            return 144 * self.mf * self.mf + 1 + (self.ground != "none")
        if self.kind == "sensor":
            return None if self.points is None else len(self.points)
        if self.kind == "sun":
            return self.n
        if self.kind == "pixel":
            return self.width * self.height
        if self.kind == "time":
            if self.select is not None:
                return sum(c for _, c in self.select)
            return self.n
        return None

    def _check(self, n, what):
        if self.kind == "time" and self.select is not None:
            last = 0
            for i, (first, count) in enumerate(self.select):
                if count == 0 or (i and first < last) or first > self.n or count > self.n - first:
                    raise LumxError("%s: time selection is not increasing within %d steps"
                                    % (what, self.n))
                last = first + count
        if self.kind == "time" and self._times is None and not (self.step or 0) > 0:
            raise LumxError("%s: time axis without a positive step" % what)
        if self.kind == "sun" and (self.suns is None or len(self.suns) != self.n):
            raise LumxError("%s: sun axis of n=%d without as many directions" % (what, self.n))
        c = self.size
        if c is not None and n is not None and c != n:
            raise LumxError('%s: axis "%s" describes %d entries, the dimension is %d'
                            % (what, self.descriptor, c, n))

    # -- time --
    @property
    def full_index(self):
        if self.kind != "time":
            return None
        if self.select is None:
            return np.arange(self.n, dtype=np.int64)
        return np.concatenate([np.arange(f, f + c, dtype=np.int64) for f, c in self.select]
                              or [np.zeros(0, np.int64)])

    @property
    def minutes(self):
        if self.kind != "time":
            return None
        k = self.full_index
        if self._times is not None:
            return self._times[k]
        return self.start + k.astype(np.float64) * self.step

    @property
    def times(self):
        if self.kind != "time":
            return None
        base = np.datetime64("%04d-01-01T00:00:00" % (self.year or 2001), "s")
        return base + np.round(self.minutes * 60.0).astype("timedelta64[s]")

    def labels(self):
        """The names lumx gives the entries in CSV output ('01-01T00:30',
        'sensor 3', 'ground', 'patch 12', 'bin 7', 'x3 y0', '5')."""
        n = self.size if self.size is not None else self._dim or 0
        return self._labels(n)

    def _labels(self, n):
        k = self.kind
        if k == "time":
            return [time_format(float(t), self.year) for t in self.minutes[:n]]
        if k == "sensor":
            return ["sensor %d" % i for i in range(n)]
        if k == "sky":
            g = 0 if self.ground == "first" else n - 1 if self.ground == "last" else -1
            return ["ground" if i == g else "patch %d" % i for i in range(n)]
        if k == "klems":
            return ["bin %d" % i for i in range(n)]
        if k == "sun":
            return ["sun %d" % i for i in range(n)]
        if k == "pixel":
            return ["x%d y%d" % (i % self.width, i // self.width) for i in range(n)]
        return [str(i) for i in range(n)]

    def __repr__(self):
        return "Axis(%r)" % self.descriptor


class _Header:
    """The header of any matrix: dimensions, axes, units, components, metadata."""

    def __init__(self):
        self.nrows = None
        self.ncols = 0
        self.ncomp = 3
        self.dtype = np.dtype("<f4")
        self.rows = Axis()
        self.cols = Axis()
        self.units = "unknown"
        self.components = "unknown"
        self.wavelengths = (780.0, 588.0, 480.0, 380.0)
        self.meta = []  # (key, value) in file order: history, radiance, meta.*, others

    def parse_meta(self, text, where):
        """Apply metadata lines (key=value with \\\\ and \\n escapes), as
        lumx_header_meta_parse."""
        lines = text.split("\n")
        if lines[-1] != "":
            raise LumxError("%s: metadata line %d does not end in a newline" % (where, len(lines)))
        for no, line in enumerate(lines[:-1], 1):
            if "\0" in line:
                raise LumxError("%s: metadata line %d contains a NUL byte" % (where, no))
            key, eq, val = line.partition("=")
            if not eq or not key:
                raise LumxError("%s: metadata line %d: expected key=value" % (where, no))
            if not re.match(r"[A-Za-z0-9._-]+$", key):
                raise LumxError("%s: metadata line %d: bad character in key" % (where, no))
            if "\\" in val:
                parts = val.split("\\")
                out = [parts[0]]
                k = 1
                while k < len(parts):
                    p = parts[k]
                    if p == "" and k + 1 < len(parts):  # an escaped backslash
                        out.append("\\" + parts[k + 1])
                        k += 2
                    elif p.startswith("n"):
                        out.append("\n" + p[1:])
                        k += 1
                    else:
                        raise LumxError("%s: metadata line %d: bad escape" % (where, no))
                val = "".join(out)
            try:
                self._apply(key, val, no)
            except LumxError as e:
                raise LumxError("%s: %s" % (where, e))

    def _apply(self, key, val, no):
        axname = key[:4] if key[:4] in ("rows", "cols") and key[4:5] in ("", ".") else None
        if axname:
            ax = getattr(self, axname)
            sub = key[4:]
            if sub == "":
                setattr(self, axname, Axis._parse(key, val))
                return
            if sub == ".points":
                pts = _numbers(val, "metadata line %d" % no)
                if ax.kind != "sensor" or len(pts) % 6 or not np.all(np.isfinite(pts)):
                    raise LumxError("metadata line %d: %s needs a sensor axis and 6 numbers a "
                                    "point" % (no, key))
                ax.points = pts.reshape(-1, 6)
                return
            if sub == ".suns":
                d = _numbers(val, "metadata line %d" % no)
                if ax.kind != "sun" or len(d) != 3 * ax.n or not np.all(np.isfinite(d)):
                    raise LumxError("metadata line %d: %s needs a sun axis and 3 numbers a sun"
                                    % (no, key))
                ax.suns = d.reshape(-1, 3)
                return
            if sub == ".view":
                if ax.kind != "pixel":
                    raise LumxError("metadata line %d: %s needs a pixel axis" % (no, key))
                ax.view = val
                return
            if sub == ".times":
                t = _numbers(val, "metadata line %d" % no)
                if ax.kind != "time" or len(t) != ax.n or not np.all(np.isfinite(t)):
                    raise LumxError("metadata line %d: %s needs a time axis of n=%s"
                                    % (no, key, ax.n))
                ax._times = t
                return
            if sub == ".select":
                if not re.match(r"(\d+(-\d+)?)(,\d+(-\d+)?)*$", val):
                    raise LumxError("metadata line %d: bad range list in %s" % (no, key))
                if ax.kind != "time":
                    raise LumxError("metadata line %d: %s needs a time axis" % (no, key))
                sel = []
                for part in val.split(","):
                    a, _, b = part.partition("-")
                    a = int(a)
                    b = int(b) if b else a
                    if b < a:
                        raise LumxError("metadata line %d: bad range list in %s" % (no, key))
                    sel.append((a, b - a + 1))
                ax.select = sel
                return
        if key == "units":
            if val not in _UNITS:
                raise LumxError("unknown units \"%s\"" % val)
            self.units = val
        elif key == "components":
            if val not in _COMPS:
                raise LumxError("unknown components \"%s\"" % val)
            self.components = val
        elif key == "wavelengths":
            w = val.split()
            try:
                self.wavelengths = tuple(float(x) for x in w[:4])
            except ValueError:
                w = []
            if len(w) < 4:
                raise LumxError("metadata line %d: wavelengths needs 4 numbers" % no)
        else:
            self.meta.append((key, val))

    def check(self, where):
        if self.ncomp < 1 or self.ncomp > MAX_NCOMP:
            raise LumxError("%s: %d components (expected 1..%d)" % (where, self.ncomp, MAX_NCOMP))
        if ((self.nrows is not None and self.nrows > MAX_DIM) or self.ncols > MAX_DIM or
                self.ncols == 0):
            raise LumxError("%s: dimensions %s x %d outside 1..2^40" % (where, self.nrows,
                                                                        self.ncols))
        self.rows._check(self.nrows, "%s: rows" % where)
        self.cols._check(self.ncols, "%s: columns" % where)


# ---- LMX (formats/lmx.md sections 3, 5-8) -----------------------------------------

LMX_MAGIC = b"\x89LMX\r\n\x1a\n"
LMX_END_MAGIC = b"\x89LMXEND\n"
_HDR_FIXED, _TILE_HDR, _INDEX_FIXED, _END_SIZE = 56, 40, 16, 48
_MAX_META = 16 << 20
_MAX_TILE = 256 << 20
# payload bytes (and their copy for hashing) of the tiles checked at once
# when reading a region; they are then decoded one at a time
_READ_BATCH = 256 << 20


def _compress_bound(n):
    """ZSTD_compressBound (zstd.h) for the payload limit of codec 2 (lmx.md 2)."""
    return n + (n >> 8) + (((128 << 10) - n) >> 11 if n < (128 << 10) else 0)


class _Tile:
    __slots__ = ("i", "j", "codec", "rows", "cols", "plen", "sum", "off", "hdr", "payload")


class _LmxReader:
    """The records of one LMX file or stream, checked as lumx's reader does."""

    def __init__(self, f, name, seekable):
        self.f = f
        self.name = name
        self.seekable = seekable
        self.size = None
        if seekable:
            f.seek(0, os.SEEK_END)
            self.size = f.tell()
            f.seek(0)
        self.pos = 0  # stream position (sequential reading)
        self._parse_header()
        if seekable:
            self._load_index()

    # -- input --
    def _read(self, n, what):
        b = self.f.read(n) if n else b""
        while len(b) < n:
            more = self.f.read(n - len(b))
            if not more:
                raise TruncatedError("%s: ended after %d bytes, expected %d: %s"
                                     % (self.name, self.pos + len(b), self.pos + n, what))
            b += more
        self.pos += n
        return b

    def _pread(self, off, n, what):
        self.f.seek(off)
        b = self.f.read(n)
        if len(b) != n:
            raise TruncatedError("%s: %s at byte %d: the file ends" % (self.name, what, off))
        return b

    # -- header record (3) --
    def _parse_header(self):
        nm = self.name
        fx = self._read(_HDR_FIXED, "LMX header")
        if fx[:8] != LMX_MAGIC:
            raise LumxError("%s: not an LMX file (bad magic)" % nm)
        major, minor, H = struct.unpack_from("<HHI", fx, 8)
        if major != 1:
            raise UnsupportedError("%s: LMX version %d.%d; this reader knows 1.x"
                                   % (nm, major, minor))
        M = struct.unpack_from("<I", fx, 48)[0]
        if M > _MAX_META or H != _HDR_FIXED + M + 8:
            raise CorruptError("%s: header length %d with %d metadata bytes is inconsistent"
                               % (nm, H, M))
        if self.size is not None and H > self.size:
            raise TruncatedError("%s: header claims %d bytes, the file has %d" % (nm, H, self.size))
        rest = self._read(M + 8, "LMX header metadata")
        rec = fx + rest[:M]
        if struct.unpack_from("<Q", rest, M)[0] != xxh64(rec):
            raise CorruptError("%s: header record: checksum mismatch" % nm)
        dt, flags = fx[16], fx[17]
        if dt not in (1, 2):
            raise CorruptError("%s: unknown element type %d" % (nm, dt))
        if flags & ~1:
            raise UnsupportedError("%s: unknown header flags 0x%02x" % (nm, flags))
        if struct.unpack_from("<H", fx, 18)[0] or struct.unpack_from("<I", fx, 52)[0]:
            raise CorruptError("%s: reserved header fields are not zero" % nm)
        h = _Header()
        h.dtype = np.dtype("<f8" if dt == 2 else "<f4")
        h.ncomp, nrows, h.ncols, self.tile_rows, self.tile_cols = struct.unpack_from(
            "<IQQII", fx, 20)
        self.unknown = flags & 1
        if self.unknown and nrows:
            raise CorruptError("%s: rows unknown but nrows=%d" % (nm, nrows))
        h.nrows = None if self.unknown else nrows
        if self.tile_cols > h.ncols:
            raise CorruptError("%s: tiles of %d columns in %d columns" % (nm, self.tile_cols,
                                                                            h.ncols))
        try:
            text = rec[_HDR_FIXED:].decode("utf-8")
        except UnicodeDecodeError as e:
            raise LumxError("%s: metadata is not UTF-8 (byte %d)" % (nm, e.start))
        h.parse_meta(text, nm)
        h.check(nm)
        if self.tile_rows == 0 or self.tile_cols == 0:
            raise LumxError("%s: tile grid %d x %d" % (nm, self.tile_rows, self.tile_cols))
        if self.tile_rows * self.tile_cols * h.ncomp * h.dtype.itemsize > _MAX_TILE:
            raise LumxError("%s: tiles of %d x %d x %d exceed 256 MiB"
                            % (nm, self.tile_rows, self.tile_cols, h.ncomp))
        self.h = h
        self.hdr_len = H
        self.es = h.dtype.itemsize
        self.ntc = -(-h.ncols // self.tile_cols)

    # -- index and end records (6, 7, 8) --
    def _load_index(self):
        nm, h = self.name, self.h
        size = self.size
        if size < self.hdr_len + _INDEX_FIXED + 8 + _END_SIZE:
            raise TruncatedError("%s: truncated: %d bytes, too short for index and end records"
                                 % (nm, size))
        er = self._pread(size - _END_SIZE, _END_SIZE, "end record")
        if er[:4] != b"LMXE" or er[40:] != LMX_END_MAGIC:
            raise TruncatedError("%s: truncated or unfinished: no end record in the last %d bytes"
                                 % (nm, _END_SIZE))
        if struct.unpack_from("<I", er, 4)[0] or struct.unpack_from("<Q", er, 32)[0] != xxh64(
                er[:32]):
            raise CorruptError("%s: end record: checksum mismatch" % nm)
        nrows, n, ioff = struct.unpack_from("<QQQ", er, 8)
        if not self.unknown and nrows != h.nrows:
            raise CorruptError("%s: end record says %d rows, the header %d" % (nm, nrows, h.nrows))
        if nrows > MAX_DIM:
            raise CorruptError("%s: end record: %d rows" % (nm, nrows))
        ntr = -(-nrows // self.tile_rows)
        iend = size - _END_SIZE
        if (n != ntr * self.ntc or ioff < self.hdr_len or ioff > iend or
                iend - ioff < _INDEX_FIXED + 8 or ioff + _INDEX_FIXED + 8 * n + 8 != iend):
            raise CorruptError("%s: end record: %d tiles with the index at byte %d do not fit "
                               "the file" % (nm, n, ioff))
        ir = self._pread(ioff, _INDEX_FIXED + 8 * n + 8, "index record")
        if ir[:4] != b"LMXI" or struct.unpack_from("<I", ir, 4)[0] or struct.unpack_from(
                "<Q", ir, 8)[0] != n:
            raise CorruptError("%s: byte %d: bad index record" % (nm, ioff))
        if struct.unpack_from("<Q", ir, len(ir) - 8)[0] != xxh64(ir[:-8]):
            raise CorruptError("%s: index record: checksum mismatch" % nm)
        index = np.frombuffer(ir, dtype="<u8", count=n, offset=_INDEX_FIXED).astype(np.int64)
        if n:
            bad = np.zeros(n, bool)
            bad[0] = index[0] != self.hdr_len
            bad[1:] = index[1:] < index[:-1] + _TILE_HDR
            bad |= index + _TILE_HDR > ioff
            if bad.any():
                k = int(np.argmax(bad))
                raise CorruptError("%s: index entry %d (byte %d) is out of order"
                                   % (nm, k, int(index[k])))
        self.index = index
        self.index_off = ioff
        if self.unknown:
            h.nrows = nrows
        h.rows._check(h.nrows, "%s: rows" % nm)

    # -- tiles (5) --
    def _tile_hdr(self, b, off, ei, ej):
        nm = self.name
        if b[:4] != b"LMXT":
            raise CorruptError("%s: tile %d,%d at byte %d: expected a tile record (LMXT)"
                               % (nm, ei, ej, off))
        t = _Tile()
        t.codec = b[4]
        t.i, t.j, t.rows, t.cols, t.plen, t.sum = struct.unpack_from("<IIIIQQ", b, 8)
        t.off = off
        t.hdr = b[:32]
        if b[5] or b[6] or b[7]:
            raise CorruptError("%s: tile %d,%d at byte %d: reserved bytes not zero"
                               % (nm, ei, ej, off))
        if t.codec > 2:
            raise CorruptError("%s: tile %d,%d at byte %d: unknown codec %d"
                               % (nm, ei, ej, off, t.codec))
        return t

    def _check_tile(self, t, i, j, rows_any=False):
        nm, h = self.name, self.h
        want_c = min(self.tile_cols, h.ncols - j * self.tile_cols)
        if t.i != i or t.j != j:
            raise CorruptError("%s: byte %d: tile %d,%d where tile %d,%d belongs"
                               % (nm, t.off, t.i, t.j, i, j))
        if rows_any:
            rows_ok = 1 <= t.rows <= self.tile_rows
        else:
            rows_ok = t.rows == min(self.tile_rows, h.nrows - i * self.tile_rows)
        if not rows_ok or t.cols != want_c:
            raise CorruptError("%s: tile %d,%d at byte %d: claims %d x %d, the grid says %s x %d"
                               % (nm, t.i, t.j, t.off, t.rows, t.cols,
                                  "<= tile_rows" if rows_any else "another", want_c))
        S = t.rows * t.cols * h.ncomp * self.es
        bound = 0 if t.codec == 0 else S if t.codec == 1 else _compress_bound(S)
        if (t.codec == 1 and t.plen != S) or t.plen > bound:
            raise CorruptError("%s: tile %d,%d at byte %d: payload of %d bytes is impossible "
                               "for %d raw bytes (codec %d)" % (nm, t.i, t.j, t.off, t.plen, S,
                                                                t.codec))
        if self.size is not None and t.off + _TILE_HDR + t.plen > self.size:
            raise TruncatedError("%s: tile %d,%d at byte %d: payload of %d bytes runs past the end "
                                 "of the file (%d bytes)" % (nm, t.i, t.j, t.off, t.plen,
                                                             self.size))

    def _decode(self, tiles):
        """Verify the checksums of tiles (together, before any is decoded) and
        yield each decoded as an array of (rows, cols, ncomp)."""
        sums = _xxh64_many([t.payload for t in tiles], [t.hdr for t in tiles])
        h = self.h
        for t, s in zip(tiles, sums):
            if s != t.sum:
                raise CorruptError("%s: tile %d,%d (%d x %d) at byte %d: checksum mismatch"
                                   % (self.name, t.i, t.j, t.rows, t.cols, t.off))
        for t in tiles:
            shape = (t.rows, t.cols, h.ncomp)
            S = t.rows * t.cols * h.ncomp * self.es
            if t.codec == 0:
                if t.plen != 0:
                    raise CorruptError("%s: tile %d,%d at byte %d: payload of %d bytes does not "
                                       "fit codec 0" % (self.name, t.i, t.j, t.off, t.plen))
                a = np.zeros(shape, h.dtype)
            elif t.codec == 1:
                a = np.frombuffer(t.payload, h.dtype).reshape(shape)
            else:
                try:
                    raw = zstd_decompress(t.payload, S)
                except ZstdError as e:
                    raise CorruptError("%s: tile %d,%d at byte %d: %s"
                                       % (self.name, t.i, t.j, t.off, e))
                planes = np.frombuffer(raw, np.uint8).reshape(self.es, -1)
                a = np.ascontiguousarray(planes.T).view(h.dtype).reshape(shape)
            t.payload = None  # what the batch holds shrinks as it is used
            yield a

    def load_tiles(self, keys):
        """Decode the tiles (i, j) in keys (canonical order) from the file;
        yields (i, j, array) in batches of bounded memory."""
        nm = self.name
        k = 0
        while k < len(keys):
            batch = []
            budget = 0
            while k < len(keys) and (not batch or budget < _READ_BATCH):
                i, j = keys[k]
                q = i * self.ntc + j
                off = int(self.index[q])
                limit = int(self.index[q + 1]) if q + 1 < len(self.index) else self.index_off
                t = self._tile_hdr(self._pread(off, _TILE_HDR, "tile record"), off, i, j)
                self._check_tile(t, i, j)
                if off + _TILE_HDR + t.plen != limit:
                    raise CorruptError("%s: tile %d,%d at byte %d: length disagrees with the index"
                                       % (nm, t.i, t.j, off))
                t.payload = self._pread(off + _TILE_HDR, t.plen, "tile payload")
                batch.append(t)
                budget += 2 * t.plen  # the payload and its copy for hashing
                k += 1
            for t, a in zip(batch, self._decode(batch)):
                yield t.i, t.j, a

    # -- a stream, front to back (8, sequentially) --
    def read_stream(self):
        """Every tile of a stream in order, then the index and end records;
        returns the whole matrix as (rows, cols, ncomp)."""
        h, nm = self.h, self.name
        tr, tc = self.tile_rows, self.tile_cols
        rowsets = []
        offsets = []
        i = 0
        short = False
        while True:
            head = self.f.read(4)
            self.pos += len(head)
            if head == b"LMXI":
                break
            if len(head) < 4:
                head += self._read(4 - len(head), "tile record")
            if not self.unknown and i == -(-h.nrows // tr):
                raise CorruptError("%s: byte %d: expected the index record after the last tile"
                                   % (nm, self.pos - 4))
            if short:
                raise CorruptError("%s: tile %d,0 at byte %d follows a short row of tiles"
                                   % (nm, i, self.pos - 4))
            row = np.zeros(0)
            batch = []
            block_rows = None
            for j in range(self.ntc):
                off = self.pos - 4 if j == 0 else self.pos
                b = (head + self._read(_TILE_HDR - 4, "tile record")) if j == 0 else self._read(
                    _TILE_HDR, "tile record")
                t = self._tile_hdr(b, off, i, j)
                self._check_tile(t, i, j, rows_any=self.unknown)
                if block_rows is None:
                    block_rows = t.rows
                elif t.rows != block_rows:
                    raise CorruptError("%s: tile %d,%d at byte %d: %d rows in a row of tiles of %d"
                                       % (nm, t.i, t.j, off, t.rows, block_rows))
                t.payload = self._read(t.plen, "tile payload")
                offsets.append(off)
                batch.append(t)
            row = np.empty((block_rows, h.ncols, h.ncomp), h.dtype)
            for t, a in zip(batch, self._decode(batch)):
                row[:, t.j * tc:t.j * tc + t.cols] = a
            rowsets.append(row)
            if block_rows < tr:
                short = True
            i += 1
        ioff = self.pos - 4
        nrows_seen = sum(len(r) for r in rowsets)
        if not self.unknown and i != -(-h.nrows // tr):
            raise CorruptError("%s: byte %d: index record before tile %d,0" % (nm, ioff, i))
        fixed = b"LMXI" + self._read(_INDEX_FIXED - 4, "index record")
        if struct.unpack_from("<I", fixed, 4)[0]:
            raise CorruptError("%s: byte %d: bad index record" % (nm, ioff))
        n = struct.unpack_from("<Q", fixed, 8)[0]
        if n != len(offsets):
            raise CorruptError("%s: index lists %d tiles, the file holds %d" % (nm, n, len(offsets)))
        body = self._read(8 * n, "index record")
        got = np.frombuffer(body, "<u8").astype(np.int64)
        if n and np.any(got != np.array(offsets, np.int64)):
            k = int(np.argmax(got != np.array(offsets, np.int64)))
            raise CorruptError("%s: index entry %d does not match the tile position" % (nm, k))
        if struct.unpack_from("<Q", self._read(8, "index checksum"))[0] != xxh64(fixed + body):
            raise CorruptError("%s: index record at byte %d: checksum mismatch" % (nm, ioff))
        eoff = self.pos
        er = self._read(_END_SIZE, "end record")
        if (er[:4] != b"LMXE" or struct.unpack_from("<I", er, 4)[0] or er[40:] != LMX_END_MAGIC
                or struct.unpack_from("<Q", er, 32)[0] != xxh64(er[:32])):
            raise CorruptError("%s: byte %d: bad end record" % (nm, eoff))
        nrows, en, eidx = struct.unpack_from("<QQQ", er, 8)
        if en != n or eidx != ioff or nrows != nrows_seen:
            raise CorruptError("%s: end record disagrees with the data (rows %d, tiles %d, index "
                               "at %d)" % (nm, nrows, en, eidx))
        if self.f.read(1):
            raise CorruptError("%s: trailing bytes after the end record at byte %d"
                               % (nm, self.pos))
        h.nrows = nrows
        h.rows._check(h.nrows, "%s: rows" % nm)
        if not rowsets:
            return np.zeros((0, h.ncols, h.ncomp), h.dtype)
        return np.concatenate(rowsets, axis=0)


# ---- Radiance matrices (formats/radiance.md section 1) ----------------------------

_RAD_MAX_LINE = 1 << 20
_RAD_MAX_HEADER = 16 << 20


def _rad_count(line, no, name, var, v, lo, hi):
    s = v.strip()
    if not s.isdigit() or not lo <= int(s) <= hi:
        raise LumxError('%s: header line %d: %s="%s" is not a count in %d..%d'
                        % (name, no, var, v, lo, hi))
    return int(s)


def _rad_header(f, name):
    """Read a Radiance header from f: returns (header fields dict, bytes read)."""
    first = f.read(1)
    if not first:
        raise TruncatedError("%s: empty input" % name)
    if not (0x20 <= first[0] < 0x7F):
        raise LumxError("%s: not a Radiance file (first byte 0x%02x is not printable)"
                        % (name, first[0]))
    d = {"exposure": [1.0, 1.0, 1.0], "keep": [], "lumx": []}
    pos = 0
    no = 0
    buf = first
    while True:
        line = buf + f.readline(_RAD_MAX_LINE + 1)
        buf = b""
        if not line.endswith(b"\n"):
            if len(line) > _RAD_MAX_LINE:
                raise LumxError("%s: header line %d longer than 1 MiB" % (name, no + 1))
            raise TruncatedError("%s: header ends without the blank line that must close it "
                                 "(after %d lines)" % (name, no))
        no += 1
        pos += len(line)
        if pos > _RAD_MAX_HEADER:
            raise LumxError("%s: header longer than 16 MiB" % name)
        l = line[:-1]
        if l in (b"", b"\r"):
            break
        if b"\0" in l:
            raise LumxError("%s: header line %d: NUL byte in the header (binary data before the "
                            "blank line?)" % (name, no))
        t = l.decode("latin-1")
        if t.startswith("#?"):
            continue
        if t.startswith("NROWS="):
            d["nrows"] = _rad_count(t, no, name, "NROWS", t[6:], 0, MAX_DIM)
        elif t.startswith("NCOLS="):
            d["ncols"] = _rad_count(t, no, name, "NCOLS", t[6:], 0, MAX_DIM)
        elif t.startswith("NCOMP="):
            d["ncomp"] = _rad_count(t, no, name, "NCOMP", t[6:], 0, MAX_NCOMP)
            if d["ncomp"] == 0:
                raise LumxError("%s: header line %d: NCOMP=0" % (name, no))
        elif t.startswith("FORMAT="):
            v = t[7:].lstrip(" \t").rstrip()
            if not v or len(v) >= 72:
                raise LumxError("%s: header line %d: bad FORMAT value" % (name, no))
            d["format"] = v
        elif t.startswith("BigEndian") and "=" in t and t[9:t.index("=")].strip(" \t") == "":
            d["big"] = t[t.index("=") + 1:].lstrip(" \t")[:1] == "1"
        elif t.startswith("EXPOSURE="):
            try:
                e = float(t[9:])
            except ValueError:
                e = float("nan")
            if not (e > 0 and math.isfinite(e)):
                raise LumxError("%s: header line %d: bad EXPOSURE value" % (name, no))
            d["exposure"] = [x * e for x in d["exposure"]]
        elif t.startswith("COLORCORR="):
            try:
                c = [float(x) for x in t[10:].split()[:3]]
            except ValueError:
                c = []
            if len(c) != 3 or not all(x > 0 and math.isfinite(x) for x in c):
                raise LumxError("%s: header line %d: bad COLORCORR value" % (name, no))
            d["exposure"] = [x * y for x, y in zip(d["exposure"], c)]
        elif t.startswith("WAVELENGTH_SPLITS="):
            try:
                w = [float(x) for x in t[18:].split()[:4]]
            except ValueError:
                w = []
            if len(w) != 4 or not all(math.isfinite(x) for x in w):
                raise LumxError("%s: header line %d: bad WAVELENGTH_SPLITS value" % (name, no))
            d["wavelengths"] = tuple(w)
            d["keep"].append(t.rstrip("\r"))
        elif t.startswith("lumx.") and "=" in t:
            d["lumx"].append(t[5:])
        else:
            d["keep"].append(t[:-1] if t.endswith("\r") else t)
    d["data_offset"] = pos
    return d


class _RadData:
    """The data of a Radiance matrix: in memory (ascii, streams) or mapped."""

    def __init__(self, f, name, path, seekable, h, d, dtype):
        fmt = d.get("format", "ascii")
        if fmt in ("32-bit_rle_rgbe", "32-bit_rle_xyze", "Radiance_spectra"):
            raise UnsupportedError("%s: a Radiance picture (FORMAT=%s): convert it with lumx "
                                   "convert or lumx image first" % (name, fmt))
        if fmt not in ("ascii", "float", "double"):
            raise LumxError("%s: FORMAT=%s is not a matrix format lumx reads (ascii, float, "
                            "double, 32-bit_rle_rgbe, 32-bit_rle_xyze)" % (name, fmt))
        if "ncols" not in d:
            raise LumxError("%s: the header has no NCOLS= (and no resolution string)" % name)
        if d["ncols"] == 0:
            raise LumxError("%s: NCOLS=0" % name)
        h.ncols, h.ncomp = d["ncols"], d.get("ncomp", 3)
        self.format = fmt
        fdt = np.dtype("f8" if fmt == "double" else "f4")
        if fmt != "ascii":
            big = d.get("big", sys.byteorder == "big")
            fdt = fdt.newbyteorder(">" if big else "<")
        h.dtype = np.dtype(dtype) if dtype is not None else np.dtype(fdt.char).newbyteorder("<")
        nrows = d.get("nrows")
        per_row = h.ncols * h.ncomp
        off = d["data_offset"]
        if fmt == "ascii":
            text = f.read()
            vals = text.split()
            try:
                arr = np.array(vals, dtype=np.float64)
            except ValueError:
                bad = next(k for k, v in enumerate(vals) if not _is_float(v))
                el = bad // h.ncomp
                raise LumxError('%s: row %d, column %d: "%s" is not a number'
                                % (name, el // h.ncols, el % h.ncols, vals[bad][:24].decode(
                                    "latin-1")))
            if nrows is None:
                if len(arr) % per_row:
                    raise TruncatedError("%s: input ends inside row %d (%d of %d values)"
                                         % (name, len(arr) // per_row, len(arr) % per_row,
                                            per_row))
                nrows = len(arr) // per_row
            elif len(arr) < nrows * per_row:
                raise TruncatedError("%s: truncated: %d of %d rows present"
                                     % (name, len(arr) // per_row, nrows))
            elif len(arr) > nrows * per_row:
                raise LumxError("%s: data continue after the %d x %d matrix the header announces"
                                % (name, nrows, h.ncols))
            if h.dtype == np.float32:
                a32 = arr.astype(np.float32)
                over = np.isinf(a32) & np.isfinite(arr)
                if over.any():
                    el = int(np.argmax(over)) // h.ncomp
                    raise LumxError("%s: row %d, column %d: %g overflows float32 (read with "
                                    "dtype=float64)" % (name, el // h.ncols, el % h.ncols,
                                                        arr[int(np.argmax(over))]))
                arr = a32
            self.data = arr.reshape(nrows, h.ncols, h.ncomp)
        else:
            rowbytes = per_row * fdt.itemsize
            if seekable:
                f.seek(0, os.SEEK_END)
                nbytes = f.tell() - off
                if nrows is None:
                    if nbytes % rowbytes:
                        raise LumxError("%s: no NROWS=, and the %d data bytes are not whole "
                                        "rows of %d bytes" % (name, nbytes, rowbytes))
                    nrows = nbytes // rowbytes
                elif nbytes < nrows * rowbytes:
                    raise TruncatedError("%s: truncated: %d x %d x %d %s needs %d data bytes, the "
                                         "file has %d (%d whole rows)"
                                         % (name, nrows, h.ncols, h.ncomp, fmt, nrows * rowbytes,
                                            nbytes, nbytes // rowbytes))
                elif nbytes > nrows * rowbytes:
                    raise LumxError("%s: %d bytes follow the %d x %d matrix the header announces"
                                    % (name, nbytes - nrows * rowbytes, nrows, h.ncols))
                if path is not None and nrows:
                    raw = np.memmap(path, dtype=fdt, mode="r", offset=off,
                                    shape=(nrows, h.ncols, h.ncomp))
                else:
                    f.seek(off)
                    raw = np.frombuffer(f.read(nrows * rowbytes), fdt).reshape(
                        nrows, h.ncols, h.ncomp)
            else:
                b = f.read()
                if nrows is None:
                    if len(b) % rowbytes:
                        raise TruncatedError("%s: truncated inside row %d (%d bytes of a %d-byte "
                                             "row)" % (name, len(b) // rowbytes, len(b) % rowbytes,
                                                       rowbytes))
                    nrows = len(b) // rowbytes
                elif len(b) < nrows * rowbytes:
                    raise TruncatedError("%s: truncated: %d of %d rows present"
                                         % (name, len(b) // rowbytes, nrows))
                elif len(b) > nrows * rowbytes:
                    raise LumxError("%s: data continue after the %d x %d matrix the header "
                                    "announces" % (name, nrows, h.ncols))
                raw = np.frombuffer(b, fdt).reshape(nrows, h.ncols, h.ncomp)
            self.data = raw
        h.nrows = nrows
        self.dtype = h.dtype
        exp = d["exposure"]
        self.scale = None
        if exp != [1.0, 1.0, 1.0]:
            if h.ncomp != 3 and len(set(exp)) != 1:
                raise LumxError("%s: COLORCORR with %d components" % (name, h.ncomp))
            self.scale = np.array([1.0 / x for x in exp] if h.ncomp == 3 else [1.0 / exp[0]])

    def get(self, ri, ci):
        """Rows ri x columns ci (index arrays) as (len(ri), len(ci), ncomp)."""
        a = self.data[np.ix_(ri, ci)]
        if self.scale is not None:
            # as lumx: the product in float64, rounded once to the element type
            return (a.astype(np.float64) * self.scale).astype(self.dtype)
        return a.astype(self.dtype)


def _is_float(tok):
    try:
        float(tok)
        return True
    except ValueError:
        return False


# ---- the public API -----------------------------------------------------------------

NPY_MAGIC = b"\x93NUMPY"


class _Prepend:
    """A non-seekable binary stream with bytes already read put back in front."""

    def __init__(self, f, head):
        self.f, self.head = f, head

    def read(self, n=-1):
        if n is None or n < 0:
            b, self.head = self.head + self.f.read(), b""
            return b
        b = self.head[:n]
        self.head = self.head[n:]
        if len(b) < n:
            b += self.f.read(n - len(b))
        return b

    def readline(self, limit=-1):
        if self.head:
            k = self.head.find(b"\n")
            if k >= 0 and (limit < 0 or k < limit):
                b, self.head = self.head[:k + 1], self.head[k + 1:]
                return b
            b, self.head = self.head, b""
            return b + self.f.readline(-1 if limit < 0 else max(0, limit - len(b)))
        return self.f.readline(limit)


def _rad_sniff(p):
    """Does this look like the start of a Radiance file (radiance.md 1.9)?"""
    if len(p) < 2 or not 0x20 <= p[0] < 0x7F:
        return False
    if p[:2] == b"#?":
        return True
    lim = p[:4096]
    if any(c == 0 or (c < 32 and c not in (9, 10, 13)) for c in lim):
        return False
    return any(line.startswith((b"FORMAT=", b"NROWS=", b"NCOLS=")) for line in lim.split(b"\n"))


def _index(k, n, what):
    """Normalise one index: (index array, dropped dimension, contiguous range or None)."""
    if isinstance(k, (int, np.integer)) and not isinstance(k, bool):
        i = int(k)
        if i < 0:
            i += n
        if not 0 <= i < n:
            raise IndexError("%s index %d is out of bounds for size %d" % (what, int(k), n))
        return np.array([i], np.int64), True, (i, i + 1)
    if k is None or (isinstance(k, slice) and k == slice(None)):
        return np.arange(n, dtype=np.int64), False, (0, n)
    if isinstance(k, slice):
        a, b, s = k.indices(n)
        arr = np.arange(a, b, s, dtype=np.int64)
        return arr, False, ((a, a + len(arr)) if s == 1 else None)
    arr = np.asarray(k)
    if arr.dtype == bool:
        if arr.shape != (n,):
            raise IndexError("%s: a boolean index of shape %s for size %d"
                             % (what, arr.shape, n))
        return np.nonzero(arr)[0].astype(np.int64), False, None
    if arr.ndim != 1 or not np.issubdtype(arr.dtype, np.integer) and arr.size:
        raise IndexError("%s: indices must be integers, slices, or 1-d integer or boolean arrays"
                         % what)
    arr = arr.astype(np.int64)
    arr = np.where(arr < 0, arr + n, arr)
    if arr.size and (arr.min() < 0 or arr.max() >= n):
        raise IndexError("%s index out of bounds for size %d" % (what, n))
    return arr, False, None


class Matrix:
    """A matrix file opened by lumx.open(): its header at once, its values
    on demand.

    Attributes:
      name        the file's name (or '<stdin>', a file object's name)
      format      'lmx', 'ascii', 'float', 'double' (Radiance) or 'npy'
      nrows, ncols, ncomp, dtype
      shape       (nrows, ncols) when ncomp == 1, else (nrows, ncols, ncomp):
                  the shape of the array read (and of `lumx convert ... .npy`)
      rows, cols  Axis objects: what the rows and the columns are
      units       'radiance', 'irradiance', 'illuminance', 'luminance',
                  'coefficient' or 'unknown'
      components  'rgb', 'y', 'xyz', 'spectral' or 'unknown'
      wavelengths (long end, R/G split, G/B split, short end) in nm
      history     the command lines that made the data, oldest first
      radiance    the Radiance header lines kept from a converted file
      meta        dict of the free metadata (meta.KEY=VALUE, without 'meta.')
      metadata    every metadata entry not interpreted above, (key, value)
                  in file order (history and radiance lines included)
      tile_shape  (tile_rows, tile_cols) of an LMX file, else None

    Reading: m[rows, cols] or m[rows, cols, comps] with ints, slices, and
    integer or boolean arrays, as numpy indexes (an int drops its dimension);
    m.read(rows=None, cols=None) always keeps both; np.asarray(m) and
    m.read() give the whole matrix.  For an LMX file on disk only the tiles
    a selection touches are read, checked and decoded.  A stream (a pipe, a
    non-seekable file object) is read whole by lumx.open().
    """

    def __init__(self, source, dtype=None):
        self._own = None
        self._lmx = None
        self._data = None
        self._rad = None
        self.tile_shape = None
        if isinstance(source, (str, bytes, os.PathLike)):
            path = os.fsdecode(source)
            if path == "-":
                f, self.name, seekable, fpath = sys.stdin.buffer, "<stdin>", False, None
            else:
                f = self._own = io.open(path, "rb")
                self.name, fpath = path, path
                seekable = f.seekable() and os.path.isfile(path)
        else:
            f, fpath = source, None
            self.name = getattr(source, "name", None) or "<stream>"
            if not isinstance(self.name, str):
                self.name = str(self.name)
            try:
                seekable = f.seekable()
            except AttributeError:
                seekable = False
        try:
            self._open(f, fpath, seekable, dtype)
        except BaseException:
            self.close()
            raise

    def _open(self, f, fpath, seekable, dtype):
        nm = self.name
        if seekable:
            head = f.read(4096)
            f.seek(0)
        else:
            head = f.read(8)
            while len(head) < 8:
                more = f.read(8 - len(head))
                if not more:
                    break
                head += more
            if head[:2] != b"#?" and len(head) == 8 and head[:4] not in (LMX_MAGIC[:4],
                                                                     NPY_MAGIC[:4]):
                more = f.read(4096 - 8)
                head += more
            f = _Prepend(f, head)
        if not head:
            raise TruncatedError("%s: empty input" % nm)
        if head[:4] == LMX_MAGIC[:4]:
            r = _LmxReader(f, nm, seekable)
            h = r.h
            self.format = "lmx"
            self.tile_shape = (r.tile_rows, r.tile_cols)
            if seekable:
                self._lmx = r
            else:
                self._data = r.read_stream()
        elif head[:4] == NPY_MAGIC[:4]:
            h = self._open_npy(f, fpath, seekable)
            self.format = "npy"
        elif _rad_sniff(head):
            d = _rad_header(f, nm)
            h = _Header()
            h.meta = [("radiance", v) for v in d["keep"]]
            if "wavelengths" in d:
                h.wavelengths = d["wavelengths"]
            self._rad = _RadData(f, nm, fpath if seekable else None, seekable, h, d, dtype)
            if d.get("ncomp", 3) > 3:
                h.components = "spectral"
            if d["lumx"]:
                h.parse_meta("".join(l + "\n" for l in d["lumx"]), "%s: lumx.* header lines" % nm)
            h.check(nm)
            self.format = self._rad.format
        else:
            raise LumxError("%s: unknown format: neither LMX (magic \\x89LMX), NumPy .npy (magic "
                            "\\x93NUMPY) nor a Radiance matrix (header starting \"#?\")" % nm)
        self._cast = None
        if dtype is not None and self._rad is None:
            self._cast = np.dtype(dtype).newbyteorder("<")
        if (self._cast or h.dtype) not in (np.dtype("<f4"), np.dtype("<f8")):
            raise LumxError("dtype %s: lumx matrices are float32 or float64"
                            % (self._cast or h.dtype))
        h.rows._dim, h.cols._dim = h.nrows, h.ncols
        self._h = h

    def _open_npy(self, f, fpath, seekable):
        nm = self.name
        try:
            version = np.lib.format.read_magic(f)
            if version not in ((1, 0), (2, 0), (3, 0)):
                raise UnsupportedError("%s: .npy format version %d.%d (lumx reads 1.0, 2.0 and "
                                       "3.0)" % ((nm,) + version))
            if version == (1, 0):
                shape, fortran, dt = np.lib.format.read_array_header_1_0(f)
            else:
                shape, fortran, dt = np.lib.format.read_array_header_2_0(f)
        except LumxError:
            raise
        except ValueError as e:
            raise LumxError("%s: .npy header: %s" % (nm, e))
        if dt.str not in ("<f4", "<f8"):
            if dt.str in (">f4", ">f8"):
                raise UnsupportedError("%s: big-endian data ('%s'): lumx reads little-endian "
                                       "float32 ('<f4') or float64 ('<f8')" % (nm, dt.str))
            raise UnsupportedError("%s: dtype '%s': lumx reads float32 ('<f4') or float64 "
                                   "('<f8') arrays" % (nm, dt.str))
        if fortran:
            raise UnsupportedError("%s: the array is in Fortran order (fortran_order: True): "
                                   "lumx reads C order" % nm)
        if len(shape) not in (2, 3):
            raise UnsupportedError("%s: an array of %d dimension%s: lumx reads (rows, columns) or "
                                   "(rows, columns, components)" % (nm, len(shape),
                                                                    "" if len(shape) == 1 else "s"))
        R, C = shape[0], shape[1]
        K = shape[2] if len(shape) == 3 else 1
        if R > MAX_DIM or C > MAX_DIM or C == 0:
            raise LumxError("%s: shape %s: rows 0..2^40 and columns 1..2^40" % (nm, shape))
        if not 1 <= K <= MAX_NCOMP:
            raise LumxError("%s: %d components (1..%d)" % (nm, K, MAX_NCOMP))
        off = f.tell() if seekable else None
        nbytes = R * C * K * dt.itemsize
        if seekable:
            f.seek(0, os.SEEK_END)
            have = f.tell() - off
            if have < nbytes:
                raise TruncatedError("%s: truncated: a %d x %d x %d %s array needs %d bytes after "
                                     "the %d-byte header, the file has %d (%d whole rows)"
                                     % (nm, R, C, K, dt.name, nbytes, off, have,
                                        have // (C * K * dt.itemsize)))
            if have > nbytes:
                raise LumxError("%s: %d bytes follow the %d x %d x %d array the header announces"
                                % (nm, have - nbytes, R, C, K))
            if fpath is not None and nbytes:
                data = np.memmap(fpath, dtype=dt, mode="r", offset=off, shape=(R, C, K))
            else:
                f.seek(off)
                data = np.frombuffer(f.read(nbytes), dt).reshape(R, C, K)
        else:
            b = f.read(nbytes)
            if len(b) < nbytes:
                raise TruncatedError("%s: truncated inside row %d of %d"
                                     % (nm, len(b) // (C * K * dt.itemsize), R))
            if f.read(1):
                raise LumxError("%s: data continue after the %d x %d x %d array the header "
                                "announces" % (nm, R, C, K))
            data = np.frombuffer(b, dt).reshape(R, C, K)
        self._data = data
        h = _Header()
        h.nrows, h.ncols, h.ncomp, h.dtype = R, C, K, dt
        return h

    # -- header --
    nrows = property(lambda self: self._h.nrows)
    ncols = property(lambda self: self._h.ncols)
    ncomp = property(lambda self: self._h.ncomp)
    dtype = property(lambda self: self._cast or self._h.dtype)
    rows = property(lambda self: self._h.rows)
    cols = property(lambda self: self._h.cols)
    units = property(lambda self: self._h.units)
    components = property(lambda self: self._h.components)
    wavelengths = property(lambda self: self._h.wavelengths)
    metadata = property(lambda self: list(self._h.meta))

    @property
    def shape(self):
        h = self._h
        return (h.nrows, h.ncols) if h.ncomp == 1 else (h.nrows, h.ncols, h.ncomp)

    @property
    def history(self):
        return [v for k, v in self._h.meta if k == "history"]

    @property
    def radiance(self):
        return [v for k, v in self._h.meta if k == "radiance"]

    @property
    def meta(self):
        return {k[5:]: v for k, v in self._h.meta if k.startswith("meta.")}

    def __len__(self):
        return self._h.nrows

    def __repr__(self):
        return "<lumx.Matrix %s: %s %s x %d x %d, rows %s, cols %s, %s>" % (
            self.name, self.format, self.nrows, self.ncols, self.ncomp, self.rows.kind,
            self.cols.kind, self.units)

    # -- values --
    def _get(self, ri, ci, rr, cr):
        """(len(ri), len(ci), ncomp) for index arrays ri, ci; rr, cr their
        (start, stop) when they are contiguous ranges; in the dtype asked for."""
        a = self._get_stored(ri, ci, rr, cr)
        if self._cast is None or a.dtype == self._cast:
            return a
        b = a.astype(self._cast)
        if self._cast.itemsize < a.dtype.itemsize:
            over = np.isinf(b) & np.isfinite(a)
            if over.any():
                r, c, k = np.unravel_index(int(np.argmax(over)), over.shape)
                raise LumxError("%s: row %d, column %d: %g overflows float32"
                                % (self.name, ri[r], ci[c], a[r, c, k]))
        return b

    def _get_stored(self, ri, ci, rr, cr):
        h = self._h
        if self._lmx is None:
            if self._rad is not None:
                return self._rad.get(ri, ci)
            if rr is not None and cr is not None:
                return np.array(self._data[rr[0]:rr[1], cr[0]:cr[1]], dtype=h.dtype)
            return self._data[np.ix_(ri, ci)].astype(h.dtype)
        r = self._lmx
        tr, tc = r.tile_rows, r.tile_cols
        out = np.empty((len(ri), len(ci), h.ncomp), h.dtype)
        if not len(ri) or not len(ci):
            return out
        ti, tj = ri // tr, ci // tc
        need_i, need_j = np.unique(ti), np.unique(tj)
        keys = [(int(i), int(j)) for i in need_i for j in need_j]
        if rr is not None and cr is not None:
            for i, j, a in r.load_tiles(keys):
                r0, c0 = max(rr[0], i * tr), max(cr[0], j * tc)
                r1, c1 = min(rr[1], i * tr + a.shape[0]), min(cr[1], j * tc + a.shape[1])
                out[r0 - rr[0]:r1 - rr[0], c0 - cr[0]:c1 - cr[0]] = \
                    a[r0 - i * tr:r1 - i * tr, c0 - j * tc:c1 - j * tc]
            return out
        rpos = {int(i): np.nonzero(ti == i)[0] for i in need_i}
        cpos = {int(j): np.nonzero(tj == j)[0] for j in need_j}
        for i, j, a in r.load_tiles(keys):
            pr, pc = rpos[i], cpos[j]
            out[np.ix_(pr, pc)] = a[np.ix_(ri[pr] - i * tr, ci[pc] - j * tc)]
        return out

    def read(self, rows=None, cols=None):
        """Rows x columns (ints, slices, index or boolean arrays; None = all)
        as an array of (nr, nc) for one component, else (nr, nc, ncomp)."""
        ri, _, rr = _index(rows, self.nrows, "row")
        ci, _, cr = _index(cols, self.ncols, "column")
        a = self._get(ri, ci, rr, cr)
        return a[:, :, 0] if self.ncomp == 1 else a

    def __getitem__(self, key):
        if not isinstance(key, tuple):
            key = (key,)
        if any(k is Ellipsis or k is np.newaxis for k in key):
            raise IndexError("lumx.Matrix takes ints, slices and index arrays (no ... or None)")
        if len(key) > len(self.shape):
            raise IndexError("too many indices for a matrix of shape %s" % (self.shape,))
        key = key + (slice(None),) * (3 - len(key))
        ri, rdrop, rr = _index(key[0], self.nrows, "row")
        ci, cdrop, cr = _index(key[1], self.ncols, "column")
        a = self._get(ri, ci, rr, cr)
        return a[(0 if rdrop else slice(None), 0 if cdrop else slice(None),
                  0 if self.ncomp == 1 else key[2])]

    def __array__(self, dtype=None, copy=None):
        a = self.read()
        return a if dtype is None else a.astype(dtype)

    def close(self):
        if self._own is not None:
            self._own.close()
            self._own = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def info(self):
        """A summary like `lumx info`."""
        lines = ["file:        %s" % self.name, "format:      %s" % self.format,
                 "dimensions:  %s x %d x %d (rows x columns x components)"
                 % (self.nrows, self.ncols, self.ncomp),
                 "element:     %s" % ("float64" if self.dtype.itemsize == 8 else "float32"),
                 "rows:        %s" % self.rows.descriptor, "columns:     %s" % self.cols.descriptor,
                 "units:       %s" % self.units, "components:  %s" % self.components]
        lines += ["history:     %s" % hl for hl in self.history]
        return "\n".join(lines)


def open(source, dtype=None):  # noqa: A001 -- lumx.open, as io.open and gzip.open
    """Open a matrix: an LMX file, a Radiance matrix (ascii, float, double)
    or a .npy file, detected by content.  source is a path, '-' (standard
    input) or a binary file object.  dtype (np.float32 or np.float64)
    converts the values read (as `lumx --dtype`).  Returns a Matrix."""
    return Matrix(source, dtype)


def load(source, dtype=None):
    """The whole matrix as an ndarray: (rows, cols) for one component, else
    (rows, cols, components)."""
    with Matrix(source, dtype) as m:
        return m.read()
