"""Errors: one exception type, peakcast.Error, with the command's message, kind and exit code."""

import json

import numpy as np
import pytest

import peakcast


def raises(kind, exit_code, fn, *args, **kwargs):
    with pytest.raises(peakcast.Error) as e:
        fn(*args, **kwargs)
    assert e.value.kind == kind and e.value.exit_code == exit_code, (e.value.kind, e.value.exit_code, e.value.message)
    assert str(e.value) == e.value.message
    return e.value.message


def test_a_bad_scene_field_carries_the_commands_message(cli, tmp_path, scene):
    scene["camera"]["fov_deg"] = 190
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(scene))
    message = raises("bad_input", 2, peakcast.render, path)
    p = cli("render", path, "-o", tmp_path / "x.exr", check=False)
    assert p.returncode == 2
    assert p.stderr.strip() == f"peakcast: error: {message}"
    assert "camera.fov_deg" in message and str(path) in message
    # The same from a dict names it.
    assert raises("bad_input", 2, peakcast.render, scene).startswith("<scene dict>: camera.fov_deg")


def test_overrides_are_named_as_keywords(scene, cli, scene_file, tmp_path):
    assert raises("bad_input", 2, peakcast.render, scene, dt=-1) == "dt: must be finite and > 0"
    assert raises("bad_input", 2, peakcast.render, scene, tf_res=0) == "tf_res: must be ≥ 1"
    assert "mode: 'fastest' is not an implemented mode" in raises("bad_input", 2, peakcast.render, scene, mode="fastest")
    assert "dt: must be a number" in raises("bad_input", 2, peakcast.render, scene, dt="small")
    assert "size: " in raises("bad_input", 2, peakcast.render, scene, size=(0, 4))
    assert "colour: not an override" in raises("bad_input", 2, peakcast.render, scene, colour=1)
    # A scene field an override set names the keyword (the command names its flag).
    m = raises("bad_input", 2, peakcast.render, scene_file, threads=100000)
    p = cli("render", scene_file, "-o", tmp_path / "x.exr", "--threads", "100000", check=False)
    assert p.returncode == 2 and "threads (render.threads)" in m
    assert p.stderr.strip() == "peakcast: error: " + m.replace("threads (render.threads)", "--threads (render.threads)")


def test_bad_arrays_name_the_channel(scene):
    a = np.zeros((4, 5, 6), np.float32)
    m = raises("bad_input", 2, peakcast.render, scene, volume={"value": a.astype(np.float64)})
    assert m.startswith("volume['value']: dtype float64 is not supported")
    assert "volume['value']: must be a 3-D array" in raises("bad_input", 2, peakcast.render, scene,
                                                               volume={"value": a[0]})
    assert "differs from volume['value']" in raises("bad_input", 2, peakcast.render, scene,
                                                      volume={"value": a, "other": a[:, :, :5]})
    m = raises("bad_input", 2, peakcast.render, scene, volume={"rho": a})
    assert m == "<scene dict>: tf_space[0].channel: the volume has no channel 'value'; it has: rho"
    assert "spacing[1] = 0" in raises("bad_input", 2, peakcast.render, scene, volume={"value": a}, spacing=(1, 0, 1))


def test_files_and_pixels(scene, tmp_path):
    missing = tmp_path / "none.json"
    assert raises("bad_input", 2, peakcast.render, missing) == f"{missing}: cannot open the scene file (no such file or not readable)"
    assert "pixel" in raises("bad_input", 2, peakcast.probe, scene, (20, 0))
    assert "scene: must be a scene file path" in raises("bad_input", 2, peakcast.render, 42)
    assert raises("bad_input", 2, peakcast.compare, {"rgba": np.zeros((2, 2, 4))}, tmp_path / "no.exr")
    # Not the user's input: a failure, exit code 1.
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert "cannot create" in raises("failure", 1, peakcast.conformance_check, tmp_path, only=["postclass_1d_pwl_shaded"],
                                     report=blocker / "report")


def test_the_memory_budget_applies_to_arrays(scene):
    a = np.zeros((40, 40, 40), np.float32)
    try:
        assert peakcast.set_max_memory("64K") == 65536
        m = raises("bad_input", 2, peakcast.render, scene, volume={"value": a})
        assert m.startswith("volume['value']: the channel as float32: needs")
    finally:
        peakcast.set_max_memory(None)
    assert peakcast.max_memory() > 65536


def test_the_package_imports_without_numpy():
    import subprocess
    import sys
    code = ("import sys; sys.modules['numpy'] = None\n"
            "import peakcast\n"
            "assert 'ct-phantom' in peakcast.generators() and peakcast.demo_scene()['peakcast'] == 1\n"
            "try:\n    peakcast.render(peakcast.demo_scene())\nexcept ImportError as e:\n    print(e)\n")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "peakcast.render needs numpy" in p.stdout
