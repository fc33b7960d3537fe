#!/usr/bin/env python3
"""pngz.py -- recompress PNG files in place with zlib level 9 (python3's own zlib).

ipsim's plotter writes stored (uncompressed) deflate blocks so that the product needs
no compression library; the figures committed to the repository are recompressed by
this script (about 40x smaller).  Usage: python3 pngz.py file.png ..."""
import struct
import sys
import zlib


def chunks(data):
    pos = 8
    while pos < len(data):
        n, = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        yield kind, data[pos + 8:pos + 8 + n]
        pos += 12 + n


def chunk(kind, body):
    crc = zlib.crc32(kind + body) & 0xFFFFFFFF
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", crc)


for path in sys.argv[1:]:
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit(f"{path}: not a PNG")
    out, idat = [data[:8]], b""
    for kind, body in chunks(data):
        if kind == b"IDAT":
            idat += body
            continue
        if kind == b"IEND":
            out.append(chunk(b"IDAT", zlib.compress(zlib.decompress(idat), 9)))
        out.append(chunk(kind, body))
    open(path, "wb").write(b"".join(out))
