#!/usr/bin/env python3
"""Mean LDR-FLIP of PNG pairs, through NVIDIA's reference implementation (docs/algorithms.md §13.1).

    flip_metric.py REF.png TEST.png [REF2.png TEST2.png ...]
    flip_metric.py --version

Prints one JSON object on stdout:

    {"flip_evaluator": "1.7", "mean_flip": [m1, m2, ...]}

one mean per pair, in the order given, the reference first in each pair (`--version`: the
object without "mean_flip", to check that the package can be imported). The images are 8-bit
sRGB previews (what `peakcast` writes as PNG); flip_evaluator's own loader reads them and
LDR-FLIP is evaluated with its defaults (67 pixels per degree, sRGB inputs). Nothing else is
written on stdout: messages of the package's native code go to stderr.

Exit codes: 0 ok; 2 bad input (an odd number of paths, a file that is missing, unreadable or
not a PNG, two images of a pair that differ in size): one line on stderr naming the file;
3 numpy or flip_evaluator cannot be imported (scripts/install-deps.sh installs them into
/opt/peakcast/venv); 1 anything else.

Python 3.11, the standard library, numpy and flip-evaluator (PyPI, version 1.7) only.
"""

import json
import os
import struct
import sys
import zlib

EXIT_BAD_INPUT = 2
EXIT_NOT_INSTALLED = 3
NOT_INSTALLED = ("flip_metric: the Python package flip-evaluator is not installed "
                 "(scripts/install-deps.sh installs it into /opt/peakcast/venv)")

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
# Samples per pixel of each PNG colour type (grey, RGB, palette, grey + alpha, RGBA).
PNG_CHANNELS = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}


class BadInput(Exception):
    """A file the caller named cannot be used; the message names it."""


def png_size(path):
    """(width, height) of the PNG at `path`, after checking it is complete and intact.

    The package's native loader ends the process on a file it cannot decode, so every
    structural check is made here first: the signature, each chunk's CRC, the header, and the
    image data inflating to the size the header implies (non-interlaced images).
    """
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise BadInput(f"{path}: cannot read: {e.strerror or e}") from None
    if not data.startswith(PNG_SIGNATURE):
        raise BadInput(f"{path}: not a PNG file (no PNG signature)")
    pos, header, idat, ended = len(PNG_SIGNATURE), None, [], False
    while pos + 12 <= len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if len(body) != length or pos + 12 + length > len(data):
            raise BadInput(f"{path}: truncated PNG (chunk {kind!r} at byte {pos})")
        (crc,) = struct.unpack(">I", data[pos + 8 + length:pos + 12 + length])
        if zlib.crc32(kind + body) & 0xFFFFFFFF != crc:
            raise BadInput(f"{path}: corrupt PNG (bad CRC of chunk {kind!r} at byte {pos})")
        if kind == b"IHDR" and length == 13:
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            ended = True
            break
        pos += 12 + length
    if header is None or not ended or not idat:
        raise BadInput(f"{path}: truncated PNG (no IHDR, IDAT or IEND chunk)")
    width, height, depth, colour, _, _, interlace = header
    if width == 0 or height == 0 or colour not in PNG_CHANNELS or depth not in (1, 2, 4, 8, 16):
        raise BadInput(f"{path}: unsupported PNG header ({width}x{height}, depth {depth}, colour type {colour})")
    try:
        raw = zlib.decompress(b"".join(idat))
    except zlib.error as e:
        raise BadInput(f"{path}: corrupt PNG image data ({e})") from None
    if interlace == 0:
        row = 1 + (width * PNG_CHANNELS[colour] * depth + 7) // 8
        if len(raw) != height * row:
            raise BadInput(f"{path}: corrupt PNG image data ({len(raw)} bytes, {height * row} expected)")
    return width, height


def main(argv):
    paths = argv[1:]
    version_only = paths == ["--version"]
    if not version_only and (not paths or len(paths) % 2):
        print(f"flip_metric: expected pairs of PNG paths (reference, test), got {len(paths)} path(s)",
              file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        import importlib.metadata
        import numpy  # noqa: F401  (flip_evaluator's arrays)
        import flip_evaluator as flip
        version = importlib.metadata.version("flip-evaluator")
    except Exception:  # ImportError, or a package whose metadata is missing
        print(NOT_INSTALLED, file=sys.stderr)
        return EXIT_NOT_INSTALLED
    if version_only:
        print(json.dumps({"flip_evaluator": version}))
        return 0
    try:
        sizes = [png_size(p) for p in paths]
        for i in range(0, len(paths), 2):
            if sizes[i] != sizes[i + 1]:
                (rw, rh), (tw, th) = sizes[i], sizes[i + 1]
                raise BadInput(f"{paths[i + 1]}: is {tw}x{th}, its reference {paths[i]} is {rw}x{rh}")
    except BadInput as e:
        print(f"flip_metric: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT

    # The native code prints its own messages on stdout: send them to stderr while it runs,
    # so stdout carries the JSON alone.
    sys.stdout.flush()
    out = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)
    means = []
    for i in range(0, len(paths), 2):
        reference, test = flip.load(paths[i]), flip.load(paths[i + 1])
        _, mean, _ = flip.evaluate(reference, test, "LDR", applyMagma=False)
        means.append(float(mean))
    out.write(json.dumps({"flip_evaluator": version, "mean_flip": means}) + "\n")
    out.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
