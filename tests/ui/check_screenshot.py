"""Checks a burrow --screenshot PNG: size as asked, and a 3D view with drawn content;
or, with `view FRACTION`, that a view's own screenshot has that fraction of drawn pixels.

The view is the largest region right of the project dock; grains are sand-coloured, the
background is a blue-grey gradient, so "drawn" means many warm pixels (red > blue + 40).
"""
import sys
import zlib
import struct


def read_png_rgb(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, width, height, colour = 8, b"", 0, 0, 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            assert depth == 8, "expected 8-bit PNG"
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    channels = {2: 3, 6: 4}[colour]
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b = prev[i]
            c = prev[i - channels] if i >= channels else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
    return width, height, channels, rows


def drawn_view(path, minimum_fraction):
    """A view's own screenshot: enough pixels that differ from its background corner."""
    w, h, ch, rows = read_png_rgb(path)
    corner = rows[h // 2][2 * ch:2 * ch + 3] if w > 4 else rows[0][0:3]
    drawn = total = 0
    for y in range(0, h, 3):
        row = rows[y]
        for x in range(0, w, 3):
            total += 1
            if sum(abs(row[x * ch + k] - corner[k]) for k in range(3)) > 40:
                drawn += 1
    print(f"{drawn} of {total} sampled pixels differ from the background ({w}x{h})")
    return 0 if drawn >= minimum_fraction * total else 1


def main():
    if sys.argv[2] == "view":
        return drawn_view(sys.argv[1], float(sys.argv[3]))
    path, want_w, want_h = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    w, h, ch, rows = read_png_rgb(path)
    if (w, h) != (want_w, want_h):
        print(f"size {w}x{h}, expected {want_w}x{want_h}")
        return 1
    warm = 0
    for y in range(h // 4, 3 * h // 4, 2):
        row = rows[y]
        for x in range(w // 3, w - 10, 2):
            r, g, b = row[x * ch], row[x * ch + 1], row[x * ch + 2]
            if r > b + 40:
                warm += 1
    print(f"{warm} sand-coloured pixels sampled in the view")
    return 0 if warm > 500 else 1


sys.exit(main())
