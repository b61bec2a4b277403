"""peakcast from Python: render scenes, probe rays, compare images, generate data sets.

The package runs the same library as the ``peakcast`` command: a scene renders to the same
pixels, bit for bit, and every error carries the message and exit-code class the command
would print (docs/python.md).

Conventions
-----------
* A scene is a scene file path (``str`` or ``pathlib.Path``; relative paths inside resolve
  against its folder) or a ``dict`` in the scene format (docs/scene-format.md; relative paths
  resolve against the current directory).
* Volumes given as numpy arrays are indexed ``a[z, y, x]``: shape ``(nz, ny, nx)``, so the
  scene's ``dims`` are ``(nx, ny, nz)``. Any memory order works (C order, Fortran order, a
  strided view): the values are read through the array's strides. A volume indexed
  ``[x, y, z]`` (nibabel, VTK) is passed as ``a.T``, a view.
* Images are indexed ``[row, column]``, row 0 at the top: ``rgba`` has shape ``(H, W, 4)``.
  A pixel ``(x, y)`` (as ``probe`` takes it) is ``rgba[y, x]``.
* Spacing, origin and dims are ``(x, y, z)`` triples; arrays alone are ``[z, y, x]``.
"""

import json
import os
import warnings

try:
    import numpy as np
except ImportError:  # `import peakcast` works without numpy; what takes or returns arrays needs it
    np = None

from . import _peakcast

__version__ = _peakcast.version

__all__ = [
    "Error",
    "Interrupted",
    "OVERRIDES",
    "render",
    "probe",
    "compare",
    "gen",
    "generators",
    "conformance_check",
    "demo_scene",
    "set_max_memory",
    "max_memory",
]


class Error(Exception):
    """A peakcast error: the message the ``peakcast`` command prints, and its exit-code class.

    Attributes:
        message: the text, naming the file and the field (``"scene.json: camera.fov_deg = 190:
            must lie in (0, 180) degrees"``), as the command prints it after ``peakcast: error:``.
        kind: ``"bad_input"`` (a malformed scene, an impossible option, a bad array: exit code 2),
            ``"failure"`` (anything else, e.g. an unwritable file: 1) or ``"interrupted"``
            (stopped by Ctrl-C: 130).
        exit_code: 2, 1 or 130, as the command would exit.
    """

    def __init__(self, message, kind="failure", exit_code=1):
        super().__init__(message)
        self.message = message
        self.kind = kind
        self.exit_code = exit_code

    def __str__(self):
        return self.message


class Interrupted(Error, KeyboardInterrupt):
    """Ctrl-C (SIGINT) stopped a call: kind ``"interrupted"``, exit code 130. It is also a
    ``KeyboardInterrupt``, so code that lets Ctrl-C through keeps doing so."""


_KINDS = {2: "bad_input", 1: "failure", 130: "interrupted"}


def _bad(message):
    return Error(message, "bad_input", 2)


def _need_numpy(what):
    if np is None:
        raise ImportError(f"peakcast.{what} needs numpy, which this interpreter lacks "
                          "(apt-get install python3-numpy for Debian's python3, or pip install numpy)")


def _ints():
    return (int, np.integer)


def _numbers():
    return (int, float, np.integer, np.floating)


def _call(fn, *args):
    try:
        return fn(*args)
    except _peakcast.StatusError as e:
        message, code = e.args
        cls = Interrupted if code == 130 else Error
        raise cls(message, _KINDS.get(code, "failure"), code) from None


# The keyword overrides, as the command's options (--mode, --dt, ...): name -> type.
OVERRIDES = {
    "mode": str,
    "dt": float,
    "ds": float,
    "tf_res": int,
    "size": tuple,
    "threads": int,
    "tile": int,
    "precision": str,
    "packet_math": str,
    "channel_layout": str,
    "volume_box": str,
    "simd": str,
}


def _overrides(given):
    out = {}
    for key, value in given.items():
        if key not in OVERRIDES:
            raise _bad(f"{key}: not an override (overrides: {', '.join(OVERRIDES)}; "
                       "other scene fields go in patch=)")
        if value is None:
            continue
        kind = OVERRIDES[key]
        if key == "size":
            if isinstance(value, str):
                out[key] = value
                continue
            try:
                w, h = value
            except (TypeError, ValueError):
                raise _bad(f"size: {value!r} is not (width, height)") from None
            if not all(isinstance(v, _ints()) and not isinstance(v, bool) for v in (w, h)):
                raise _bad(f"size: {value!r} is not (width, height) in whole pixels")
            out[key] = f"{int(w)}x{int(h)}"
        elif kind is str:
            if not isinstance(value, str):
                raise _bad(f"{key}: must be a string, got {value!r}")
            out[key] = value
        elif kind is int:
            if isinstance(value, bool) or not isinstance(value, _ints()):
                raise _bad(f"{key}: must be an integer, got {value!r}")
            if not -2**31 <= int(value) < 2**31:
                raise _bad(f"{key}: {value} is out of range")
            out[key] = int(value)
        else:
            if isinstance(value, bool) or not isinstance(value, _numbers()):
                raise _bad(f"{key}: must be a number, got {value!r}")
            out[key] = float(value)
    return out


def _json_text(value, what):
    try:
        return json.dumps(value, allow_nan=False)
    except (TypeError, ValueError) as e:
        raise _bad(f"{what}: cannot be written as JSON ({e})") from None


def _scene_source(scene):
    """(path, text, name, base_dir) for the extension."""
    if isinstance(scene, (str, os.PathLike)):
        path = os.fspath(scene)
        return path, "", path, ""
    if isinstance(scene, dict):
        return "", _json_text(scene, "scene"), "<scene dict>", os.getcwd()
    raise _bad(f"scene: must be a scene file path (str or pathlib.Path) or a dict, got {type(scene).__name__}")


_VOLUME_DTYPES = ("float32", "uint8", "uint16")


def _volume(volume):
    """[(name, array)] for the extension, checked: 3-D, float32/uint8/uint16, one shape."""
    if volume is None:
        return None
    if isinstance(volume, np.ndarray):
        volume = {"value": volume}
    if not isinstance(volume, dict) or not volume:
        raise _bad("volume: must be a dict {channel name: numpy array} (or one array, channel 'value')")
    out, first = [], None
    for name, a in volume.items():
        if not isinstance(name, str) or not name:
            raise _bad(f"volume: channel names must be non-empty strings, got {name!r}")
        where = f"volume['{name}']"
        if not isinstance(a, np.ndarray):
            raise _bad(f"{where}: must be a numpy array, got {type(a).__name__}")
        if a.ndim != 3:
            raise _bad(f"{where}: must be a 3-D array indexed [z, y, x], got shape {a.shape}")
        if min(a.shape) < 2:
            raise _bad(f"{where}: shape {a.shape}: every dimension needs at least 2 nodes")
        if not a.dtype.isnative and a.dtype.newbyteorder("=") in _VOLUME_DTYPES:
            a = a.astype(a.dtype.newbyteorder("="))
        if a.dtype not in _VOLUME_DTYPES:
            raise _bad(f"{where}: dtype {a.dtype} is not supported: give float32, uint8 or uint16 "
                       "(peakcast stores channels as float32: convert with a.astype(numpy.float32))")
        if first is None:
            first = (name, a.shape)
        elif a.shape != first[1]:
            raise _bad(f"{where}: shape {a.shape} differs from volume['{first[0]}']'s {first[1]}")
        out.append((name, a))
    return out


def _triple(value, what, default):
    if value is None:
        return default
    try:
        t = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise _bad(f"{what}: must be three numbers (x, y, z), got {value!r}") from None
    if len(t) != 3:
        raise _bad(f"{what}: must be three numbers (x, y, z), got {value!r}")
    return t


def _scene_args(scene, volume, spacing, origin, patch, overrides):
    path, text, name, base = _scene_source(scene)
    if patch is not None and not isinstance(patch, dict):
        raise _bad("patch: must be a dict (a JSON merge patch over the scene)")
    if volume is None and (spacing is not None or origin is not None):
        raise _bad("spacing, origin: apply to a volume= given as arrays only")
    return (path, text, name, base, "" if patch is None else _json_text(patch, "patch"), _overrides(overrides),
            _volume(volume), _triple(spacing, "spacing", (1.0, 1.0, 1.0)), _triple(origin, "origin", (0.0, 0.0, 0.0)))


def render(scene, volume=None, *, spacing=None, origin=None, patch=None, **overrides):
    """Renders a scene on the CPU reference renderer, as ``peakcast render`` does.

    Args:
        scene: a scene file path (``str``/``pathlib.Path``) or a scene ``dict``.
        volume: ``None`` (the scene's own ``"volume"``), or ``{channel name: array}`` (one array
            alone is channel ``"value"``) replacing the scene's ``"volume"`` block. Arrays are
            3-D, indexed ``[z, y, x]`` (shape ``(nz, ny, nx)``), float32, uint8 or uint16, in
            any memory order; every channel has the same shape. The channels the scene uses are
            copied once into float32 (peakcast's storage; within the memory budget), so
            changing an array later changes nothing.
        spacing: ``(hx, hy, hz)`` of the arrays' nodes, world units (default 1, 1, 1).
        origin: ``(ox, oy, oz)``, the world position of node ``[0, 0, 0]`` (default 0, 0, 0).
        patch: a JSON merge patch (RFC 7386) over the scene, e.g. ``{"render": {"ert": 1e-3}}``;
            the overrides are applied after it.
        **overrides: the command's render options: ``mode``, ``dt``, ``ds``, ``tf_res``,
            ``size=(width, height)``, ``threads``, ``tile``, ``precision``, ``packet_math``,
            ``channel_layout``, ``volume_box``, ``simd`` (see ``OVERRIDES``).

    Returns:
        A dict: ``"rgba"`` float64 ``(H, W, 4)`` (RGB composited over the background, A =
        1 − T), ``"z"`` float64 ``(H, W)`` (t of the first contribution, +inf where none),
        ``"z_hit"`` float64 ``(H, W)`` (t where 1 − T first reaches 0.05), ``"samples"``
        uint32 ``(H, W)`` (TF classifications), ``"stats"`` (the keys of the command's
        ``OUT.json`` ``"stats"``), ``"scene"`` (the resolved scene, every default filled in),
        ``"scene_hash"``, ``"timings"``, ``"sanitized_voxels"`` and ``"warnings"``. The arrays
        hold the renderer's own buffers (no copy). Warnings are also issued through
        ``warnings.warn``.

    Raises:
        Error: with the command's message; ``kind`` ``"bad_input"`` (exit code 2) for a bad
            scene, option or array. Interrupted: on Ctrl-C, within about a second.
    """
    _need_numpy("render")
    r = _call(_peakcast.render, *_scene_args(scene, volume, spacing, origin, patch, overrides))
    for key in ("stats", "scene", "timings", "sanitized_voxels"):
        r[key] = json.loads(r[key])
    for channel, counts in r["sanitized_voxels"].items():
        if any(counts.values()):
            warnings.warn(f"peakcast: channel '{channel}': replaced {counts['nan']} NaN, {counts['neg_inf']} -Inf and "
                          f"{counts['pos_inf']} +Inf voxels (docs/algorithms.md §1.2)", stacklevel=2)
    stats = r["stats"]
    if stats.get("tf_sample_cap_hits"):
        x, y = stats["first_capped_pixel"]
        warnings.warn(f"peakcast: {stats['tf_sample_cap_hits']} segments on {stats['rays_capped']} rays hit "
                      f"render.max_tf_samples; the first is at pixel ({x}, {y}): probe it", stacklevel=2)
    for w in r["warnings"]:
        warnings.warn(f"peakcast: {w}", stacklevel=2)
    return r


def probe(scene, pixel, volume=None, *, spacing=None, origin=None, patch=None, only_contributing=False, **overrides):
    """Traces one pixel's ray with the renderer's own code path, as ``peakcast probe`` does.

    Args:
        scene, volume, spacing, origin, patch, **overrides: as for ``render``.
        pixel: ``(x, y)``, column and row, row 0 at the top: the pixel ``render(...)["rgba"][y, x]``.
        only_contributing: leave out the segments with α = 0.

    Returns:
        The command's probe JSON as a dict: ``"pixel"``, ``"ray"`` (``t_in``, ``t_out``, ``dt``, ...),
        ``"segments"`` (each with ``i``, ``t0``, ``t1``, ``ell``, ``f0``, ``f1``, ``alpha``,
        ``color`` (premultiplied), ``acc_color``, ``transmittance``, ...) and ``"result"``,
        whose ``"rgba"`` equals the rendered pixel bit for bit.

    Raises:
        Error: as ``render``; a pixel outside the image is bad input naming ``pixel``.
    """
    _need_numpy("probe")
    try:
        x, y = pixel
        x, y = int(x), int(y)
    except (TypeError, ValueError):
        raise _bad(f"pixel: {pixel!r} is not (x, y)") from None
    args = _scene_args(scene, volume, spacing, origin, patch, overrides)
    return json.loads(_call(_peakcast.probe, *args, x, y, bool(only_contributing)))


def _image(image, what):
    if isinstance(image, (str, os.PathLike)):
        return os.fspath(image)
    z = None
    if isinstance(image, dict):
        if "rgba" not in image:
            raise _bad(f"{what}: a dict must hold 'rgba' (a render() result)")
        rgba, z = image["rgba"], image.get("z")
    else:
        rgba = image
    rgba = np.asarray(rgba, dtype=np.float64)
    if rgba.ndim == 3 and rgba.shape[2] == 3:  # no alpha: A = 1, as an EXR without one
        rgba = np.concatenate([rgba, np.ones(rgba.shape[:2] + (1,))], axis=2)
    if rgba.ndim != 3 or rgba.shape[2] != 4:
        raise _bad(f"{what}: rgba must have the shape (height, width, 4) or (height, width, 3), got {rgba.shape}")
    return (np.ascontiguousarray(rgba), None if z is None else np.ascontiguousarray(z, dtype=np.float64))


def compare(a, b, threshold=1e-2, *, allow_fraction=None, ssim_min=None):
    """Image-quality metrics of test image ``a`` against reference ``b``, as ``peakcast compare``.

    Args:
        a, b: a ``render()`` result (its ``"rgba"`` and ``"z"``), an RGBA or RGB array
            ``(H, W, 4|3)`` (RGB: alpha 1), or an EXR path.
        threshold: a pixel is above when some RGBA value differs by more than this.
        allow_fraction: pass while at most this fraction of the pixels is above (default: none).
        ssim_min: also require SSIM ≥ this.

    Returns:
        The command's ``--json`` record without FLIP, feature scores or per-image statistics:
        ``"size"``, ``"metrics"`` (``max_abs``, ``max_abs_pixel`` (x, y), ``max_abs_channel``,
        ``mean_abs``, ``rmse``, ``psnr``, ``ssim``, ``pixels_above``, ``frac_above``,
        ``feature_recall``, ...; None where not finite, e.g. ``psnr`` of identical images),
        ``"criteria"``, ``"pass"`` and ``"depth"`` (when both have Z, else None).
    """
    _need_numpy("compare")
    for name, v in (("threshold", threshold), ("allow_fraction", allow_fraction), ("ssim_min", ssim_min)):
        if v is not None and (isinstance(v, bool) or not isinstance(v, _numbers())):
            raise _bad(f"{name}: must be a number, got {v!r}")
    return json.loads(_call(_peakcast.compare, _image(a, "a"), _image(b, "b"), float(threshold),
                            None if allow_fraction is None else float(allow_fraction),
                            None if ssim_min is None else float(ssim_min)))


def gen(name, dims=None, seed=1, params=None, channels=None):
    """Generates one of the synthetic data sets (``peakcast gen``; data_gen/README.md).

    Args:
        name: a generator (``generators()`` lists them).
        dims: ``None`` or ``"full"`` (its full resolution), ``"small"`` (its small preset), or
            ``(nx, ny, nz)`` nodes, each ≥ 2.
        seed: an integer in [0, 2^63).
        params: ``{name: number}``, the generator's parameters (defaults for the rest).
        channels: the channel names to generate (default: all).

    Returns:
        ``{channel: float32 array}``, each indexed ``[z, y, x]`` (shape ``(nz, ny, nx)``), spacing
        1 and origin 0: ready for ``render(scene, volume=...)``. The arrays hold the generated
        buffers (no copy).
    """
    _need_numpy("gen")
    small = False
    if dims is None or dims == "full":
        dims = None
    elif dims == "small":
        small, dims = True, None
    else:
        try:
            dims = tuple(int(d) for d in dims)
        except (TypeError, ValueError):
            raise _bad(f"gen {name}: dims: {dims!r} is not (nx, ny, nz), 'small' or 'full'") from None
        if len(dims) != 3:
            raise _bad(f"gen {name}: dims: {dims!r} is not (nx, ny, nz), 'small' or 'full'")
    if isinstance(seed, bool) or not isinstance(seed, _ints()):
        raise _bad(f"gen {name}: seed: must be an integer, got {seed!r}")
    if params is not None and not isinstance(params, dict):
        raise _bad(f"gen {name}: params: must be a dict {{name: number}}")
    out = _call(_peakcast.gen, str(name), dims, small, int(seed), "" if params is None else _json_text(params, "params"),
                [] if channels is None else [str(c) for c in channels])
    return dict(out)


def generators():
    """The names of the data_gen generators, in ``peakcast gen --list`` order."""
    return list(_peakcast.generator_names())


def conformance_check(dir, suite=None, only=None, probe=True, report=None):
    """Judges ``dir/NAME.exr`` against the conformance suite's references, as
    ``peakcast conformance check`` (eval/conformance/README.md).

    Args:
        dir: the folder with one EXR per scene.
        suite: the suite folder (default: this source tree's eval/conformance).
        only: scene names to check (default: all).
        probe: trace the first failing pixel of each failing scene with the reference.
        report: a folder to write report.json and report.md into (default: write nothing).

    Returns:
        The report as a dict: ``"passed"``, ``"scenes_checked"``, and ``"scenes"``, each with
        its ``"verdict"`` (pass, fail, missing, unreadable), metrics and, when failing, the
        ``"first_failing_pixel"`` with the reference's trace. A failing scene is a verdict,
        not an error.
    """
    return json.loads(_call(_peakcast.conformance_check, os.fspath(dir), "" if suite is None else os.fspath(suite),
                            [] if only is None else [str(n) for n in only], bool(probe),
                            "" if report is None else os.fspath(report)))


def demo_scene():
    """The scene of ``peakcast demo`` (a 128³ Marschner–Lobb field, shaded) as a new dict."""
    return json.loads(_peakcast.demo_scene())


def set_max_memory(size):
    """Sets the memory budget (the command's ``--max-memory``): bytes as an int, or a size such as
    ``"512M"`` or ``"8G"``; ``None`` restores the default (half the physical memory). Returns
    the budget in bytes. Volumes, tables and films above it are refused as bad input."""
    if size is not None and not isinstance(size, str) and (isinstance(size, bool) or not isinstance(size, int)):
        raise _bad(f"max_memory: {size!r} is not a size (bytes, or e.g. '512M')")
    return _call(_peakcast.set_max_memory, size if size is None or isinstance(size, str) else int(size))


def max_memory():
    """The memory budget in force, in bytes."""
    return _peakcast.max_memory()
