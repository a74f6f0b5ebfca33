"""Overlays of the position errors of several runs of the same timing (paper Fig. 9 style).

usage: compare.py COMPARE_DIR
reads COMPARE_DIR/compare.json (written by mrvs_compare: the runs' labels and folders, the common timing)
and each run's errors.csv and summary.json, and writes
  COMPARE_DIR/compare_errors.png  e_x and e_y of every run over the whole run, on one time axis
  COMPARE_DIR/compare_steady.png  the same over the last base period T0 (steady state), with each run's
                                  rejection points t = i Ty + nu_k Ty marked
Lines with more samples than the plot has pixel columns are drawn from the minimum and maximum of each
column (in their time order), which draws the same pixels as every sample and keeps 40 000-row runs fast.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PROG = "compare.py"
DPI = 110
FIGSIZE = (10, 6)


def fail(message, code=2):
    print(f"{PROG}: {message}", file=sys.stderr)
    sys.exit(code)


def load_errors(path):
    """t_sec, e_x, e_y of an errors.csv (the other columns are not read)."""
    with open(path) as f:
        header = f.readline().strip().split(",")
    try:
        cols = [header.index(c) for c in ("t_sec", "e_x", "e_y")]
    except ValueError:
        fail(f"{path}: no t_sec, e_x or e_y column")
    data = np.loadtxt(path, delimiter=",", skiprows=1, usecols=cols, ndmin=2)
    if data.shape[0] == 0:
        fail(f"{path}: no rows")
    return data[:, 0], data[:, 1], data[:, 2]


def decimate(t, y, columns):
    """At most about 8 * columns points that draw the same line as (t, y) on `columns` pixel columns:
    per column of samples, its minimum and maximum in their time order (first and last sample kept)."""
    n = t.size
    bins = 4 * columns  # four bins per pixel column: the extremes land in the pixels they would
    if n <= 4 * bins:
        return t, y
    k = n // bins
    m = bins * k
    yy = y[:m].reshape(bins, k)
    base = np.arange(bins) * k
    lo = base + np.argmin(yy, axis=1)
    hi = base + np.argmax(yy, axis=1)
    idx = np.stack([np.minimum(lo, hi), np.maximum(lo, hi)], axis=1).ravel()
    if m < n:  # the rest, one more bin
        rest = y[m:]
        a, b = m + int(np.argmin(rest)), m + int(np.argmax(rest))
        idx = np.concatenate([idx, [min(a, b), max(a, b)]])
    idx = np.unique(np.concatenate([[0], idx, [n - 1]]))
    return t[idx], y[idx]


def rejection_points(timing, t_from, t_to):
    """t = i Ty + nu_k Ty in [t_from, t_to]: where the design's error is zero."""
    ty = timing["output_period_sec"]
    nu = timing.get("nu") or [1.0]
    marks = []
    i0 = int(np.floor(t_from / ty)) - 1
    i1 = int(np.ceil(t_to / ty)) + 1
    for i in range(i0, i1):
        for v in nu:
            tk = (i + v) * ty
            if t_from - 1e-9 <= tk <= t_to + 1e-9:
                marks.append(tk)
    return np.array(sorted(set(marks)))


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        fail("usage: compare.py COMPARE_DIR")
    out = argv[1]
    try:
        with open(os.path.join(out, "compare.json")) as f:
            meta = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"cannot read {os.path.join(out, 'compare.json')}: {e}")
    runs = []
    for r in meta.get("runs", []):
        d = r["dir"]
        try:
            with open(os.path.join(d, "summary.json")) as f:
                summary = json.load(f)
        except (OSError, ValueError) as e:
            fail(f"cannot read {os.path.join(d, 'summary.json')}: {e}")
        t, ex, ey = load_errors(os.path.join(d, "errors.csv"))
        runs.append({"label": r["label"], "controller": r.get("controller", ""), "summary": summary,
                     "t": t, "e": (ex, ey)})
    if not runs:
        fail("compare.json names no runs")
    colors = [f"C{i % 10}" for i in range(len(runs))]
    columns = int(FIGSIZE[0] * DPI)
    name = meta.get("name") or " vs ".join(r["label"] for r in runs)

    # The whole run.
    fig, axes = plt.subplots(2, 1, figsize=FIGSIZE, sharex=True)
    switches = 0
    for r, c in zip(runs, colors):
        for ax, e in zip(axes, r["e"]):
            td, ed = decimate(r["t"], 1e3 * e, columns)
            ax.plot(td, ed, lw=0.8, color=c, label=f"{r['label']} ({r['controller']})")
        sw = r["summary"].get("errors", {}).get("switch_instant_sec")
        if sw is not None:
            for ax in axes:
                ax.axvline(sw, color=c, lw=0.7, ls=":")
            axes[0].annotate(f"switch ({r['label']})", (sw, 0.04 + 0.07 * switches),
                             xycoords=("data", "axes fraction"), xytext=(4, 0), textcoords="offset points",
                             fontsize=8, color=c)
            switches += 1
    for ax, axis in zip(axes, ("X", "Y")):
        ax.set_ylabel(f"{axis}o - {axis}c [mm]")
        ax.axhline(0.0, color="k", lw=0.4)
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[0].set_title(f"Position error: {name}")
    axes[1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "compare_errors.png"), dpi=DPI)
    plt.close(fig)

    # Steady state: the last base period (the longest T0 of the runs) before the common end.
    t_end = min(float(r["t"][-1]) for r in runs)
    t0s = [r["summary"]["timing"].get("base_period_sec") for r in runs]
    t0 = max((x for x in t0s if isinstance(x, (int, float)) and x > 0), default=None)
    if t0 is None:
        t0 = t_end - max(float(r["t"][0]) for r in runs)
    t_from = t_end - t0
    fig, axes = plt.subplots(2, 1, figsize=FIGSIZE, sharex=True)
    for r, c in zip(runs, colors):
        t = r["t"]
        sel = (t >= t_from - 1e-9) & (t <= t_end + 1e-9)
        marks = rejection_points(r["summary"]["timing"], t_from, t_end)
        m = r["summary"]["timing"].get("M", 1)
        every = f"Ty/{m}" if isinstance(m, (int, float)) and m > 1 else "Ty"
        for k, (ax, e) in enumerate(zip(axes, r["e"])):
            td, ed = decimate(t[sel], 1e3 * e[sel], columns)
            ax.plot(td, ed, lw=1.0, color=c, label=f"{r['label']} ({r['controller']})")
            if marks.size:
                ax.plot(marks, 1e3 * np.interp(marks, t, e), "o", ms=3.5, mfc="none", color=c, mew=0.8,
                        label=f"{r['label']} at its rejection points (every {every})" if k == 0 else None)
    for ax, axis in zip(axes, ("X", "Y")):
        ax.set_ylabel(f"{axis}o - {axis}c [mm]")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=7)
    axes[0].set_title(f"Steady state (last base period T0 = {t0:g} s): {name}")
    axes[1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "compare_steady.png"), dpi=DPI)
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
