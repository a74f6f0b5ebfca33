"""Poles of a designed controller in the z-plane.

usage: design_poles.py DIR
reads DIR/design.json (mrvs_analyze design) and writes DIR/design.png: the closed-loop poles of one axis,
the requested regulator and observer poles, and the modelled disturbance modes on the unit circle.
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
    with open(os.path.join(out, "design.json")) as f:
        d = json.load(f)
    ty = d["timing"]["output_period_sec"]
    design = d["design"]
    fig, ax = plt.subplots(figsize=(6.5, 6.5))
    th = np.linspace(0, 2 * np.pi, 400)
    ax.plot(np.cos(th), np.sin(th), "k-", lw=0.6)
    cl = d["closed_loop_poles"]
    ax.plot([p["re"] for p in cl], [p["im"] for p in cl], "x", ms=9, mew=1.5, label="closed loop (one axis)")
    reg = design["regulator_requested_poles_z"]
    obs = design["observer"]["requested_poles_z"]
    ax.plot(reg, [0] * len(reg), "o", mfc="none", ms=11, label="requested regulator poles")
    ax.plot(obs, [0] * len(obs), "s", mfc="none", ms=8, label="requested observer poles")
    model = design["disturbance_model"]
    w0 = 2 * np.pi / model["base_period_sec"]
    modes = ([1.0] if model["constant"] else []) + [np.exp(1j * s * k * w0 * ty) for k in model["harmonics"] for s in (1, -1)]
    ax.plot(np.real(modes), np.imag(modes), "+", ms=12, mew=1.5, label="disturbance modes (internal model)")
    if "feedforward" in d and d["feedforward"].get("estimator_kind", "gopinath") == "gopinath":
        est = d["feedforward"]["estimator"]["requested_poles_z"]
        ax.plot(est, [0] * len(est), "d", mfc="none", ms=8, label="requested estimator poles (open loop)")
    ax.set_aspect("equal")
    ax.set_xlim(-1.15, 1.15)
    ax.set_ylim(-1.15, 1.15)
    ax.axhline(0, color="k", lw=0.3)
    ax.axvline(0, color="k", lw=0.3)
    ax.grid(True, alpha=0.3)
    ax.set_xlabel("Re z")
    ax.set_ylabel("Im z")
    ax.set_title(f"{d['scenario']}: {d['controller']}\nTy = {ty * 1e3:g} ms, N = {d['timing']['N']}, design of one axis")
    ax.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "design.png"), dpi=110)


if __name__ == "__main__":
    main()
