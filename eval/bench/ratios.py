#!/usr/bin/env python3
"""Prints the ratios that matter from one peakcast_bench JSON run (README.md).

    python3 eval/bench/ratios.py bench.json

Every ratio is between rows of the same run (items = TF samples in every row):
  * postclass / roofline: roofline/postclass items/s over roofline/trilinear-gather items/s,
    per lane (same volume, rays and Δt; the target is >= 50%);
  * mode / postclass at equal Δt, march rows: samples/s ratio and time ratio (time per pass
    over the same rays: how much longer the mode takes);
  * float / double per mode: items/s of the float row over the double row (segment, march,
    frame at 1 thread);
  * 2 threads / 1 thread per mode and lane: items/s of the frame rows;
  * packet / float per mode (march, frame at 1 thread, roofline) and per ISA (packet-isa
    rows over march/<mode>/float): the packet lane's speed-up on one core.
Rows repeated with --benchmark_repetitions are summarised by their median. Python 3 standard
library only.
"""

import json
import statistics
import sys


def load(path):
    with open(path, encoding="utf-8") as f:
        doc = json.load(f)
    rows = {}
    errors = []
    for b in doc.get("benchmarks", []):
        if b.get("run_type", "iteration") != "iteration":
            continue  # aggregates: recomputed below from the repetitions
        name = b.get("run_name", b["name"])
        # items/s follows the row's clock: real time for the frame rows, else CPU time.
        clock = "cpu_time"
        if name.endswith("/real_time"):
            name = name[: -len("/real_time")]
            clock = "real_time"
        b["_time"] = b[clock]
        if b.get("error_occurred"):
            errors.append((name, b.get("error_message", "")))
            continue
        rows.setdefault(name, []).append(b)
    summary = {}
    for name, runs in rows.items():
        ips = [r.get("items_per_second", 0.0) for r in runs]
        t = [r["_time"] for r in runs]
        summary[name] = {"ips": statistics.median(ips), "time": statistics.median(t),
                         "unit": runs[0].get("time_unit", "ns")}
    return doc.get("context", {}), summary, errors


def ratio(a, b):
    return a / b if b else float("nan")


def lanes_of(summary, kind):
    lanes = set()
    for name in summary:
        parts = name.split("/")
        if parts[0] == kind and len(parts) >= 3:
            lanes.add(parts[2])
    return [l for l in ("double", "float") if l in lanes] + sorted(lanes - {"double", "float"})


# modes.h's order (rows may come shuffled by --benchmark_enable_random_interleaving); a mode
# not listed here follows, alphabetically.
MODE_ORDER = ["postclass", "preclass", "preint", "chord-integrate", "preint-box", "peak1d", "peak-separable",
              "peak-chord", "peak-spline", "peak-dda", "peak-wu", "peak-slab"]


def modes_of(summary, kind):
    modes = set()
    for name in summary:
        parts = name.split("/")
        if parts[0] == kind and len(parts) >= 3:
            modes.add(parts[1])
    known = [m for m in MODE_ORDER if m in modes]
    return known + sorted(modes - set(known))


def main(argv):
    if len(argv) != 2:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    ctx, s, errors = load(argv[1])
    print(f"# {ctx.get('date', '?')}  host {ctx.get('host_name', '?')}  {ctx.get('num_cpus', '?')} CPUs "
          f"@ {ctx.get('mhz_per_cpu', '?')} MHz  load {ctx.get('load_avg', '?')}")
    for name, msg in errors:
        print(f"ERROR {name}: {msg}")

    print("\n## postclass / roofline (samples/s, same volume, rays, dt)")
    for lane in lanes_of(s, "roofline"):
        g, p = s.get(f"roofline/trilinear-gather/{lane}"), s.get(f"roofline/postclass/{lane}")
        if g and p:
            print(f"  {lane:8s} {100 * ratio(p['ips'], g['ips']):6.1f} %   "
                  f"(gather {g['ips'] / 1e6:.2f} M/s, postclass {p['ips'] / 1e6:.2f} M/s)")

    print("\n## mode / postclass at equal dt, march rows (samples/s ratio; time ratio)")
    for lane in lanes_of(s, "march"):
        base = s.get(f"march/postclass/{lane}")
        if not base or not any(s.get(f"march/{m}/{lane}") for m in modes_of(s, "march") if m != "postclass"):
            continue
        print(f"  [{lane}]")
        for mode in modes_of(s, "march"):
            r = s.get(f"march/{mode}/{lane}")
            if r and mode != "postclass":
                print(f"    {mode:16s} samples/s x{ratio(r['ips'], base['ips']):6.3f}   time x{ratio(r['time'], base['time']):7.2f}")
    for lane in lanes_of(s, "frame"):
        base, pc = s.get(f"frame/postclass/{lane}/threads:1"), s.get(f"frame/peak-chord/{lane}/threads:1")
        if base and pc:
            print(f"  frame peak-chord/postclass [{lane}, 1 thread]: samples/s x{ratio(pc['ips'], base['ips']):.3f}, "
                  f"time x{ratio(pc['time'], base['time']):.2f}")

    for kind, suffix in (("segment", ""), ("march", ""), ("frame", "/threads:1")):
        lanes = lanes_of(s, kind)
        others = [l for l in lanes if l != "double"]
        if "double" not in lanes or not others:
            continue
        print(f"\n## lane / double, {kind} rows{(' (' + suffix[1:] + ')') if suffix else ''} (samples/s)")
        print("    " + " " * 16 + "".join(f"{l + '/double':>20s}" for l in others))
        for mode in modes_of(s, kind):
            d = s.get(f"{kind}/{mode}/double{suffix}")
            if not d:
                continue
            cells = []
            for l in others:
                r = s.get(f"{kind}/{mode}/{l}{suffix}")
                cells.append(f"{ratio(r['ips'], d['ips']):20.3f}" if r else f"{'-':>20s}")
            print(f"    {mode:16s}" + "".join(cells))

    print("\n## packet / float (samples/s, one core)")
    for kind, suffix in (("march", ""), ("frame", "/threads:1")):
        for mode in modes_of(s, kind):
            f, p = s.get(f"{kind}/{mode}/float{suffix}"), s.get(f"{kind}/{mode}/packet{suffix}")
            if f and p:
                print(f"    {kind:8s} {mode:16s} x{ratio(p['ips'], f['ips']):.3f}")
    for row in ("trilinear-gather", "postclass"):
        f, p = s.get(f"roofline/{row}/float"), s.get(f"roofline/{row}/packet")
        if f and p:
            print(f"    roofline {row:16s} x{ratio(p['ips'], f['ips']):.3f}")
    for kind in ("march", "roofline"):
        p, l = s.get(f"{kind}/postclass/packet"), s.get(f"{kind}/postclass/packet-libm")
        if p and l:
            print(f"    {kind:8s} postclass packet_math simd / libm x{ratio(p['ips'], l['ips']):.3f}")
    for name in sorted(n for n in s if n.startswith("packet-isa/")):
        _, mode, target = name.split("/")[:3]
        f = s.get(f"march/{mode}/float")
        if f:
            print(f"    packet-isa {mode:12s} {target:8s} x{ratio(s[name]['ips'], f['ips']):.3f}")

    print("\n## 2 threads / 1 thread, frame rows (samples/s)")
    for lane in lanes_of(s, "frame"):
        print(f"  [{lane}]")
        for mode in modes_of(s, "frame"):
            one, two = s.get(f"frame/{mode}/{lane}/threads:1"), s.get(f"frame/{mode}/{lane}/threads:2")
            if one and two:
                print(f"    {mode:16s} x{ratio(two['ips'], one['ips']):.3f}")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
