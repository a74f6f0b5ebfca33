"""Plots of a pipeline run (paper Fig. 9 style), beside its exact linear counterpart.

usage: run_errors.py RUN_DIR LINEAR_ERRORS_CSV [--report] [--wait]
writes RUN_DIR/errors.png (error over the whole run, Fig. 9a) and RUN_DIR/errors_steady.png (the last base
period, with markers at the rejection points t = i Ty + nu_k Ty, Fig. 9b); with --report, then
RUN_DIR/report.html (report.py run RUN_DIR) in the same process. With --wait it starts before the run's data
exist (mrvs_run starts it beside the run, so that its imports overlap the run): it imports what it needs,
then reads one line from stdin, and plots on "go"; on anything else, or the end of its input, it exits
without writing anything.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load(path):
    # Only the three columns plotted (named in the header), read by loadtxt: ten times faster than
    # genfromtxt on the 1 ms logs.
    with open(path) as f:
        header = f.readline().strip().split(",")
    cols = [header.index(c) for c in ("t_sec", "e_x", "e_y")]
    data = np.loadtxt(path, delimiter=",", skiprows=1, usecols=cols, ndmin=2)
    return data[:, 0], data[:, 1], data[:, 2]


def main():
    args = sys.argv[1:]
    report = "--report" in args
    wait = "--wait" in args
    args = [a for a in args if a not in ("--report", "--wait")]
    if len(args) != 2:
        sys.exit(__doc__)
    if wait:
        import report as report_page  # noqa: F401: imported now, used after the run (sys.path: this folder)
        if sys.stdin.readline().strip() != "go":
            return
    run_dir, linear_csv = args
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)
    t, ex, ey = load(os.path.join(run_dir, "errors.csv"))
    lt, lex, ley = load(linear_csv)
    name = summary.get("scenario", "")
    ctrl = summary.get("controller", "")
    timing = summary["timing"]
    Ty, T0 = timing["output_period_sec"], timing["base_period_sec"]

    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    for ax, e, le, label in ((axes[0], ex, lex, "X"), (axes[1], ey, ley, "Y")):
        ax.plot(t, 1e3 * e, lw=0.8, label="pipeline (rendered images, arm)")
        ax.plot(lt, 1e3 * le, lw=0.8, ls="--", label="exact linear model")
        ax.set_ylabel(f"{label}o - {label}c [mm]")
        ax.grid(True, alpha=0.3)
    sw = summary.get("errors", {}).get("switch_instant_sec")
    if sw is not None:
        for ax in axes:
            ax.axvline(sw, color="k", lw=0.6, ls=":")
        axes[0].annotate("switch", (sw, 0), xytext=(4, 4), textcoords="offset points", fontsize=8)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[0].set_title(f"Position error, {name} ({ctrl})")
    axes[1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "errors.png"), dpi=110)
    plt.close(fig)

    # Steady state: the last base period, both axes, with the design's rejection points.
    t_end = t[-1]
    sel = t >= t_end - T0 - 1e-9
    lsel = lt >= lt[-1] - T0 - 1e-9
    nu = timing["nu"]
    marks = []
    i0 = int(np.ceil((t_end - T0) / Ty - 1e-9))
    i1 = int(np.floor(t_end / Ty + 1e-9))
    for i in range(i0, i1):
        for v in nu:
            tk = (i + v) * Ty
            if tk <= t_end + 1e-9:
                marks.append(tk)
    marks = np.array(marks)
    every = f"Ty/{timing['M']}" if timing["M"] > 1 else "Ty"
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    for ax, e, le, label in ((axes[0], ex, lex, "X"), (axes[1], ey, ley, "Y")):
        ax.plot(t[sel], 1e3 * e[sel], lw=1.0, label="pipeline (rendered images, arm)")
        ax.plot(lt[lsel], 1e3 * le[lsel], lw=1.0, ls="--", label="exact linear model")
        if marks.size:
            ax.plot(marks, 1e3 * np.interp(marks, t, e), "o", ms=4, mfc="none", color="C3",
                    label="pipeline at the rejection points")
            ax.plot(marks, 1e3 * np.interp(marks, lt, le), ".", ms=4, color="k",
                    label="linear model at the rejection points")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_ylabel(f"{label}o - {label}c [mm]")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[0].set_title(f"Steady state (last base period): markers at the rejection points t = i Ty + nu_k Ty "
                      f"(every {every}), where the design's error is zero")
    axes[0].title.set_fontsize(9)
    axes[1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "errors_steady.png"), dpi=110)
    plt.close(fig)
    if report:  # the run's page, in this process (one Python start for all of a run's figures)
        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        import report as report_page  # noqa: E402

        sys.exit(report_page.main(["report.py", "run", run_dir]))


if __name__ == "__main__":
    main()
