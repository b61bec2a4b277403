#!/usr/bin/env python3
"""Plots of a peakcast sweep (DIR/results.csv, eval/sweep/results_table.h columns) into
DIR/figures/, one set per scene:

  <scene>_pareto.png      RMSE against median time, every configuration, the Pareto front
                          (no other configuration is both faster and more accurate) drawn
  <scene>_error_dt.png    RMSE against Δt per mode (log-log), the speed-for-accuracy trade
  <scene>_time_ds.png     median time against Δs per Δs-stepping mode (when Δs was swept)
  <scene>_time_w.png      median time against W per mode (when W was swept)
  <scene>_f1_time.png     feature F1 (docs/algorithms.md §13.1) against median time, with the
                          Pareto front (higher F1 is better), when the rows carry it
  <scene>_flip_time.png   mean LDR-FLIP against the postclass truth against median time,
                          with the Pareto front, when the rows carry it

Prints a JSON summary (files written, points per plot) on stdout. Needs matplotlib
(Debian: python3-matplotlib).
"""
import csv
import json
import math
import os
import sys
from collections import defaultdict

try:
    import matplotlib
except ImportError:
    sys.exit("plot_sweep.py: needs matplotlib (Debian: apt-get install python3-matplotlib; or pip install matplotlib)")

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_rows(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k in ("dt", "time_median_s", "rmse"):
            r[k] = float(r[k])
        r["ds"] = float(r["ds"]) if r["ds"] else None
        r["tf_res"] = int(r["tf_res"]) if r["tf_res"] else None
        for k in ("feat_f1", "flip_gt"):  # empty or nan where a row has none
            v = r.get(k, "")
            r[k] = float(v) if v not in ("", "nan") else None
    return rows


def pareto_front(points):
    """Points (time, error, label) not dominated by any other (faster and at most as wrong)."""
    front, best = [], math.inf
    for p in sorted(points, key=lambda p: (p[0], p[1])):
        if p[1] < best:
            front.append(p)
            best = p[1]
    return front


def label(r):
    parts = [r["mode"], "Δt %g" % r["dt"]]
    if r["ds"] is not None:
        parts.append("Δs %g" % r["ds"])
    if r["tf_res"] is not None:
        parts.append("W %d" % r["tf_res"])
    if r["precision"] != "double":
        parts.append(r["precision"])
    return ", ".join(parts)


def main():
    if len(sys.argv) != 2:
        print("usage: plot_sweep.py SWEEP_DIR", file=sys.stderr)
        return 2
    out_dir = sys.argv[1]
    csv_path = os.path.join(out_dir, "results.csv")
    if not os.path.exists(csv_path):
        print("plot_sweep.py: %s: no results.csv (run `peakcast sweep` first)" % csv_path, file=sys.stderr)
        return 2
    rows = [r for r in read_rows(csv_path) if r["rmse"] > 0 and r["time_median_s"] > 0]
    fig_dir = os.path.join(out_dir, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    summary = {"files": [], "points": {}}
    by_scene = defaultdict(list)
    for r in rows:
        by_scene[r["scene"]].append(r)

    def save(fig, name, points):
        path = os.path.join(fig_dir, name)
        tmp = path + ".tmp.png"
        fig.savefig(tmp, dpi=110, bbox_inches="tight")
        plt.close(fig)
        os.replace(tmp, path)  # whole or not at all
        summary["files"].append(name)
        summary["points"][name] = points

    for scene, rs in sorted(by_scene.items()):
        stem = os.path.splitext(scene)[0]
        modes = sorted({r["mode"] for r in rs})
        colours = {m: plt.cm.tab10(i % 10) for i, m in enumerate(modes)}

        # Pareto: error against time.
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        for m in modes:
            pts = [(r["time_median_s"], r["rmse"]) for r in rs if r["mode"] == m]
            ax.scatter([p[0] for p in pts], [p[1] for p in pts], color=colours[m], label=m, s=22)
        front = pareto_front([(r["time_median_s"], r["rmse"], label(r)) for r in rs])
        ax.plot([p[0] for p in front], [p[1] for p in front], "k--", lw=1, label="Pareto front")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("median render time (s)")
        ax.set_ylabel("RMSE vs ground truth")
        ax.set_title("%s: error against time" % scene)
        ax.legend(fontsize=7)
        save(fig, stem + "_pareto.png", len(rs))
        summary.setdefault("pareto_front", {})[scene] = [p[2] for p in front]

        # Error against Δt per mode (one line per mode and Δs/W/precision setting).
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        series = defaultdict(list)
        for r in rs:
            series[(r["mode"], r["ds"], r["tf_res"], r["precision"], r["peak_opacity"])].append(r)
        for key, s in sorted(series.items(), key=lambda kv: str(kv[0])):
            s.sort(key=lambda r: r["dt"])
            name = key[0] + ("" if key[1] is None else ", Δs %g" % key[1]) + ("" if key[2] is None else ", W %d" % key[2])
            ax.plot([r["dt"] for r in s], [r["rmse"] for r in s], "o-", color=colours[key[0]], label=name, ms=4)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("Δt (world units)")
        ax.set_ylabel("RMSE vs ground truth")
        ax.set_title("%s: error against Δt" % scene)
        ax.legend(fontsize=7)
        save(fig, stem + "_error_dt.png", len(series))

        for param, fname, xlabel in (("ds", "_time_ds.png", "Δs (texels)"), ("tf_res", "_time_w.png", "W (texels)")):
            swept = defaultdict(list)
            for r in rs:
                if r[param] is not None:
                    swept[(r["mode"], r["dt"])].append(r)
            swept = {k: v for k, v in swept.items() if len({r[param] for r in v}) > 1}
            if not swept:
                continue
            fig, ax = plt.subplots(figsize=(6.4, 4.4))
            for (m, dt), s in sorted(swept.items()):
                s.sort(key=lambda r: r[param])
                ax.plot([r[param] for r in s], [r["time_median_s"] for r in s], "o-", color=colours[m],
                        label="%s, Δt %g" % (m, dt), ms=4)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel(xlabel)
            ax.set_ylabel("median render time (s)")
            ax.set_title("%s: time against %s" % (scene, xlabel.split(" ")[0]))
            ax.legend(fontsize=7)
            save(fig, stem + fname, len(swept))
        # Feature F1 and FLIP against time (§13.1), markers by peak-opacity rule.
        for col, fname, ylabel, higher in (("feat_f1", "_f1_time.png", "feature F1 vs feature truth", True),
                                           ("flip_gt", "_flip_time.png", "mean LDR-FLIP vs ground truth", False)):
            have = [r for r in rs if r[col] is not None]
            if not have:
                continue
            fig, ax = plt.subplots(figsize=(6.4, 4.4))
            markers = {"": "o", "constant": "^", "corrected": "s"}
            for m in modes:
                for rule, mk in markers.items():
                    pts = [r for r in have if r["mode"] == m and (r["peak_opacity"] or "") == rule]
                    if pts:
                        ax.scatter([r["time_median_s"] for r in pts], [r[col] for r in pts], color=colours[m], marker=mk,
                                   s=22, label=m + (" (%s)" % rule if rule else ""))
            sign = -1.0 if higher else 1.0
            front = pareto_front([(r["time_median_s"], sign * r[col], label(r)) for r in have])
            ax.plot([p[0] for p in front], [sign * p[1] for p in front], "k--", lw=1, label="Pareto front")
            ax.set_xscale("log")
            ax.set_xlabel("median render time (s)")
            ax.set_ylabel(ylabel)
            ax.set_title("%s: %s against time" % (scene, "F1" if higher else "FLIP"))
            ax.legend(fontsize=7)
            save(fig, stem + fname, len(have))
    print(json.dumps(summary, indent=2, ensure_ascii=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())
