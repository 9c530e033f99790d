#!/usr/bin/env python3
"""Side by side: the simulated frames of two or more projects of the same grains.

For each project and frame: grains, intact bonds, grain-grain contacts per grain
(coordination), the contact force distribution (mean, median and 90th percentile of
|F| over grain-grain contacts, mN) and, against the first project, how far the grains
lie from where it puts them (median and largest, mm). Used for docs/performance.md
"Protocols side by side":

    compare_simulations.py paper.burrow fire.burrow fire-sleep.burrow
"""
import sys

import h5py
import numpy as np

WALL = 4294967295


def frames(path):
    out = {}
    with h5py.File(path, "r") as f:
        for name, g in f["simulation/frames"].items():
            pairs = g["contact_pairs"][...]
            force = g["contact_force_N"][...]
            grain = pairs[:, 1] != WALL
            out[int(g.attrs["frame_index"])] = {
                "rows": g["grain_rows"][...],
                "position": g["position_m"][...],
                "force": np.linalg.norm(force[grain], axis=1),
                "contacts": int(grain.sum()),
                "bonds": int(g["bond_intact"][...].sum()) if "bond_intact" in g else 0,
                "steps": int(g.attrs["steps"]),
            }
    return out


def main(paths):
    runs = [frames(p) for p in paths]
    print("frame | run | steps | intact bonds | coordination | |F| mean / median / p90 (mN) "
          "| from the first: median / largest (mm)")
    for k in sorted(runs[0]):
        ref = runs[0][k]
        at = {r: i for i, r in enumerate(ref["rows"])}
        for path, run in zip(paths, runs):
            if k not in run:
                continue
            f = run[k]
            shared = [(at[r], i) for i, r in enumerate(f["rows"]) if r in at]
            d = np.array([np.linalg.norm(ref["position"][a] - f["position"][b]) for a, b in shared])
            forces = f["force"] * 1e3
            print(f"{k} | {path} | {f['steps']} | {f['bonds']} | "
                  f"{2 * f['contacts'] / len(f['rows']):.3f} | "
                  f"{forces.mean():.4f} / {np.median(forces):.4f} / {np.percentile(forces, 90):.4f} | "
                  f"{np.median(d) * 1e3:.4f} / {d.max() * 1e3:.4f}")


if __name__ == "__main__":
    main(sys.argv[1:])
