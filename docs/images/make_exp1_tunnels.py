#!/usr/bin/python3
"""Draws docs/images/exp1-tunnels.png from the Experiment 1 removal data and the tunnels
Burrow finds in it:

    burrow-cli tunnels --removed tests/data/exp1-removals.csv --voxel-size 0.14 \\
        --out exp1.burrow --json > exp1-tunnels.json
    docs/images/make_exp1_tunnels.py tests/data/exp1-removals.csv exp1-tunnels.json OUT.png
"""
import csv, json, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

removals, tunnels_json, out = sys.argv[1:4]
rows = [r for r in csv.DictReader(open(removals)) if int(r["removed_scan"]) >= 0]
x = [float(r["x"]) * 0.14 for r in rows]
y = [float(r["y"]) * 0.14 for r in rows]
z = [float(r["z"]) * 0.14 for r in rows]
scan = [int(r["removed_scan"]) for r in rows]
fig = plt.figure(figsize=(9, 7), dpi=110)
ax = fig.add_subplot(projection="3d")
points = ax.scatter(x, y, z, c=scan, cmap="viridis", s=2, alpha=0.35, linewidths=0)
tunnels = json.load(open(tunnels_json))["tunnels"]
longest = max(tunnels, key=lambda t: t["length_mm"])
for t in tunnels:
    p = t["points"]
    ax.plot([q["x"] for q in p], [q["y"] for q in p], [q["z"] for q in p],
            color="red", linewidth=2.5 if t is longest else 1.2)
ax.set_xlabel("x (mm)")
ax.set_ylabel("y (mm)")
ax.set_zlabel("z (mm)")
ax.set_title(f"Experiment 1: {len(rows)} removed grains by scan, {len(tunnels)} tunnel centrelines")
fig.colorbar(points, ax=ax, shrink=0.6, label="scan at which removed")
ax.view_init(elev=18, azim=-60)
fig.tight_layout()
fig.savefig(out)
