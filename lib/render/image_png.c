/* PNG encoder on zlib: IHDR, one IDAT, IEND; 8-bit grey / RGB / RGBA chosen
 * from the pixels; the row filter picked per row (libpng's heuristic). */
#include "image_internal.h"
#include "internal.h"
#include "trav/outfile.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <zlib.h>

/* Channels needed: 1 grey, 2 grey + alpha, 3 RGB, 4 RGBA. */
static int png_channels(const trav_render_image *img, int *color_type)
{
    size_t n = (size_t)img->w * img->h;
    int grey = 1, opaque = 1;
    const uint8_t *p = img->px;
    for (size_t k = 0; k < n && (grey || opaque); k++, p += 4) {
        if (p[0] != p[1] || p[1] != p[2])
            grey = 0;
        if (p[3] != 255)
            opaque = 0;
    }
    if (grey) {
        *color_type = opaque ? 0 : 4;
        return opaque ? 1 : 2;
    }
    *color_type = opaque ? 2 : 6;
    return opaque ? 3 : 4;
}

static size_t raw_size(const trav_render_image *img, int ch)
{
    return (size_t)img->h * (1 + (size_t)img->w * ch);
}

/* 8 signature + IHDR 25 + IDAT 12 + IEND 12. */
#define PNG_OVERHEAD 57

size_t trav_render_image_png_bound(const trav_render_image *img)
{
    if (!img)
        return 0;
    size_t raw = raw_size(img, 4);
    /* zlib's compressBound plus generous slack for stored blocks. */
    return PNG_OVERHEAD + raw + (raw >> 8) + (raw >> 12) + 1024;
}

static void put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v >> 24);
    p[1] = (uint8_t)(v >> 16);
    p[2] = (uint8_t)(v >> 8);
    p[3] = (uint8_t)v;
}

/* Finish a chunk whose length field is at p and data of len bytes follows
 * the 4-byte type: write the length and the CRC over type + data. */
static size_t finish_chunk(uint8_t *p, size_t len)
{
    put_u32(p, (uint32_t)len);
    uLong crc = crc32(0L, Z_NULL, 0);
    /* crc32 takes uInt lengths: feed large IDATs in pieces. */
    const uint8_t *q = p + 4;
    size_t left = len + 4;
    while (left) {
        uInt k = left > (1u << 30) ? (1u << 30) : (uInt)left;
        crc = crc32(crc, q, k);
        q += k;
        left -= k;
    }
    put_u32(p + 8 + len, (uint32_t)crc);
    return 12 + len;
}

static int paeth(int a, int b, int c)
{
    int p = a + b - c, pa = abs(p - a), pb = abs(p - b), pc = abs(p - c);
    if (pa <= pb && pa <= pc)
        return a;
    return pb <= pc ? b : c;
}

/* Filter `cur` (n bytes, bpp bytes per pixel, previous row `prev`) with
 * filter type f into out[1 + n]. Returns the sum of |signed bytes|. */
static unsigned long filter_row(int f, const uint8_t *cur, const uint8_t *prev, size_t n,
                                int bpp, uint8_t *out)
{
    unsigned long sum = 0;
    out[0] = (uint8_t)f;
    for (size_t i = 0; i < n; i++) {
        int a = i >= (size_t)bpp ? cur[i - bpp] : 0;
        int b = prev[i];
        int c = i >= (size_t)bpp ? prev[i - bpp] : 0;
        int x = cur[i], v;
        switch (f) {
        case 0: v = x; break;
        case 1: v = x - a; break;
        case 2: v = x - b; break;
        case 3: v = x - ((a + b) >> 1); break;
        default: v = x - paeth(a, b, c); break;
        }
        uint8_t byte = (uint8_t)v;
        out[1 + i] = byte;
        sum += byte < 128 ? byte : 256 - byte;
    }
    return sum;
}

trav_status trav_render_image_encode_png(const trav_render_image *img, uint8_t *buf, size_t cap,
                                         size_t *len, trav_error *err)
{
    if (!img || !buf || !len)
        return trav_error_set(err, TRAV_E_INVALID, "png: NULL argument");
    *len = 0;
    if (cap < PNG_OVERHEAD + 16)
        return trav_error_set(err, TRAV_E_BUFSIZE, "png: buffer of %zu bytes is too small", cap);
    int color_type;
    int ch = png_channels(img, &color_type);
    size_t rowlen = (size_t)img->w * ch;

    static const uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    memcpy(buf, sig, 8);
    uint8_t *p = buf + 8;
    memcpy(p + 4, "IHDR", 4);
    put_u32(p + 8, (uint32_t)img->w);
    put_u32(p + 12, (uint32_t)img->h);
    p[16] = 8;                   /* bit depth */
    p[17] = (uint8_t)color_type; /* 0 grey, 2 RGB, 4 grey+alpha, 6 RGBA */
    p[18] = 0;                   /* deflate */
    p[19] = 0;                   /* adaptive filtering */
    p[20] = 0;                   /* no interlace */
    p += finish_chunk(p, 13);

    uint8_t *idat = p;
    memcpy(idat + 4, "IDAT", 4);
    uint8_t *zout = idat + 8;
    size_t zcap = cap - (size_t)(zout - buf) - 4 /* IDAT crc */ - 12 /* IEND */;

    /* Scratch: current and previous row in PNG channel layout, five
     * candidate filtered rows. */
    uint8_t *scratch = malloc(2 * rowlen + 5 * (rowlen + 1));
    if (!scratch)
        return trav_error_set(err, TRAV_E_NOMEM, "png: out of memory");
    uint8_t *cur = scratch, *prev = scratch + rowlen, *cand = scratch + 2 * rowlen;
    memset(prev, 0, rowlen);

    z_stream zs;
    memset(&zs, 0, sizeof zs);
    /* Z_FILTERED (libpng's choice for filtered rows) at level 4: on a
     * 1001 x 1001 map it is 3x faster than level 6 for 8 % more bytes. */
    if (deflateInit2(&zs, 4, Z_DEFLATED, 15, 8, Z_FILTERED) != Z_OK) {
        free(scratch);
        return trav_error_set(err, TRAV_E_NOMEM, "png: deflateInit failed");
    }
    size_t produced = 0;
    trav_status st = TRAV_OK;
    for (int y = 0; y < img->h && st == TRAV_OK; y++) {
        const uint8_t *src = img->px + 4 * (size_t)y * img->w;
        for (int x = 0; x < img->w; x++) {
            const uint8_t *s = src + 4 * x;
            uint8_t *d = cur + (size_t)x * ch;
            switch (ch) {
            case 1: d[0] = s[0]; break;
            case 2: d[0] = s[0]; d[1] = s[3]; break;
            case 3: d[0] = s[0]; d[1] = s[1]; d[2] = s[2]; break;
            default: memcpy(d, s, 4); break;
            }
        }
        int best = 0;
        unsigned long best_sum = (unsigned long)-1;
        for (int f = 0; f < 5; f++) {
            unsigned long s = filter_row(f, cur, prev, rowlen, ch, cand + f * (rowlen + 1));
            if (s < best_sum) {
                best_sum = s;
                best = f;
            }
        }
        zs.next_in = cand + best * (rowlen + 1);
        size_t in_left = rowlen + 1;
        int last = y == img->h - 1;
        /* Feed in uInt-sized pieces; output goes straight into buf. */
        for (;;) {
            uInt in_now = in_left > (1u << 30) ? (1u << 30) : (uInt)in_left;
            zs.avail_in = in_now;
            size_t out_left = zcap - produced;
            uInt out_now = out_left > (1u << 30) ? (1u << 30) : (uInt)out_left;
            zs.next_out = zout + produced;
            zs.avail_out = out_now;
            int flush = (last && in_now == in_left) ? Z_FINISH : Z_NO_FLUSH;
            int zr = deflate(&zs, flush);
            produced += out_now - zs.avail_out;
            in_left -= in_now - zs.avail_in;
            if (zr == Z_STREAM_END)
                break;
            if (zr != Z_OK && zr != Z_BUF_ERROR) {
                st = trav_error_set(err, TRAV_E_INTERNAL, "png: deflate error %d", zr);
                break;
            }
            if (in_left == 0 && flush == Z_NO_FLUSH)
                break;
            if (zs.avail_out == 0 && produced >= zcap) {
                st = trav_error_set(err, TRAV_E_BUFSIZE,
                                    "png: buffer of %zu bytes is too small", cap);
                break;
            }
        }
        uint8_t *t = prev;
        prev = cur;
        cur = t;
    }
    deflateEnd(&zs);
    free(scratch);
    if (st != TRAV_OK)
        return st;
    if (produced > 0x7fffffffu)
        return trav_error_set(err, TRAV_E_INVALID, "png: image data exceeds 2 GiB");
    p = idat + finish_chunk(idat, produced);
    memcpy(p + 4, "IEND", 4);
    p += finish_chunk(p, 0);
    *len = (size_t)(p - buf);
    return TRAV_OK;
}

trav_status trav_render_image_write_png(const trav_render_image *img, const char *path,
                                        trav_error *err)
{
    if (!img || !path || !*path)
        return trav_error_set(err, TRAV_E_INVALID, "png: NULL image or empty path");
    size_t cap = trav_render_image_png_bound(img), len = 0;
    uint8_t *buf = malloc(cap);
    if (!buf)
        return trav_error_set(err, TRAV_E_NOMEM, "png: out of memory for %zu bytes", cap);
    trav_status st = trav_render_image_encode_png(img, buf, cap, &len, err);
    if (st != TRAV_OK) {
        free(buf);
        return st;
    }
    trav_outfile *of;
    if ((st = trav_outfile_begin(path, NULL, &of, err))) {
        free(buf);
        return st;
    }
    FILE *f = fopen(trav_outfile_tmp(of), "wb");
    if (!f) {
        int e = errno;
        free(buf);
        trav_outfile_abort(of);
        return trav_error_set(err, TRAV_E_IO, "%s: cannot create: %s", path, strerror(e));
    }
    size_t wrote = fwrite(buf, 1, len, f);
    int e = errno;
    int bad = wrote != len;
    if (fclose(f) != 0 && !bad) {
        bad = 1;
        e = errno;
    }
    free(buf);
    if (bad) {
        trav_outfile_abort(of);
        return trav_error_set(err, TRAV_E_IO, "%s: write failed: %s", path, strerror(e));
    }
    return trav_outfile_commit(of, err);
}
