"""Plots of a sweep (mrvs_sweep collect).

usage: sweep.py SWEEP_DIR [--report] [--wait]
reads SWEEP_DIR/sweep.json (the plan and the results) and writes, for each numeric swept key and each
metric with any value, SWEEP_DIR/<metric>_vs_<key>.png: the metric against the key, one line per value of
the other swept keys (categorical ones such as controller.type, and other numeric ones), the seeds of a
repeated point as the mean with its min-max band. With fig10_pipeline.csv, also fig10_pipeline.png: E_R(k)
through the pipeline beside the exact linear model, for both controllers (paper Fig. 10). With --report,
then SWEEP_DIR/sweep.html and each point's report.html (report.py sweep SWEEP_DIR) in the same process.
With --wait it starts before the data exist (mrvs_sweep run starts it beside the pool, so that its imports
overlap the points): it reads one line from stdin and plots on "go"; on anything else, or the end of its
input, it exits without writing anything.
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# The metrics worth a plot, with their axis labels and the factor to their unit.
METRICS = {
    "steady_rms_m": ("steady-state RMS error [mm]", 1e3),
    "steady_max_m": ("steady-state max error [mm]", 1e3),
    "settle_time_sec": ("settling time [s]", 1.0),
    "peak_after_switch_m": ("peak error after the switch [mm]", 1e3),
    "feature_error_rms_px": ("feature error RMS [px]", 1.0),
    "frames_invalid": ("frames without a valid feature", 1.0),
    "linear_steady_rms_m": ("exact linear model: steady-state RMS [mm]", 1e3),
    "steady_rms_vs_linear": ("steady RMS: pipeline / exact linear model", 1.0),
    "error_ratio_pipeline": ("E_R through the pipeline", 1.0),
    "error_ratio_analysis": ("E_R of the exact linear model", 1.0),
    "error_ratio_floor": ("E_R floor of the feature error", 1.0),
}
LOG_SCALE = {"error_ratio_pipeline", "error_ratio_analysis", "error_ratio_floor"}


def number(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def safe(name):
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name)


def plot_metric(out_dir, rows, key, metric, other_keys):
    label, scale = METRICS[metric]
    # line label (values of the other keys) -> x -> list of values (one per seed)
    lines = {}
    for r in rows:
        x = number(r["values"].get(key))
        y = r["metrics"].get(metric)
        if x is None or y is None or not isinstance(y, (int, float)) or not math.isfinite(y):
            continue
        name = ", ".join(f"{k}={r['values'].get(k, '')}" for k in other_keys)
        lines.setdefault(name, {}).setdefault(x, []).append(scale * y)
    if not lines:
        return None
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for name, points in sorted(lines.items()):
        xs = sorted(points)
        mean = [sum(points[x]) / len(points[x]) for x in xs]
        (line,) = ax.plot(xs, mean, marker="o", ms=3, lw=1.2, label=name or metric)
        if any(len(points[x]) > 1 for x in xs):
            ax.fill_between(xs, [min(points[x]) for x in xs], [max(points[x]) for x in xs], color=line.get_color(),
                            alpha=0.2, lw=0)
    values = [v for ln in lines.values() for p in ln.values() for v in p if v > 0]
    if metric in LOG_SCALE or (values and min(values) > 0 and max(values) / min(values) > 30):
        ax.set_yscale("log")
    ax.set_xlabel(key)
    ax.set_ylabel(label)
    ax.grid(True, alpha=0.3)
    seeds = "seed" in other_keys or any(len(p) > 1 for ln in lines.values() for p in ln.values())
    ax.set_title(f"{label} against {key}" + (" (mean of the seeds, band: min to max)" if seeds else ""), fontsize=10)
    if len(lines) > 1 or next(iter(lines)):
        ax.legend(fontsize=8)
    fig.tight_layout()
    path = os.path.join(out_dir, f"{safe(metric)}_vs_{safe(key)}.png")
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def plot_fig10(out_dir, results):
    path = os.path.join(out_dir, "fig10_pipeline.csv")
    if not os.path.exists(path):
        return None
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return None
    k = [number(r["k"]) for r in rows]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for col, style, label in (("analysis_multirate", "-", "multirate, exact linear model"),
                              ("pipeline_multirate", "o", "multirate, pipeline"),
                              ("analysis_single_rate", "--", "single rate, exact linear model"),
                              ("pipeline_single_rate", "s", "single rate, pipeline")):
        pts = [(x, number(r[col])) for x, r in zip(k, rows) if number(r[col]) is not None and number(r[col]) > 0]
        if pts:
            ax.plot([p[0] for p in pts], [p[1] for p in pts], style, lw=1.2, ms=5, label=label,
                    mfc="none" if style in "os" else None)
    floor = {}
    for r in results:
        k_r, f = number(r["values"].get("target.order")), r["metrics"].get("error_ratio_floor")
        if k_r is not None and isinstance(f, (int, float)) and math.isfinite(f) and f > 0:
            floor.setdefault(k_r, []).append(f)
    if floor:
        ks = sorted(floor)
        ax.plot(ks, [sum(floor[x]) / len(floor[x]) for x in ks], ":", color="grey", lw=1.2,
                label="floor of the feature error (its RMS / the target's)")
    ax.set_yscale("log")
    ax.set_xlabel("k (target at k w0)")
    ax.set_ylabel("E_R(k), eq (28)")
    ax.set_title("Error ratio through the whole pipeline beside the exact linear model (paper Fig. 10)", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    out = os.path.join(out_dir, "fig10_pipeline.png")
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out


def main():
    args = [a for a in sys.argv[1:] if a not in ("--report", "--wait")]
    if len(args) != 1:
        sys.exit(__doc__)
    report = "--report" in sys.argv[1:]
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    if report:
        import report as report_page  # noqa: F401: imported now, used after the plots
    if "--wait" in sys.argv[1:] and sys.stdin.readline().strip() != "go":
        return
    out_dir = args[0]
    with open(os.path.join(out_dir, "sweep.json")) as f:
        sweep = json.load(f)
    rows = [r for r in sweep.get("results", []) if r.get("status") == "done"]
    keys = [k for k in sweep.get("swept_keys", []) if k != "seed"]
    numeric = [k for k in keys if rows and all(number(r["values"].get(k)) is not None for r in rows)
               and len({r["values"].get(k) for r in rows}) > 1]
    # Remove what an earlier collect drew, so that no stale plot stays beside the new ones.
    for f in os.listdir(out_dir):
        if f.endswith(".png") and ("_vs_" in f or f == "fig10_pipeline.png"):
            os.remove(os.path.join(out_dir, f))
    # Zip keys go together: plotted against the first numeric one only, and never splitting lines.
    zipped = [k for k in sweep.get("zip_keys", []) if k in keys]
    zip_numeric = [k for k in numeric if k in zipped]
    written = []
    for key in numeric:
        if key in zipped and key != zip_numeric[0]:
            continue
        others = [k for k in keys if k != key and not (key in zipped and k in zipped)]
        for metric in sweep.get("metrics", []):
            if metric in METRICS:
                p = plot_metric(out_dir, rows, key, metric, others)
                if p:
                    written.append(p)
    p = plot_fig10(out_dir, rows)
    if p:
        written.append(p)
    print(f"sweep.py: {len(written)} plots in {out_dir}")
    if report:  # the sweep's pages, in this process (one Python start for all of a sweep's figures)
        import report as report_page  # noqa: E402

        sys.exit(report_page.main(["report.py", "sweep", out_dir]))


if __name__ == "__main__":
    main()
