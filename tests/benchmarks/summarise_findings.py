#!/usr/bin/env python3
"""The tables of docs/performance.md "The findings over seeds", from the JSON that
findings.sh leaves in its work folder:

    summarise_findings.py WORKDIR

Means are over seeds (each seed's figure first averaged over its dug frames), ± the
sample standard deviation over seeds.
"""
import json
import statistics
import sys
from pathlib import Path


def load(path):
    with open(path) as f:
        return json.load(f)


def mean_sd(values):
    values = [v for v in values if v is not None]
    if not values:
        return "—"
    if len(values) == 1:
        return f"{values[0]:.3f}"
    return f"{statistics.mean(values):.3f} ± {statistics.stdev(values):.3f}"


def ratios(frames):
    """The depth-matched surface / far ratios of the dug frames."""
    return [f["depth_matched_ratio"] for f in frames
            if f.get("removed_so_far", 0) > 0 and f["depth_matched_ratio"] is not None]


def seeds(work, pattern):
    out = {}
    for path in sorted(work.glob(pattern)):
        seed = int(path.name.split("-")[-1].split(".")[0]) if "fire" not in path.name \
            else int(path.name.split("-")[1])
        out[seed] = load(path)
    return out


def load_ratio_table(title, runs):
    print(f"\n{title}\n")
    print("| seed | frames dug | ratio per frame | mean | frames below 1 |")
    print("| ---: | ---: | --- | ---: | ---: |")
    means = []
    below = total = 0
    for seed, frames in sorted(runs.items()):
        r = ratios(frames)
        if not r:
            continue
        means.append(statistics.mean(r))
        below += sum(v < 1 for v in r)
        total += len(r)
        print(f"| {seed} | {len(r)} | {', '.join(f'{v:.2f}' for v in r)} | "
              f"{means[-1]:.3f} | {sum(v < 1 for v in r)} / {len(r)} |")
    print(f"| **all** | {total} | | **{mean_sd(means)}** | {below} / {total} |")


def main(work):
    work = Path(work)
    tiny = {s: j["frames"] for s, j in seeds(work, "tiny-[0-9].forces.json").items()}
    load_ratio_table("Tiny experiment, damped dynamics (the paper's protocol): depth-matched "
                     "surface / far load", tiny)
    fire = {s: j["frames"] for s, j in seeds(work, "tiny-[0-9]-fire.forces.json").items()}
    if fire:
        print("\nThe same frames under FIRE (seeds 2–4), against the damped run\n")
        print("| seed | damped, per frame | FIRE, per frame | largest difference |")
        print("| ---: | --- | --- | ---: |")
        for seed, frames in sorted(fire.items()):
            a, b = ratios(tiny[seed]), ratios(frames)
            worst = max(abs(x - y) for x, y in zip(a, b))
            print(f"| {seed} | {', '.join(f'{v:.2f}' for v in a)} | "
                  f"{', '.join(f'{v:.2f}' for v in b)} | {worst:.2f} |")
    arching = {s: j["frames"] for s, j in seeds(work, "arching-[0-9].json").items()}
    load_ratio_table("`arching` (1,000 grains, 2 frames, far beyond 6 mm): depth-matched "
                     "surface / far load", arching)
    for s, j in sorted(seeds(work, "arching-[0-9].json").items()):
        steps = [f["steps"] for f in j["frames"]]
        eq = sum(f["converged"] for f in j["frames"])
        print(f"  seed {s}: {j['grains']} grains, sand {j['sand_height_mm']:.1f} mm, "
              f"steps a frame {steps}, {eq}/{len(steps)} at equilibrium")

    print("\nAngle of repose (150 grains, 120 nodes, the demo's pile)\n")
    print("| seed | dry | with moisture bonds |")
    print("| ---: | ---: | ---: |")
    dry, moist = [], []
    for seed in (1, 2, 3):
        cells = []
        for kind, values in (("dry", dry), ("moist", moist)):
            path = work / f"repose-{kind}-{seed}.json"
            if not path.exists():
                cells.append("—")
                continue
            j = load(path)
            values.append(j["angle_of_repose_deg"])
            rest = "" if j["converged"] else ", not at rest"
            cells.append(f"{j['angle_of_repose_deg']:.1f}° ± {j['angle_std_deg']:.1f}° "
                         f"({j['flanks']} flanks{rest})")
        print(f"| {seed} | {cells[0]} | {cells[1]} |")
    print(f"| **mean ± sd** | **{mean_sd(dry)}°** | **{mean_sd(moist)}°** |")

    print("\nSilo (300 grains, radius 8 mm, each hole open 0.3 s)\n")
    print("| hole (grain diameters) | dry: discharged | moist: discharged |")
    print("| ---: | --- | --- |")
    rows = {}
    for kind in ("dry", "moist"):
        path = work / f"silo-{kind}.json"
        if path.exists():
            for r in load(path)["runs"]:
                state = "arrested" if r["arrested"] else "flowing"
                rows.setdefault(round(r["hole_diameters"], 2), {})[kind] = \
                    f"{r['discharged']} ({state})"
    for hole, cells in sorted(rows.items()):
        print(f"| {hole:g} | {cells.get('dry', '—')} | {cells.get('moist', '—')} |")


if __name__ == "__main__":
    main(sys.argv[1])
