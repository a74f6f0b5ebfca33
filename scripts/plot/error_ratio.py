"""Error ratio E_R(k) of eq (28) for the multirate and single-rate controllers (paper Fig. 10).

usage: error_ratio.py DIR
reads DIR/error_ratio.csv and DIR/error_ratio.json (mrvs_analyze error-ratio) and writes DIR/error_ratio.png
(log scale).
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
    data = np.atleast_1d(np.genfromtxt(os.path.join(out, "error_ratio.csv"), delimiter=",", names=True))
    with open(os.path.join(out, "error_ratio.json")) as f:
        summary = json.load(f)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.semilogy(data["k"], data["multirate"], "o-", label="multirate (feedback repetitive, N = 4)")
    ax.semilogy(data["k"], data["single_rate"], "s--", label="single rate")
    ax.set_xlabel("order k of the disturbance, X_o = sin(k w0 t)")
    ax.set_ylabel("E_R(k)")
    ax.set_xticks(data["k"])
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    ax.set_title(f"{summary['scenario']}: E_R(k), t_s = {summary['settle_time_sec']:g} s")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "error_ratio.png"), dpi=110)


if __name__ == "__main__":
    main()
