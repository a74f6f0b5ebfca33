"""Bode plot of the simulated arm's inner loop against eq (26) and the exact sampled model.

usage: arm_response.py DIR [--wait]
reads DIR/arm_response.csv, DIR/arm_response_cases.csv and DIR/arm_response.json (mrvs_analyze
arm-response) and writes DIR/arm_response.png: left, gain and phase of each axis (measured, eq (26),
sampled model); right, the error of measured against eq (26) for every case (20 % inertia and payload
mismatch, with and without the disturbance observer), with the bound of 0.5 dB and 5 deg up to 10 Hz.
With --wait it starts before the data exist (mrvs_analyze starts it beside the simulation, so that its
imports overlap it): it reads one line from stdin and plots on "go"; on anything else, or the end of its
input, it exits without writing anything.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def column(rows, name):
    return np.array([float(r[name]) for r in rows])


def main():
    args = [a for a in sys.argv[1:] if a != "--wait"]
    if len(args) != 1:
        sys.exit(__doc__)
    if "--wait" in sys.argv[1:] and sys.stdin.readline().strip() != "go":
        return
    out = args[0]
    with open(os.path.join(out, "arm_response.json")) as f:
        summary = json.load(f)
    bound = summary["bound"]
    main_rows = read_rows(os.path.join(out, "arm_response.csv"))
    case_rows = read_rows(os.path.join(out, "arm_response_cases.csv"))

    fig, ax = plt.subplots(2, 2, figsize=(13, 8), sharex=True)
    colors = {0: "tab:blue", 1: "tab:orange"}
    for axis, label in ((0, "X"), (1, "Y")):
        rows = [r for r in main_rows if int(float(r["axis"])) == axis]
        f = column(rows, "freq_hz")
        c = colors[axis]
        ax[0, 0].semilogx(f, column(rows, "gain_db"), "o", ms=3, color=c, label=f"{label}: measured (simulated arm)")
        ax[0, 0].semilogx(f, column(rows, "model_gain_db"), "-", lw=1, color=c, label=f"{label}: eq (26)")
        ax[0, 0].semilogx(f, column(rows, "sampled_gain_db"), "--", lw=1, color="k" if axis else "grey",
                          label=f"{label}: sampled 1 ms model")
        ax[1, 0].semilogx(f, column(rows, "phase_deg"), "o", ms=3, color=c)
        ax[1, 0].semilogx(f, column(rows, "model_phase_deg"), "-", lw=1, color=c)
        ax[1, 0].semilogx(f, column(rows, "sampled_phase_deg"), "--", lw=1, color="k" if axis else "grey")
    ax[0, 0].set_ylabel("gain [dB]")
    ax[1, 0].set_ylabel("phase [deg]")
    ax[1, 0].set_xlabel("frequency [Hz]")
    ax[0, 0].set_title(f"{summary['scenario']}: x_c / x_c^ref, arm period {summary['arm_period_sec'] * 1e3:g} ms")
    ax[0, 0].legend(fontsize=7)

    names = []
    for r in case_rows:
        if r["case"] not in names:
            names.append(r["case"])
    cmap = plt.get_cmap("tab10")
    for i, name in enumerate(names):
        rows = [r for r in case_rows if r["case"] == name]
        style = "--" if name.endswith("_no_dob") else "-"
        color = cmap(i // 2)
        for axis in (0, 1):
            ar = [r for r in rows if int(float(r["axis"])) == axis]
            f = column(ar, "freq_hz")
            ge = column(ar, "gain_db") - column(ar, "model_gain_db")
            pe = column(ar, "phase_deg") - column(ar, "model_phase_deg")
            lab = name if axis == 0 else None
            ax[0, 1].semilogx(f, ge, style, lw=1, color=color, label=lab, marker="." if axis else None, ms=3)
            ax[1, 1].semilogx(f, pe, style, lw=1, color=color, marker="." if axis else None, ms=3)
    for a, b in ((ax[0, 1], bound["gain_db"]), (ax[1, 1], bound["phase_deg"])):
        a.hlines([-b, b], 0, bound["up_to_hz"], colors="r", lw=0.8)
        a.axvline(bound["up_to_hz"], color="r", lw=0.5, ls=":")
    ax[0, 1].set_ylabel("measured - eq (26) gain [dB]")
    ax[1, 1].set_ylabel("measured - eq (26) phase [deg]")
    ax[1, 1].set_xlabel("frequency [Hz]")
    ax[0, 1].set_title("cases: with the observer (solid), without (dashed); dots: Y")
    ax[0, 1].legend(fontsize=7)
    for a in ax.flat:
        a.grid(True, which="both", lw=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "arm_response.png"), dpi=110)


if __name__ == "__main__":
    main()
