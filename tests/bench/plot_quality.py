#!/usr/bin/python3
"""Plots the quality ladder: error against time per swatch, one line per panel material, one
panel per environment x material model, with the peers' points. Usage: plot_quality.py
docs/quality.csv docs/quality.png (needs python3-matplotlib: deploy/install-deps.sh --bench)."""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# The peers as ../shared/research/peers.md measured them on a machine like ours: marginal time
# per swatch (end to end, not render alone) and error against their own reference (Cycles at
# 1024 spp), on its shared scene: not the same yardstick as our points, hence labelled apart.
PEERS = [
    ("three.js r187", 48, 4.8),
    ("Cycles 16 spp", 1130, 5.1),
    ("Cycles 64 spp", 3900, 1.6),
    ("Cycles 256 spp", 18000, 0.42),
]

rows = list(csv.DictReader(open(sys.argv[1])))
groups = defaultdict(lambda: defaultdict(list))
for r in rows:
    groups[(r["environment"], r["model"])][r["material"]].append(r)
# One row per environment (in the CSV's order), one column per material model.
envs = list(dict.fromkeys(r["environment"] for r in rows))
models = list(dict.fromkeys(r["model"] for r in rows))
fig, axes = plt.subplots(len(envs), len(models), figsize=(6.5 * len(models), 5 * len(envs)),
                         squeeze=False)
for ax, key in [(axes[i][j], (e, m)) for i, e in enumerate(envs) for j, m in enumerate(models)]:
    if key not in groups:
        ax.set_visible(False)
        continue
    for material, pts in sorted(groups[key].items()):
        xs = [float(p["ms_per_swatch_batch"]) for p in pts]
        ys = [max(float(p["rmse_8bit"]), 1e-3) for p in pts]
        ax.plot(xs, ys, marker="o", linewidth=1, markersize=4, label=material)
        for p, x, y in zip(pts, xs, ys):
            if material == sorted(groups[key])[0]:
                ax.annotate(p["preset"], (x, y), textcoords="offset points", xytext=(4, 6), fontsize=8)
    for i, (label, ms, err) in enumerate(PEERS):
        ax.plot([ms], [err], marker="x", color="black", markersize=7, linestyle="none",
                label="peers (vs Cycles 1024 spp, their own reference)" if i == 0 else None)
        ax.annotate(label, (ms, err), textcoords="offset points", xytext=(4, -10), fontsize=7)
    ax.axhline(1.0, color="grey", linestyle="--", linewidth=0.8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("render time per swatch, ms (256x256, batch of the panel)")
    ax.set_ylabel("8-bit sRGB RMSE vs reference (x/255)")
    ax.set_title(f"{key[0]}, model={key[1]}")
    ax.grid(True, which="both", alpha=0.3)
axes[0][-1].legend(fontsize=7, loc="upper right")
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=90)
print("wrote", sys.argv[2])
