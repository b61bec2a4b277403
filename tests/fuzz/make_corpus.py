#!/usr/bin/env python3
"""Regenerates the seed corpora under tests/fuzz/corpus/<target>/ and the JSON dictionary
tests/fuzz/peakcast.dict (tests/fuzz/README.md).

Seeds come from the scenes the repository ships (eval/conformance/scenes, eval/scenes,
eval/peers/scenes, eval/sweeps), shrunk to fit the fuzz-only size guard (fuzz_common.h), plus
malformed variants: truncated, wrong types, huge dims, NaN strings, unknown keys. Run from
anywhere; needs oiiotool (openimageio-tools) for the TF-image seeds. Deterministic: the same
repository gives the same files.
"""
import copy
import glob
import hashlib
import json
import os
import re
import shutil
import struct
import subprocess
import tempfile
import zlib

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
OUT = os.path.join(ROOT, "tests", "fuzz", "corpus")
MAX_DIM = 20  # per axis in the seeds: cheap to generate, far below the guard


def compact(doc):
    return json.dumps(doc, separators=(",", ":"), sort_keys=False)


class Corpus:
    def __init__(self, name):
        self.dir = os.path.join(OUT, name)
        shutil.rmtree(self.dir, ignore_errors=True)
        os.makedirs(self.dir)
        self.seen = set()

    def add(self, label, data):
        if isinstance(data, str):
            data = data.encode()
        h = hashlib.sha1(data).hexdigest()[:10]
        if h in self.seen:
            return
        self.seen.add(h)
        safe = re.sub(r"[^a-z0-9_]+", "_", label.lower()).strip("_")[:48]
        with open(os.path.join(self.dir, f"{safe}_{h}"), "wb") as f:
            f.write(data)


def shrink(doc):
    """Caps volume dims, camera size and TF resolutions so a seed passes the guard."""
    doc = copy.deepcopy(doc)

    def walk(j):
        if isinstance(j, dict):
            for k, v in list(j.items()):
                if k == "dims" and isinstance(v, list):
                    j[k] = [min(int(x), MAX_DIM) if isinstance(x, (int, float)) else x for x in v]
                elif k == "size" and isinstance(v, list):
                    j[k] = [4, 4]
                elif k in ("resolution", "effective_resolution", "rasterize", "tf_res", "table_resolution") \
                        and isinstance(v, (int, float)) and not isinstance(v, bool):
                    j[k] = min(int(v), 32)
                elif k == "file" and isinstance(v, str) and j.get("type") == "image":
                    j[k] = "tf1.png"
                elif k == "file" and isinstance(v, str) and j.get("type") == "paraview":
                    j[k] = "preset.json"
                elif k == "file" and isinstance(v, str):
                    j[k] = "vol.json"
                else:
                    walk(v)
            if "generator" in j and isinstance(j["generator"], str) and "dims" not in j and "preset" in j:
                j.pop("preset")
                j["dims"] = [16, 16, 16]
            elif "generator" in j and j.get("generator") not in ("marschner-lobb", "ramp", "sphere") \
                    and "dims" not in j and "fields" not in j:
                j["dims"] = [16, 16, 16]
        elif isinstance(j, list):
            for x in j:
                walk(x)

    walk(doc)
    return doc


def variants(doc):
    """Malformed versions of a valid document: (label, text)."""
    text = compact(doc)
    out = [("truncated", text[: len(text) // 2]), ("unknown_key", compact({**doc, "colour": 1}))]
    if isinstance(doc, dict):
        for k in list(doc)[:6]:
            d = copy.deepcopy(doc)
            d[k] = "NaN"
            out.append((f"nan_string_{k}", compact(d)))
            d[k] = [1e308, -1e308]
            out.append((f"wrong_type_{k}", compact(d)))
            d = copy.deepcopy(doc)
            del d[k]
            out.append((f"missing_{k}", compact(d)))
    return out


def shipped_scenes():
    files = sorted(glob.glob(os.path.join(ROOT, "eval", "conformance", "scenes", "*.json")) +
                   glob.glob(os.path.join(ROOT, "eval", "scenes", "*.json")) +
                   glob.glob(os.path.join(ROOT, "eval", "peers", "scenes", "*.json")))
    scenes = []
    for f in files:
        with open(f) as fh:
            doc = json.load(fh)
        if isinstance(doc, dict) and doc.get("peakcast") == 1:
            scenes.append((os.path.splitext(os.path.basename(f))[0], shrink(doc)))
    return scenes


def scene_corpus(scenes):
    c = Corpus("scene")
    for name, doc in scenes:
        c.add(name, compact(doc))
    # Malformed variants of a few representative scenes only (the corpus stays small).
    for name, doc in scenes[:: max(1, len(scenes) // 6)]:
        for label, text in variants(doc):
            c.add(f"{name}_{label}", text)
        d = copy.deepcopy(doc)
        d.setdefault("volume", {})["dims"] = [100000, 100000, 100000]
        c.add(f"{name}_huge_dims", compact(d))
        d["volume"]["dims"] = [3e9, 2, 2]
        c.add(f"{name}_dims_past_int", compact(d))
        d["volume"]["dims"] = [1, 8, 8]
        c.add(f"{name}_dims_one", compact(d))
        d = copy.deepcopy(doc)
        d.setdefault("render", {})["dt"] = -1
        c.add(f"{name}_negative_dt", compact(d))
    c.add("not_object", "[1,2,3]")
    c.add("empty", "")
    # #24: the mistakes users make, accepted with a word or refused naming the field.
    demo = {"peakcast": 1, "volume": {"generator": "marschner-lobb", "dims": [12, 12, 12]},
            "tf_space": [{"channel": "value", "range": [0, 1]}],
            "transfer_function": {"type": "piecewise-linear", "resolution": 32,
                                  "points": [[0, 0, [1, 1, 1]], [0.7, 0.8, [1, 0, 0]], [0.3, 0.2, [0, 1, 0]], [1, 0, [1, 1, 1]]]},
            "camera": {"eye": [30, 25, 20], "size": [4, 4]}}
    c.add("pwl_out_of_order", compact(demo))
    typo = copy.deepcopy(demo)
    typo["render"] = {"shading": {"model": "blinn-phong", "gradient": "valeu"}}
    c.add("shading_channel_typo", compact(typo))
    typo = copy.deepcopy(demo)
    typo["tf_space"][0]["channel"] = "valeu"
    c.add("tf_space_channel_typo", compact(typo))
    typo = copy.deepcopy(demo)
    typo["transfer_fucntion"] = typo.pop("transfer_function")
    c.add("top_level_key_typo", compact(typo))
    tiny = copy.deepcopy(demo)
    tiny["render"] = {"dt": 1e-6}
    c.add("dt_1e-6", compact(tiny))
    c.add("raw_volume", compact({"peakcast": 1, "volume": {"file": "vol.json", "channels": ["value", "second"]},
                                 "tf_space": [{"channel": "value"}, {"gradient_magnitude_of": "second"}],
                                 "transfer_function": {"type": "gaussian", "lobes": [{"mean": [0.5, 0.5], "sigma": [0.1, 0.2]}]},
                                 "camera": {"eye": [20, 15, 12]}}))
    return c


def tf_corpus(scenes):
    c = Corpus("tf")
    for name, doc in scenes:
        tf = doc.get("transfer_function")
        m = len(doc.get("tf_space", [])) or 1
        if tf is None or m > 3:
            continue
        c.add(name, bytes([m - 1]) + compact(tf).encode())
        if isinstance(tf, dict):
            for label, text in variants(tf)[:4]:
                c.add(f"{name}_{label}", bytes([m - 1]) + text.encode())
    c.add("texture_2d", b"\x01" + compact({"type": "texture", "resolution": [2, 2], "rgba": [0.1] * 16}).encode())
    c.add("texture_short", b"\x01" + compact({"type": "texture", "resolution": [2, 2], "rgba": [0.1] * 15}).encode())
    c.add("box_3d", b"\x02" + compact({"type": "box", "boxes": [{"lo": [0, 0, 0], "hi": [0.5, 1, 1]}]}).encode())
    c.add("image", b"\x00" + compact({"type": "image", "file": "tf1.png"}).encode())
    c.add("image_2d", b"\x01" + compact({"type": "image", "file": "tf2.png", "filter": "nearest"}).encode())
    c.add("paraview", b"\x00" + compact({"type": "paraview", "file": "preset.json", "name": "a"}).encode())
    c.add("product", b"\x02" + compact({"type": "product", "factors": [
        {"axes": [0], "type": "piecewise-linear", "points": [[0, 0, [1, 0, 0]], [1, 1, [0, 1, 0]]]},
        {"axes": [2, 1], "type": "sup-gaussian"}]}).encode())
    return c


def paraview_corpus():
    c = Corpus("paraview")
    good = [{"Name": "Cool to Warm", "ColorSpace": "RGB", "NanColor": [1, 1, 0],
             "RGBPoints": [-1, 0.23, 0.299, 0.754, 0, 0.865, 0.865, 0.865, 3, 0.706, 0.016, 0.15],
             "Points": [-1, 0, 0.5, 0, 3, 1, 0.5, 0]}]
    c.add("cool_to_warm", compact(good))
    c.add("single_object", compact(good[0]))
    c.add("two_presets", compact(good + [{"Name": "b", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]}]))
    c.add("no_points", compact([{"Name": "n", "RGBPoints": [0, 1, 1, 1, 1, 1, 1, 1]}]))
    c.add("flat_x", compact([{"RGBPoints": [2, 0, 0, 0, 2, 1, 1, 1]}]))
    c.add("lab", compact([{"Name": "l", "ColorSpace": "Lab", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]}]))
    c.add("not_multiple_of_4", compact([{"RGBPoints": [0, 0, 0, 1, 1, 1]}]))
    c.add("sharpness", compact([{"RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1], "Points": [0, 0, 0.1, 1, 0.5, 1, 0.9, 0.5, 1, 0, 0.5, 0]}]))
    for label, text in variants(good[0]):
        c.add(label, text)
    c.add("truncated", compact(good)[:40])
    return c


def raw_corpus():
    c = Corpus("raw")
    data8 = bytes((i * 7) % 256 for i in range(512))

    def add(label, header, data):
        c.add(label, compact(header).encode() + b"\0" + data)

    base = {"peakcast_raw": 1, "dims": [8, 8, 8], "dtype": "uint8", "channels": [{"name": "value", "file": "fuzz.raw"}]}
    add("uint8", base, data8)
    add("uint16_big", {**base, "dtype": "uint16", "byte_order": "big"}, data8 * 2)
    add("int16", {**base, "dtype": "int16", "dims": [4, 8, 8]}, data8)
    floats = b"".join(struct.pack("<f", v) for v in [float("nan"), float("inf"), -1.5, 3.25] * 32)
    add("float32_nan_inf", {**base, "dtype": "float32", "dims": [4, 4, 8]}, floats)
    add("float64", {**base, "dtype": "float64", "dims": [4, 4, 4], "spacing": [0.5, 1, 2], "origin": [-1, 0, 1]}, data8)
    add("offset", {**base, "dims": [4, 4, 4], "channels": [{"name": "v", "file": "fuzz.raw", "offset": 448}]}, data8)
    add("trailing", {**base, "dims": [4, 4, 4], "allow_trailing": True}, data8)
    add("truncated_data", base, data8[:300])
    add("header_not_skipped", base, bytes(64) + data8)  # #24: the hint names offset 64
    add("two_channels", {**base, "dims": [4, 4, 4], "allow_trailing": True,
                         "channels": [{"name": "a", "file": "fuzz.raw"}, {"name": "b", "file": "fuzz.raw", "offset": 64}]}, data8)
    add("duplicate_channel", {**base, "channels": [{"name": "a", "file": "fuzz.raw"}, {"name": "a", "file": "vol.raw"}]}, data8)
    add("fixture", {**base, "channels": [{"name": "value", "file": "vol.raw"}]}, b"")
    add("huge_dims", {**base, "dims": [100000, 100000, 100000]}, data8)
    add("dims_overflow", {**base, "dims": [2000000000, 2000000000, 2000000000]}, data8)
    add("negative_offset", {**base, "channels": [{"name": "v", "file": "fuzz.raw", "offset": -8}]}, data8)
    add("provenance", {**base, "provenance": {"source": "x", "sha256": "0"}}, data8)
    add("bad_dtype", {**base, "dtype": "int64"}, data8)
    add("nan_spacing", {**base, "spacing": "NaN"}, data8)
    add("unknown_key", {**base, "endianness": "little"}, data8)
    add("missing_file", {**base, "channels": [{"name": "v", "file": "nope.raw"}]}, data8)
    add("no_channels", {**base, "channels": []}, data8)
    c.add("truncated_header", compact(base)[:30].encode())
    return c


def nrrd_corpus():
    c = Corpus("nrrd")
    data8 = bytes((i * 7) % 256 for i in range(512))
    head = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 8 8 8\nencoding: raw\n"
    c.add("uint8_raw", (head + "\n").encode() + data8)
    c.add("spacings", (head + "spacings: 0.5 1 2\n\n").encode() + data8)
    c.add("space_directions", (head.replace("dimension: 3\n", "dimension: 3\nspace: left-posterior-superior\n") +
                               "space directions: (0.5,0,0) (0,1,0) (0,0,2)\nspace origin: (1,2,3)\n\n").encode() + data8)
    c.add("vector_guess", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 5 4 3\nencoding: raw\n\n".encode() + data8[:60])
    c.add("vector_kind", "NRRD0004\ntype: uint8\ndimension: 4\nsizes: 2 4 4 4\nkinds: vector domain domain domain\nencoding: raw\n\n".encode() + data8[:128])
    c.add("float_ascii", "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nencoding: ascii\n\n1 2 3 4 5 6 nan 8\n".encode())
    c.add("int16_big", "NRRD0004\ntype: short\nendian: big\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n\n".encode() + data8[:128])
    c.add("detached", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 8 8 8\nencoding: raw\ndata file: vol.raw\n\n".encode())
    c.add("no_final_newline", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 8 8 8\nencoding: raw".encode())
    c.add("truncated_data", (head + "\n").encode() + data8[:100])
    # #24: gzip data, whole and cut (the length is checked by inflating before VTK reads it).
    gz_head = head.replace("encoding: raw", "encoding: gzip")
    co = zlib.compressobj(6, zlib.DEFLATED, 31)  # the gzip format, as teem writes it
    gz = co.compress(data8) + co.flush()
    c.add("gzip", (gz_head + "\n").encode() + gz)
    c.add("gzip_truncated", (gz_head + "\n").encode() + gz[: len(gz) // 2])
    c.add("byte_skip_truncated", (head + "byte skip: 400\n\n").encode() + data8)
    c.add("huge_sizes", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 100000 100000 100000\nencoding: raw\n\n".encode())
    c.add("dimension_2", "NRRD0004\ntype: uint8\ndimension: 2\nsizes: 8 8\nencoding: raw\n\n".encode() + data8[:64])
    c.add("bad_numbers", "NRRD0004\ntype: uint8\ndimension: x\nsizes: 8 y 8\nspacings: nan 1 1\nencoding: raw\n\n".encode() + data8)
    c.add("comment_crlf", "NRRD0004\r\n# a comment\r\ntype: uint8\r\ndimension: 3\r\nsizes: 4 4 4\r\nencoding: raw\r\n\r\n".encode() + data8[:64])
    return c


def tf_image_corpus():
    c = Corpus("tf_image")
    tmp = tempfile.mkdtemp()
    try:
        jobs = [("rgba_16x1.png", ["--pattern", "fill:left=0,0,0,0:right=1,1,1,1", "16x1", "4", "-d", "uint8"]),
                ("rgba_8x8.png", ["--pattern", "checker:width=2:height=2", "8x8", "4", "-d", "uint8"]),
                ("rgba16_4x4.png", ["--pattern", "fill:top=0,0,1,1:bottom=1,0,0,0", "4x4", "4", "-d", "uint16"]),
                ("rgb_8x1.png", ["--pattern", "constant:color=1,0.5,0", "8x1", "3", "-d", "uint8"]),
                ("rgba_4x2.exr", ["--pattern", "fill:left=0,0,0,0:right=1,1,1,1", "4x2", "4", "-d", "half"]),
                ("rgba_4x1.tif", ["--pattern", "constant:color=0.2,0.4,0.6,0.8", "4x1", "4", "-d", "uint8"])]
        for name, args in jobs:
            path = os.path.join(tmp, name)
            subprocess.run(["oiiotool"] + args + ["-o", path], check=True, capture_output=True)
            with open(path, "rb") as f:
                data = f.read()
            c.add(name, data)
            if name.endswith(".png"):
                c.add("truncated_" + name, data[: len(data) // 2])
                # Width/height of the IHDR chunk (bytes 16..24) patched to a huge image.
                # (the chunk's CRC recomputed, so that libpng gets past it).
                ihdr = data[12:16] + struct.pack(">II", 60000, 60000) + data[24:29]
                huge = data[:12] + ihdr + struct.pack(">I", zlib.crc32(ihdr)) + data[33:]
                c.add("huge_ihdr_" + name, huge)
    finally:
        shutil.rmtree(tmp)
    c.add("not_an_image", b"hello")
    return c


def sweep_corpus():
    c = Corpus("sweep")
    for f in sorted(glob.glob(os.path.join(ROOT, "eval", "sweeps", "*.json"))):
        with open(f) as fh:
            doc = json.load(fh)
        doc["scenes"] = ["scene.json"]
        doc["size"] = [4, 4]
        name = os.path.splitext(os.path.basename(f))[0]
        c.add(name, compact(doc))
        for label, text in variants(doc):
            c.add(f"{name}_{label}", text)
    base = {"peakcast_sweep": 1, "scenes": ["scene.json"], "modes": ["postclass", "peak-chord"], "dt": [1, 2]}
    c.add("minimal", compact(base))
    c.add("dt_by_mode", compact({**base, "dt_by_mode": {"peak-chord": [0.5]}, "ds": [None, 1], "tf_res": [16, None]}))
    c.add("gpu_backend", compact({**base, "backend": ["cpu", "gpu"], "precision": ["float"]}))
    c.add("raw_as_scene", compact({**base, "scenes": ["vol.json"]}))
    c.add("missing_scene", compact({**base, "scenes": ["nope.json"]}))
    c.add("scene_name_too_long", compact({**base, "scenes": ["p" * 300 + ".json"]}))  # ENAMETOOLONG threw
    c.add("bad_mode", compact({**base, "modes": ["isosurface-mesh"]}))
    c.add("ground_truth", compact({**base, "ground_truth": {"dt0": 0.5, "tolerance": 0.01, "max_levels": 2, "cache": "gt"}}))
    return c


def dictionary():
    """Every short lower-case string literal of the readers: keys and choice values."""
    words = set()
    for f in ["src/io/scene_io.cpp", "src/io/raw_reader.cpp", "src/io/paraview_preset.cpp",
              "eval/sweep/sweep.cpp", "src/core/modes.cpp"]:
        with open(os.path.join(ROOT, f)) as fh:
            for w in re.findall(r'"([A-Za-z][A-Za-z0-9_\-]{1,30})"', fh.read()):
                words.add(w)
    words |= {"NRRD0004", "sizes", "dimension", "encoding", "raw", "ascii", "gzip", "endian", "spacings",
              "space directions", "kinds", "data file", "type", "uint8", "float", "short", "double"}
    lines = ["# peakcast readers: keys and choice values (tests/fuzz/make_corpus.py)"]
    lines += [f'"{w}"' for w in sorted(words)]
    lines += ['"{"', '"}"', '"["', '"]"', '":"', '","', '"null"', '"true"', '"false"', '"-1"', '"1e308"', '"\\x00"']
    with open(os.path.join(ROOT, "tests", "fuzz", "peakcast.dict"), "w") as fh:
        fh.write("\n".join(lines) + "\n")


def main():
    scenes = shipped_scenes()
    scene_corpus(scenes)
    tf_corpus(scenes)
    paraview_corpus()
    raw_corpus()
    nrrd_corpus()
    tf_image_corpus()
    sweep_corpus()
    dictionary()
    total = 0
    for d in sorted(os.listdir(OUT)):
        files = os.listdir(os.path.join(OUT, d))
        size = sum(os.path.getsize(os.path.join(OUT, d, f)) for f in files)
        total += size
        print(f"{d}: {len(files)} files, {size} bytes")
    print(f"total {total} bytes")


if __name__ == "__main__":
    main()
