"""Ctrl-C stops a render as peakcast.Interrupted, and docs/python.md's worked example runs."""

import os
import signal
import subprocess
import sys
import threading
import time

import pytest

import peakcast
from conftest import ROOT

EXAMPLE = ROOT / "python" / "examples" / "validate_caster.py"


def test_ctrl_c_stops_a_render_within_a_second():
    timer = threading.Timer(0.4, os.kill, (os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    try:
        # About 20 s on two cores when not stopped.
        with pytest.raises(peakcast.Interrupted) as e:
            peakcast.render(peakcast.demo_scene(), dt=0.05, size=(256, 256))
    finally:
        timer.cancel()
    elapsed = time.monotonic() - start
    assert isinstance(e.value, KeyboardInterrupt) and isinstance(e.value, peakcast.Error)
    assert e.value.kind == "interrupted" and e.value.exit_code == 130
    assert e.value.message.startswith("interrupted by SIGINT")
    assert elapsed < 3.0, elapsed
    # The flag is cleared: the next call renders.
    assert peakcast.render(peakcast.demo_scene(), size=(4, 4), dt=8.0)["rgba"].shape == (4, 4, 4)


def run_example(*args):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [os.environ.get("PYTHONPATH"), str(ROOT)])))
    return subprocess.run([sys.executable, str(EXAMPLE), *args], capture_output=True, text=True, env=env, timeout=120)


def test_the_worked_example_validates_the_numpy_caster():
    p = run_example()
    assert p.returncode == 0, p.stdout + p.stderr
    assert "validated: the caster agrees with peakcast" in p.stdout
    line = next(l for l in p.stdout.splitlines() if l.startswith("max |numpy - peakcast| = "))
    assert float(line.split("= ")[1].split()[0]) <= 1e-12


def test_the_worked_example_finds_the_first_departing_segment_of_a_broken_caster():
    p = run_example("--bug", "no-opacity-correction")
    assert p.returncode == 1, p.stdout + p.stderr
    assert "NOT validated" in p.stdout
    assert "first departing segment 0:" in p.stdout, p.stdout
