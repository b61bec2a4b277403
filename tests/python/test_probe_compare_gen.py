"""probe(), compare(), gen() and conformance_check() against the render and the command."""

import json

import numpy as np

import peakcast
from conftest import ROOT


def test_probe_is_the_rendered_pixel_bit_for_bit(scene):
    r = peakcast.render(scene)
    for x, y in [(0, 0), (9, 7), (19, 15), (12, 4)]:
        p = peakcast.probe(scene, (x, y))
        assert p["pixel"] == [x, y]
        assert p["result"]["rgba"] == r["rgba"][y, x].tolist()
        assert p["result"]["samples"] == int(r["samples"][y, x])
    # With arrays and overrides too.
    a = peakcast.gen("ct-phantom", dims=(12, 10, 8))["value"]
    r = peakcast.render(scene, volume={"value": np.asfortranarray(a)}, dt=0.4)
    p = peakcast.probe(scene, (9, 7), volume={"value": a}, dt=0.4)
    assert p["result"]["rgba"] == r["rgba"][7, 9].tolist() and p["ray"]["dt"] == 0.4
    hit = [s for s in p["segments"] if s["alpha"] > 0]
    assert hit and len(peakcast.probe(scene, (9, 7), volume={"value": a}, dt=0.4,
                                      only_contributing=True)["segments"]) == len(hit)


def test_compare_an_image_with_itself_and_with_another(scene):
    a, b = peakcast.render(scene), peakcast.render(scene, dt=0.3)
    same = peakcast.compare(a, a)
    assert same["metrics"]["rmse"] == 0.0 and same["metrics"]["max_abs"] == 0.0
    assert same["metrics"]["psnr"] is None and same["metrics"]["ssim"] == 1.0 and same["pass"]
    assert same["depth"]["max_abs"] == 0.0
    diff = peakcast.compare(a, b, threshold=1e-3)
    d = np.abs(a["rgba"] - b["rgba"])
    assert diff["metrics"]["max_abs"] == d.max()
    assert abs(diff["metrics"]["rmse"] - np.sqrt((d ** 2).mean())) < 1e-15
    x, y = diff["metrics"]["max_abs_pixel"]
    assert d[y, x].max() == d.max()
    assert diff["metrics"]["pixels_above"] == int((d.max(axis=2) > 1e-3).sum())
    assert peakcast.compare(a["rgba"], b["rgba"][..., :3])["depth"] is None


def test_compare_reports_what_the_command_reports(cli, scene_file, tmp_path):
    cli("render", scene_file, "-o", tmp_path / "a.exr", "--no-png", "-q")
    cli("render", scene_file, "-o", tmp_path / "b.exr", "--no-png", "-q", "--dt", "0.3")
    p = cli("compare", tmp_path / "a.exr", tmp_path / "b.exr", "--json", tmp_path / "c.json", "--no-flip", "-q",
            "--threshold", "0.002", check=False)
    record = json.loads((tmp_path / "c.json").read_text())
    mine = peakcast.compare(tmp_path / "a.exr", tmp_path / "b.exr", threshold=0.002)
    expected = {k: v for k, v in record["metrics"].items() if not k.startswith("flip")}
    assert mine["metrics"] == expected
    assert mine["depth"] == record["depth"] and mine["criteria"] == record["criteria"]
    assert mine["pass"] == record["pass"] and p.returncode == (0 if mine["pass"] else 1)


def test_gen_arrays_have_the_generators_dims(cli):
    names = peakcast.generators()
    assert "ct-phantom" in names and "vortex-jet" in names
    listing = cli("gen", "--list").stdout
    block = listing.split("ct-phantom:")[1]
    small = [int(v) for v in block.split("small ")[1].split()[0].split(",")]
    vols = peakcast.gen("ct-phantom", dims="small")
    assert all(v.shape == tuple(reversed(small)) and v.dtype == np.float32 for v in vols.values())
    a = peakcast.gen("vortex-jet", dims=(9, 8, 7), seed=3)
    assert set(a) and all(v.shape == (7, 8, 9) for v in a.values())
    b = peakcast.gen("vortex-jet", dims=(9, 8, 7), seed=3)
    assert all(np.array_equal(a[k], b[k]) for k in a)
    one = peakcast.gen("vortex-jet", dims=(9, 8, 7), seed=3, channels=[sorted(a)[0]])
    assert list(one) == [sorted(a)[0]]


def test_conformance_check_of_the_references_passes_and_a_changed_image_fails(cli, tmp_path):
    reference = ROOT / "eval" / "conformance" / "reference"
    report = peakcast.conformance_check(reference)
    assert report["scenes_checked"] == report["passed"] == len(list(reference.glob("*.exr")))
    assert not list(tmp_path.iterdir())
    # A coarser render of one scene as the test image.
    name = "postclass_1d_pwl_shaded"
    scene = ROOT / "eval" / "conformance" / "scenes" / f"{name}.json"
    r = peakcast.render(scene, dt=4.0)
    cli("render", scene, "--dt", "4", "-o", tmp_path / f"{name}.exr", "--no-png", "-q")
    out = tmp_path / "out"
    report = peakcast.conformance_check(tmp_path, only=[name], report=out)
    scene = report["scenes"][0]
    assert scene["verdict"] == "fail" and report["passed"] == 0
    x, y = scene["first_failing_pixel"]["pixel"]
    trace = scene["first_failing_pixel"]["reference_trace"]
    assert trace["pixel"] == [x, y] and trace["precision"] == "double"
    assert abs(scene["first_failing_pixel"]["test_rgba"][3] - r["rgba"][y, x, 3]) < 1e-6
    assert (out / "report.json").exists() and (out / "report.md").exists()
