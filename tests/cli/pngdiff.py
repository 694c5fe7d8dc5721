"""Compare two 8-bit PNGs pixel by pixel (no numpy or PIL needed), for the CLI
tests:  python3 tests/cli/pngdiff.py A.png B.png [TOL]  prints the number of
pixels whose channels differ by more than TOL (default 0) and the count of
pixels; exit 2 when the sizes or formats differ."""
import struct
import sys
import zlib

CHANNELS = {0: 1, 2: 3, 4: 2, 6: 4}


def read_png(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path + ": not a PNG"
    pos, idat, hdr = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            hdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    w, h, depth, ctype, _, _, interlace = hdr
    assert depth == 8 and interlace == 0 and ctype in CHANNELS, path + ": unsupported PNG"
    bpp = CHANNELS[ctype]
    raw, stride, rows, prev = zlib.decompress(idat), w * bpp, [], bytearray(w * bpp)
    for j in range(h):
        f, line = raw[j * (stride + 1)], bytearray(raw[j * (stride + 1) + 1:(j + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, bpp, rows


def main():
    tol = int(sys.argv[3]) if len(sys.argv) > 3 else 0
    (wa, ha, ca, ra), (wb, hb, cb, rb) = read_png(sys.argv[1]), read_png(sys.argv[2])
    if (wa, ha, ca) != (wb, hb, cb):
        print("sizes differ: %dx%dx%d, %dx%dx%d" % (wa, ha, ca, wb, hb, cb))
        sys.exit(2)
    bad = sum(1 for y in range(ha) for x in range(wa)
              if max(abs(ra[y][x * ca + k] - rb[y][x * ca + k]) for k in range(ca)) > tol)
    print(bad, wa * ha)


if __name__ == "__main__":
    main()
