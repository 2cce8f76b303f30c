#!/usr/bin/env python3
"""PNG statistics with the standard library alone, for the shell tests.

pngstat.py A          "W H MEAN" of an 8-bit RGB(A) PNG (mean over every byte)
pngstat.py A B        the fraction of bytes that differ (1.0 for other sizes)
pngstat.py --max-diff A B   the largest difference of one byte (255 for other sizes)
"""
import struct, sys, zlib
def read(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path + ": not a PNG"
    pos, idat = 8, b""
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR": w, h, depth, color = struct.unpack(">IIBB", body[:10])
        if kind == b"IDAT": idat += body
        pos += 12 + n
    assert depth == 8 and color in (2, 6), path + ": expected 8-bit RGB or RGBA"
    bpp = 3 if color == 2 else 4
    raw, stride, rows, prev = zlib.decompress(idat), w * bpp, [], bytearray(w * bpp)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c; pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line)); prev = line
    return w, h, b"".join(rows)
if len(sys.argv) == 2:
    w, h, px = read(sys.argv[1]); print(w, h, sum(px) / len(px))
elif sys.argv[1] == "--max-diff":
    (w1, h1, a), (w2, h2, b) = read(sys.argv[2]), read(sys.argv[3])
    print(255 if (w1, h1) != (w2, h2) else max(abs(x - y) for x, y in zip(a, b)))
else:
    (w1, h1, a), (w2, h2, b) = read(sys.argv[1]), read(sys.argv[2])
    print(1.0 if (w1, h1) != (w2, h2) else sum(x != y for x, y in zip(a, b)) / len(a))
