"""render(): the same pixels as the peakcast command, numpy volumes in any memory order and
dtype, overrides, warnings."""

import json
import warnings

import numpy as np
import pytest

import peakcast
from conftest import small_scene


def test_imports_from_the_build_tree_with_the_commands_version(cli):
    assert peakcast.__version__ == cli("--version").stdout.split()[-1]


def test_a_scene_file_renders_what_the_command_writes(cli, scene_file, tmp_path):
    r = peakcast.render(scene_file)
    out = tmp_path / "cli.exr"
    cli("render", scene_file, "-o", out, "--no-png", "-q")
    record = json.loads((tmp_path / "cli.json").read_text())
    assert r["scene"] == record["scene"]
    assert r["scene_hash"] == record["scene_hash"]
    assert set(r["stats"]) == set(record["stats"])
    for key in ("rays", "rays_hit", "segments", "samples"):
        assert r["stats"][key] == record["stats"][key]
    assert r["rgba"].shape == (16, 20, 4) and r["rgba"].dtype == np.float64
    assert r["z"].shape == (16, 20) and r["z_hit"].shape == (16, 20)
    assert r["samples"].dtype == np.uint32 and int(r["samples"].sum()) == record["stats"]["samples"]
    assert r["rgba"][..., 3].max() > 0.5  # the rays do cross the phantom
    # The EXR stores float32: the double image rounded is the EXR exactly.
    m = peakcast.compare({"rgba": r["rgba"].astype(np.float32)}, out, threshold=0)
    assert m["metrics"]["max_abs"] == 0.0
    # In double, bit for bit: the command's probe of a few pixels.
    for x, y in [(10, 8), (3, 12), (15, 2)]:
        p = json.loads(cli("probe", scene_file, "--pixel", f"{x},{y}").stdout)
        assert p["result"]["rgba"] == r["rgba"][y, x].tolist()


def test_a_scene_dict_renders_as_the_same_scene_file(scene, scene_file):
    a, b = peakcast.render(scene), peakcast.render(scene_file)
    assert np.array_equal(a["rgba"], b["rgba"]) and np.array_equal(a["z"], b["z"])
    assert a["scene_hash"] == b["scene_hash"]


def test_arrays_indexed_zyx_render_as_the_generated_volume(scene):
    generated = peakcast.render(scene)
    arrays = peakcast.gen("ct-phantom", dims=(12, 10, 8))
    assert arrays["value"].shape == (8, 10, 12)
    r = peakcast.render(scene, volume={"value": arrays["value"]})
    assert np.array_equal(r["rgba"], generated["rgba"])
    assert np.array_equal(r["z"], generated["z"])
    assert r["scene"]["volume"]["dims"] == [12, 10, 8]
    assert r["scene"]["volume"]["channels"] == {"value": {"dtype": "float32"}}


def test_c_order_fortran_order_and_strided_views_give_the_same_image(scene):
    a = peakcast.gen("ct-phantom", dims=(12, 10, 8))["value"]
    c = peakcast.render(scene, volume={"value": np.ascontiguousarray(a)})
    f = peakcast.render(scene, volume={"value": np.asfortranarray(a)})
    wide = np.zeros((8, 10, 24), np.float32)
    wide[:, :, ::2] = a
    strided = peakcast.render(scene, volume={"value": wide[:, :, ::2]})
    flipped = peakcast.render(scene, volume={"value": a[::-1, ::-1, ::-1][::-1, ::-1, ::-1]})
    assert np.asfortranarray(a).flags.f_contiguous and not wide[:, :, ::2].flags.c_contiguous
    for other in (f, strided, flipped):
        assert np.array_equal(c["rgba"], other["rgba"])


def test_uint8_uint16_and_float32_of_the_same_values_give_the_same_image(scene):
    rng = np.random.default_rng(7)
    values = rng.integers(0, 256, size=(6, 7, 9))
    scene = dict(scene, tf_space=[{"channel": "v"}])
    images = [peakcast.render(scene, volume={"v": values.astype(t)}, spacing=(1.25, 1.0, 1.5))["rgba"]
              for t in (np.uint8, np.uint16, np.float32)]
    assert np.array_equal(images[0], images[1]) and np.array_equal(images[0], images[2])
    assert images[0][..., 3].max() > 0.1
    # Byte-swapped arrays are read by value.
    swapped = values.astype(np.dtype(">u2"))
    assert np.array_equal(peakcast.render(scene, volume={"v": swapped}, spacing=(1.25, 1.0, 1.5))["rgba"], images[0])


def test_spacing_and_origin_place_the_volume(scene):
    a = peakcast.gen("ct-phantom", dims=(12, 10, 8))["value"]
    r = peakcast.render(scene, volume={"value": a}, spacing=(2, 1, 1), origin=(-3, 0, 0))
    assert r["scene"]["volume"]["spacing"] == [2, 1, 1] and r["scene"]["volume"]["origin"] == [-3, 0, 0]
    assert not np.array_equal(r["rgba"], peakcast.render(scene, volume={"value": a})["rgba"])


def test_overrides_change_what_the_commands_options_change(scene):
    base = peakcast.render(scene)
    fine = peakcast.render(scene, dt=0.25)
    assert fine["scene"]["render"]["dt"] == 0.25 and base["scene"]["render"]["dt"] == 0.75
    assert fine["stats"]["segments"] > 2.5 * base["stats"]["segments"]
    assert not np.array_equal(fine["rgba"], base["rgba"])
    small = peakcast.render(scene, size=(8, 6), mode="preint", threads=1)
    assert small["rgba"].shape == (6, 8, 4)
    assert small["scene"]["camera"]["size"] == [8, 6] and small["scene"]["render"]["mode"] == "preint"
    assert small["stats"]["threads"] == 1
    # The thread count never changes a pixel; float differs from double but slightly.
    assert np.array_equal(peakcast.render(scene, threads=1)["rgba"], base["rgba"])
    flt = peakcast.render(scene, precision="float")
    assert 0 < np.abs(flt["rgba"] - base["rgba"]).max() < 1e-4
    # patch= reaches any field; the overrides come after it.
    p = peakcast.render(scene, patch={"render": {"background": [0, 0, 1], "dt": 0.5}}, dt=0.6)
    assert p["scene"]["render"]["dt"] == 0.6 and p["rgba"][0, 0, 2] == 1.0


def test_sanitised_voxels_are_counted_and_warned(scene):
    a = peakcast.gen("ct-phantom", dims=(12, 10, 8))["value"].copy()
    a[0, 0, 0] = np.nan
    with pytest.warns(UserWarning, match="replaced 1 NaN"):
        r = peakcast.render(scene, volume={"value": a})
    assert r["sanitized_voxels"] == {"value": {"nan": 1, "neg_inf": 0, "pos_inf": 0}}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        peakcast.render(scene)


def test_the_demo_scene_is_the_commands(cli, tmp_path):
    d = peakcast.demo_scene()
    assert d["volume"]["generator"] == "marschner-lobb"
    r = peakcast.render(d, size=(12, 9), dt=4.0)
    assert r["rgba"].shape == (9, 12, 4)


def test_small_scene_is_a_valid_scene_at_every_mode():
    for mode in ("postclass", "preint", "peak1d", "peak-chord"):
        r = peakcast.render(small_scene(), mode=mode, size=(6, 5))
        assert r["scene"]["render"]["mode"] == mode
