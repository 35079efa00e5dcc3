/* SPDX-License-Identifier: MIT */
/* LMX record layouts and the tile codec (formats/lmx.md).  Internal. */
#ifndef FMT_LMX_H
#define FMT_LMX_H

#include <zstd.h>

#include "../src/common/lumx_internal.h"

#define LMX_MAGIC "\x89LMX\r\n\x1a\n"
#define LMX_END_MAGIC "\x89LMXEND\n"
#define LMX_HDR_FIXED 56u   /* header bytes before the metadata (§3) */
#define LMX_TILE_HDR 40u    /* §5 */
#define LMX_INDEX_FIXED 16u /* §6, before the offsets */
#define LMX_END_SIZE 48u    /* §7 */
#define LMX_MAX_META (16u << 20)
#define LMX_MAX_TILE (UINT64_C(256) << 20)

enum { LMX_CODEC_ZERO = 0, LMX_CODEC_RAW = 1, LMX_CODEC_ZSTD = 2 };

typedef struct lmx_tile_hdr {
    uint8_t codec;
    uint32_t i, j, rows, cols;
    uint64_t plen;
    uint64_t sum;
} lmx_tile_hdr;

/* Byte shuffle of n elements of es bytes (host order in, little-endian byte
 * planes out) and its inverse. */
void lmx_shuffle(uint8_t *restrict dst, const uint8_t *restrict src, size_t n, size_t es);
void lmx_unshuffle(uint8_t *restrict dst, const uint8_t *restrict src, size_t n, size_t es);

void lmx_tile_hdr_pack(uint8_t out[LMX_TILE_HDR], const lmx_tile_hdr *t);
/* Check tag and reserved bytes; fill t.  Messages name the tile expected at
 * this place, (ei, ej), and its byte offset (the record's own i, j may be
 * what is corrupt). */
/* The header record of a file (formats/lmx.md §3) with its checksum; *out is
 * malloc'd.  unknown_rows: a stream whose row count comes at its end. */
int lmx_header_record(const lumx_header *h, int unknown_rows, uint8_t **out, size_t *len);
int lmx_tile_hdr_parse(const uint8_t in[LMX_TILE_HDR], lmx_tile_hdr *t, const char *name,
                       uint64_t off, uint64_t ei, uint64_t ej);
uint64_t lmx_tile_sum(const uint8_t hdr[LMX_TILE_HDR], const void *payload, size_t plen);

/* Encode a tile whose shuffled bytes are in `shuf` (raw bytes S, element size
 * es) into rec (LMX_TILE_HDR + payload).  `zero` = the tile is all zero bits.
 * rec must hold LMX_TILE_HDR + ZSTD_compressBound(S).  *reclen gets the record
 * length.  Fills the header, computes the checksum. */
int lmx_tile_encode(lmx_tile_hdr *t, int zero, const uint8_t *shuf, size_t S, size_t es, int level,
                    ZSTD_CCtx *cctx, uint8_t *rec, size_t *reclen);

/* Verify checksum and decode a tile record (header already parsed into t,
 * payload follows) into dst (S bytes, host order). */
int lmx_tile_decode(const lmx_tile_hdr *t, const uint8_t *hdr, const uint8_t *payload, size_t S,
                    size_t es, ZSTD_DCtx *dctx, uint8_t *scratch, void *dst, const char *name,
                    uint64_t off);

#endif
