"""Position error of the exact linear model of a scenario (paper Fig. 9 style).

usage: simulate_errors.py DIR
reads DIR/errors.csv and DIR/summary.json (mrvs_analyze simulate) and writes DIR/errors.png: the error
over the whole run (top) and over the last base period with the rejection points t = i Ty + nu_k Ty
marked (bottom).
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    d = np.genfromtxt(os.path.join(out, "errors.csv"), delimiter=",", names=True)
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    timing = summary["timing"]
    ty, t0 = timing["output_period_sec"], timing["base_period_sec"]
    t = d["t_sec"]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 7))
    a1.plot(t, 1e3 * d["e_x"], lw=0.8, label="Xo - Xc")
    a1.plot(t, 1e3 * d["e_y"], lw=0.8, label="Yo - Yc")
    sw = summary["errors"].get("switch_instant_sec")
    if sw is not None:
        a1.axvline(sw, color="k", lw=0.6, ls=":")
        a1.annotate("switch", (sw, 0), xytext=(4, 4), textcoords="offset points", fontsize=8)
    a1.set_xlabel("t [s]")
    a1.set_ylabel("error [mm]")
    a1.grid(True, alpha=0.3)
    a1.legend(fontsize=8)
    a1.set_title(f"{summary['scenario']}: {summary['controller']}, exact linear model")
    sel = t >= t[-1] - t0 - 1e-9
    a2.plot(t[sel], 1e6 * d["e_x"][sel], lw=1.0, label="Xo - Xc")
    marks = []
    i0 = int(np.ceil((t[-1] - t0) / ty - 1e-9))
    i1 = int(np.floor(t[-1] / ty + 1e-9))
    for i in range(i0, i1):
        for v in timing["nu"]:
            marks.append((i + v) * ty)
    marks = np.array(marks)
    if marks.size:
        a2.plot(marks, 1e6 * np.interp(marks, t, d["e_x"]), "o", ms=4, mfc="none", color="C3",
                label=f"rejection points t = i Ty + nu_k Ty (M = {timing['M']})")
    a2.set_xlabel("t [s]")
    a2.set_ylabel("Xo - Xc [um]")
    rms = summary["errors"]["steady_rms_m"]
    a2.set_title(f"steady state (last base period), RMS |e| = {rms * 1e6:.3g} um")
    a2.grid(True, alpha=0.3)
    a2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "errors.png"), dpi=110)


if __name__ == "__main__":
    main()
