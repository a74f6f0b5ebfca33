"""Sensitivity S and complementary sensitivity T at the sampling instants (paper Fig. 8).

usage: frequency_response.py DIR
reads DIR/frequency_response.csv and DIR/frequency_response.json (mrvs_analyze frequency-response) and
writes DIR/frequency_response.png: (a) the feedback repetitive design, (b) the feedforward repetitive
design (its loop is C2's), (c) the single-rate repetitive design; |S| and |T| in dB.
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
    data = np.genfromtxt(os.path.join(out, "frequency_response.csv"), delimiter=",", names=True)
    with open(os.path.join(out, "frequency_response.json")) as f:
        summary = json.load(f)
    f = data["freq_hz"]
    panels = (("feedback", "(a) feedback repetitive"), ("feedforward", "(b) feedforward repetitive (C2)"),
              ("single_rate", "(c) single-rate repetitive"))
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6), sharey=True)
    t0 = summary["base_period_sec"]
    for ax, (key, title) in zip(axes, panels):
        ax.semilogx(f, np.maximum(data[f"S_{key}_db"], -80), lw=1.2, label="S")
        ax.semilogx(f, np.maximum(data[f"T_{key}_db"], -80), lw=1.2, ls="--", label="T")
        for k in summary["harmonics"]:
            ax.axvline(k / t0, color="grey", lw=0.5, ls=":")
        ax.axhline(0, color="k", lw=0.4)
        ax.set_title(title)
        ax.set_xlabel("frequency [Hz]")
        ax.grid(True, which="both", alpha=0.3)
        ax.set_xlim(f[0], summary["nyquist_hz"])
        ax.legend(fontsize=8, loc="lower right")
    axes[0].set_ylabel("gain [dB] (clipped at -80)")
    axes[0].set_ylim(-80, 30)
    fig.suptitle(f"{summary['scenario']}: S = e / X_o, T = X_c / X_o at t = i Ty (dotted: modelled harmonics)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "frequency_response.png"), dpi=110)


if __name__ == "__main__":
    main()
