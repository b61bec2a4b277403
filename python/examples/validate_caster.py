#!/usr/bin/env python3
"""Validates a small numpy ray caster against peakcast, then probes the worst pixel to show the
first segment where the two disagree (docs/python.md, "Worked example").

The caster implements postclass with tag rule `back` (docs/algorithms.md §1.4, §1.5, §2): rays
through pixel centres, the box clipped by the slab test, breakpoints on the lattice k·Δt
anchored at the eye, one sample at each segment's back end, a piecewise-linear TF (C7) with
opacity correction, front-to-back compositing over a black background.

    PYTHONPATH=build/release/python python3 python/examples/validate_caster.py
    PYTHONPATH=build/release/python python3 python/examples/validate_caster.py --bug no-opacity-correction

Exit status 0 when the caster agrees with peakcast to 1e-12, else 1.
"""

import argparse
import math

import numpy as np

import peakcast

TOLERANCE = 1e-12  # double against double: only the order of roundings differs

POINTS = [[0.0, 0.0, [0.1, 0.2, 0.8]], [0.35, 0.02, [0.2, 0.6, 0.9]],
          [0.6, 0.35, [1.0, 0.7, 0.2]], [1.0, 0.8, [1.0, 1.0, 1.0]]]
SCENE = {
    "peakcast": 1,
    "tf_space": [{"channel": "value", "range": [0.0, 1.0]}],
    "transfer_function": {"type": "piecewise-linear", "alpha": "opacity", "points": POINTS},
    "camera": {"eye": [60.0, -35.0, 40.0], "target": [13.5, 11.5, 9.5], "up": [0, 0, 1], "fov_deg": 30,
               "size": [40, 32]},
    "render": {"mode": "postclass", "tag_rule": "back", "dt": 1.0, "precision": "double"},
}


def make_volume():
    """Two Gaussian blobs on 28 x 24 x 20 nodes, float32, indexed [z, y, x]."""
    z, y, x = np.meshgrid(np.arange(20), np.arange(24), np.arange(28), indexing="ij")
    blob = lambda cx, cy, cz, s: np.exp(-((x - cx) ** 2 + (y - cy) ** 2 + (z - cz) ** 2) / (2 * s * s))
    return (0.9 * blob(10, 12, 9, 4.0) + 0.6 * blob(19, 9, 11, 3.0)).astype(np.float32)


# ---- the numpy ray caster ------------------------------------------------------------------
def trace(vol, scene, px, py, correct=True):
    """Breakpoints b, segment opacities and premultiplied colours of pixel (px, py)'s ray."""
    cam, dt = scene["camera"], scene["render"]["dt"]
    (W, H), eye = cam["size"], np.array(cam["eye"], float)
    f = np.array(cam["target"], float) - eye
    f /= np.linalg.norm(f)
    r = np.cross(f, cam["up"])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    t = math.tan(math.radians(cam["fov_deg"]) / 2)
    d = f + (2 * (px + 0.5) / W - 1) * t * W / H * r + (1 - 2 * (py + 0.5) / H) * t * u
    d /= np.linalg.norm(d)
    hi = np.array(vol.shape[::-1], float) - 1  # box [0, N - 1] per axis (x, y, z), spacing 1
    with np.errstate(divide="ignore", invalid="ignore"):
        t0, t1 = (0 - eye) / d, (hi - eye) / d
    t_in = max(0.0, float(np.max(np.where(d != 0, np.minimum(t0, t1), -np.inf))))
    t_out = float(np.min(np.where(d != 0, np.maximum(t0, t1), np.inf)))
    if not t_out > t_in:
        return np.array([]), np.array([]), np.zeros((0, 3))
    k0, k1 = math.floor(t_in / dt) + 1, math.ceil(t_out / dt) - 1  # lattice points inside (t_in, t_out)
    k0 += int(k0 * dt <= t_in) - int((k0 - 1) * dt > t_in)
    k1 += int((k1 + 1) * dt < t_out) - int(k1 * dt >= t_out)
    b = np.concatenate([[t_in], np.arange(k0, k1 + 1) * dt, [t_out]])
    p = np.clip(eye + b[1:, None] * d, 0, hi)  # tag rule back: each segment's back end
    i = np.minimum(np.floor(p), hi - 1).astype(int)
    w = p - i
    v = 0.0
    for c in np.ndindex(2, 2, 2):  # trilinear, vol[z, y, x]
        wt = np.prod(np.where(np.array(c), w, 1 - w), axis=1)
        v = v + wt * vol[i[:, 2] + c[2], i[:, 1] + c[1], i[:, 0] + c[0]]
    x = [q[0] for q in POINTS]
    a = np.interp(v, x, [q[1] for q in POINTS])  # C7: alpha and colour interpolated separately
    rgb = np.stack([np.interp(v, x, [q[2][k] for q in POINTS]) for k in range(3)], axis=1)
    ell = np.diff(b)  # dt_ref = 1 voxel: corr(a, ell) = 1 - (1 - a)^ell
    alpha = -np.expm1(ell * np.log1p(-a)) if correct else a
    return b, alpha, alpha[:, None] * rgb


def composite(alpha, color):
    T = np.concatenate([[1.0], np.cumprod(1 - alpha)])
    return np.append((T[:-1, None] * color).sum(axis=0), 1 - T[-1])  # background black
# ---------------------------------------------------------------------------------------------


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bug", choices=["no-opacity-correction"],
                    help="break the caster on purpose: segment opacity a instead of 1 - (1 - a)^(l/dt_ref)")
    args = ap.parse_args()
    vol = make_volume()
    ref = peakcast.render(SCENE, volume={"value": vol})
    W, H = SCENE["camera"]["size"]
    mine = np.array([[composite(*trace(vol, SCENE, px, py, args.bug is None)[1:]) for px in range(W)]
                     for py in range(H)])
    diff = np.abs(mine - ref["rgba"])
    py, px, ch = np.unravel_index(np.argmax(diff), diff.shape)
    print(f"peakcast {peakcast.__version__}: {W}x{H} postclass, dt {SCENE['render']['dt']}, "
          f"volume {vol.shape[::-1]} (x, y, z) float32; {ref['stats']['segments']} segments in "
          f"{ref['stats']['wall_seconds']:.3f} s")
    print(f"max |numpy - peakcast| = {diff.max():.3g} at pixel ({px}, {py}) channel {'RGBA'[ch]}")

    # The worst pixel, segment by segment: probe() records what the renderer did on each.
    segments = peakcast.probe(SCENE, (px, py), volume={"value": vol})["segments"]
    b, alpha, _ = trace(vol, SCENE, px, py, args.bug is None)
    print(f"probe of pixel ({px}, {py}): {len(segments)} segments (numpy: {len(alpha)})")
    worst = max(range(min(len(segments), len(alpha))), key=lambda j: abs(alpha[j] - segments[j]["alpha"]), default=None)
    departing = [j for j in range(min(len(segments), len(alpha))) if abs(alpha[j] - segments[j]["alpha"]) > TOLERANCE]
    if departing:
        s = segments[departing[0]]
        print(f"first departing segment {s['i']}: t [{s['t0']:.6g}, {s['t1']:.6g}], ell {s['ell']:.6g}: "
              f"alpha numpy {alpha[departing[0]]:.6g}, peakcast {s['alpha']:.6g}")
    elif worst is not None:
        print(f"no segment departs by more than {TOLERANCE:g} (largest |d alpha| "
              f"{abs(alpha[worst] - segments[worst]['alpha']):.3g}, segment {worst})")
    ok = diff.max() <= TOLERANCE and len(segments) == len(alpha)
    print("validated: the caster agrees with peakcast" if ok else "NOT validated")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
