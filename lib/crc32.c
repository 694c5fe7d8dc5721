/* CRC-32 (zlib's, the IEEE polynomial) over buffers of any size: the one
 * checksum of the heightmap, weights and dataset formats. */
#include "internal.h"

#include <zlib.h>

uint32_t trav_crc32(uint32_t crc, const void *data, size_t n)
{
    const unsigned char *p = data;
    /* zlib's crc32 takes a uInt length: feed it in pieces. */
    while (n > 0) {
        uInt k = n > (1u << 30) ? (1u << 30) : (uInt)n;
        crc = (uint32_t)crc32(crc, p, k);
        p += k;
        n -= k;
    }
    return crc;
}
