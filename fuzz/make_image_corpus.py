#!/usr/bin/env python3
"""Writes the tiny seed images of fuzz/corpus/image/ (a few hundred bytes each).

Each file is one fuzz_image input: byte 0 selects the reader (0 .exr, 1 .hdr, 2 .pfm, 3 .png,
see fuzz/fuzz_image.cpp), the rest is the image file, written here by hand from the format
specifications so that every reader's main paths are seeded: EXR scanline float/half without
compression, Radiance flat and new-style RLE scanlines, PFM RGB/grey in both byte orders, PNG
8-bit RGB and 16-bit grey. Run from anywhere: python3 fuzz/make_image_corpus.py
"""
import os
import struct
import zlib

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus", "image")


def exr(w, h, pixel_type, channels=("B", "G", "R")):
    """Uncompressed scanline OpenEXR; pixel_type 1 = half, 2 = float."""
    def attr(name, typ, data):
        return name.encode() + b"\0" + typ.encode() + b"\0" + struct.pack("<i", len(data)) + data
    chl = b"".join(c.encode() + b"\0" + struct.pack("<iB3xii", pixel_type, 0, 1, 1)
                   for c in sorted(channels)) + b"\0"
    box = struct.pack("<iiii", 0, 0, w - 1, h - 1)
    hdr = (struct.pack("<ii", 20000630, 2) + attr("channels", "chlist", chl) +
           attr("compression", "compression", b"\0") + attr("dataWindow", "box2i", box) +
           attr("displayWindow", "box2i", box) + attr("lineOrder", "lineOrder", b"\0") +
           attr("pixelAspectRatio", "float", struct.pack("<f", 1.0)) +
           attr("screenWindowCenter", "v2f", struct.pack("<ff", 0, 0)) +
           attr("screenWindowWidth", "float", struct.pack("<f", 1.0)) + b"\0")
    size = 2 if pixel_type == 1 else 4
    fmt = "<e" if pixel_type == 1 else "<f"
    blocks = []
    for y in range(h):
        data = b""
        for ci, _ in enumerate(sorted(channels)):
            for x in range(w):
                data += struct.pack(fmt, 0.25 * (x + 1) + 0.5 * y + 0.125 * ci)
        assert len(data) == size * w * len(channels)
        blocks.append(struct.pack("<ii", y, len(data)) + data)
    table_start = len(hdr)
    offsets, pos = [], table_start + 8 * h
    for b in blocks:
        offsets.append(pos)
        pos += len(b)
    return hdr + b"".join(struct.pack("<Q", o) for o in offsets) + b"".join(blocks)


def hdr_flat(w, h):
    head = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=1.0\n\n-Y %d +X %d\n" % (h, w)
    px = b"".join(bytes([128 + x * 10, 64, 32 + y, 129]) for y in range(h) for x in range(w))
    return head + px


def hdr_rle(w, h):
    """New-style RLE: 2 2 hi lo per scanline, then each channel as runs / literals."""
    head = b"#?RGBE\nFORMAT=32-bit_rle_rgbe\n\n+Y %d +X %d\n" % (h, w)
    body = b""
    for y in range(h):
        body += bytes([2, 2, w >> 8, w & 255])
        for c in range(4):
            if c == 3:
                body += bytes([128 + w, 130])          # run of w identical exponents
            else:
                vals = bytes([(40 * c + 7 * x + y) % 256 for x in range(w)])
                body += bytes([w]) + vals                # literal of w bytes
    return head + body


def pfm(w, h, grey, little):
    head = (b"Pf" if grey else b"PF") + b"\n%d %d\n%s\n" % (w, h, b"-1.0" if little else b"1.0")
    fmt = ("<" if little else ">") + "f"
    n = w * h * (1 if grey else 3)
    return head + b"".join(struct.pack(fmt, 0.1 * i) for i in range(n))


def png(w, h, grey16):
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    if grey16:
        ihdr = struct.pack(">IIBBBBB", w, h, 16, 0, 0, 0, 0)
        rows = b"".join(b"\0" + b"".join(struct.pack(">H", 4000 * (x + y)) for x in range(w))
                        for y in range(h))
    else:
        ihdr = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)
        rows = b"".join(b"\0" + b"".join(bytes([60 * x, 80 * y, 200]) for x in range(w))
                        for y in range(h))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(rows)) +
            chunk(b"IEND", b""))


def main():
    os.makedirs(OUT, exist_ok=True)
    seeds = {
        "exr_float_3x2": (0, exr(3, 2, 2)),
        "exr_half_2x2": (0, exr(2, 2, 1)),
        "exr_grey_y_2x1": (0, exr(2, 1, 2, channels=("Y",))),
        "hdr_flat_3x2": (1, hdr_flat(3, 2)),
        "hdr_rle_9x2": (1, hdr_rle(9, 2)),
        "pfm_rgb_le_2x2": (2, pfm(2, 2, False, True)),
        "pfm_grey_be_3x1": (2, pfm(3, 1, True, False)),
        "png_rgb8_3x2": (3, png(3, 2, False)),
        "png_grey16_2x2": (3, png(2, 2, True)),
    }
    for name, (sel, data) in seeds.items():
        with open(os.path.join(OUT, name), "wb") as f:
            f.write(bytes([sel]) + data)
    print("wrote %d seeds to %s" % (len(seeds), OUT))


if __name__ == "__main__":
    main()
