"""Fixtures of the Python package's tests (docs/python.md): small scenes, the peakcast command
beside the package (PEAKCAST_BIN, set by ctest) for parity checks, and a scratch folder."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def small_scene(**render):
    """A 20x16 image of a 12x10x8 ct-phantom (generated at load), postclass, no shading."""
    scene = {
        "peakcast": 1,
        "volume": {"generator": "ct-phantom", "dims": [12, 10, 8]},
        "tf_space": [{"channel": "value"}],
        "transfer_function": {"type": "piecewise-linear",
                              "points": [[0.0, 0.0, [0, 0, 0]], [0.3, 0.05, [0.9, 0.6, 0.3]],
                                         [0.7, 0.6, [1, 1, 1]], [1.0, 0.9, [0.3, 0.5, 1.0]]]},
        "camera": {"eye": [30, -22, 18], "target": [5.5, 4.5, 3.5], "up": [0, 0, 1], "fov_deg": 30,
                   "size": [20, 16]},
        "render": {"mode": "postclass", "dt": 0.75, "tag_rule": "back", "precision": "double"},
    }
    scene["render"].update(render)
    return scene


@pytest.fixture
def scene():
    return small_scene()


@pytest.fixture
def cli():
    """Runs the peakcast command: cli("render", ...) -> CompletedProcess (text)."""
    binary = os.environ.get("PEAKCAST_BIN")
    if not binary or not os.path.exists(binary):
        pytest.skip("PEAKCAST_BIN (the peakcast command) is not set; ctest sets it")

    def run(*args, check=True):
        p = subprocess.run([binary, *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"peakcast {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
        return p

    return run


@pytest.fixture
def scene_file(tmp_path, scene):
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene, indent=2))
    return path
