# Time YADE's LevelSet (LS-DEM) engine on a packing written by Burrow's
#   burrow-cli bench dem --export-packing FILE
# so both codes can be timed on the same grains. See README.md next to this file.
#
# Run with YADE (tested with 2023.02a, Debian package `yade`); yade hands everything
# after the script name to it as sys.argv:
#
#   yade -j THREADS -n -x levelset_side_by_side.py PACKING [--steps 100] [--json OUT]
#   yade -n -x levelset_side_by_side.py --make-test-packing N OUT
#   yade -n -x levelset_side_by_side.py --check-orientation
#
# The OpenMP thread count can only be chosen by yade's own `-j N`, before the script name
# (without it yade runs 1 thread, whatever OMP_NUM_THREADS says); `--threads N` here only
# checks that it was.

import argparse
import json
import math
import os
import random
import sys
import time

import yade
from yade import O, utils
from yade.wrapper import (Bo1_LevelSet_Aabb, Bo1_Wall_Aabb, ForceResetter, FrictMat,
                          Ig2_LevelSet_LevelSet_ScGeom, Ig2_Wall_LevelSet_ScGeom,
                          InsertionSortCollider, InteractionLoop,
                          Ip2_FrictMat_FrictMat_FrictPhys,
                          Law2_ScGeom_FrictPhys_CundallStrack, MatchMaker, NewtonIntegrator)
from yade.minieigenHP import Quaternion, Vector3

ENV_PREFIX = "BURROW_YADE_"
CONSTANTS = ("time_step", "normal_stiffness", "shear_stiffness", "friction", "restitution",
             "density", "global_damping", "gravity", "cells_per_radius", "nodes", "floor_z")
COLUMNS = ("grain", "a", "b", "c", "x", "y", "z", "qw", "qx", "qy", "qz")


# ---------------------------------------------------------------------------------------
# Packing file


def read_packing(path):
    """Return (constants dict, list of grain dicts) from a Burrow packing CSV."""
    constants, grains, header = {}, [], None
    with open(path) as f:
        for number, raw in enumerate(f, 1):
            line = raw.strip()
            if not line:
                continue
            if line.startswith("#"):
                key, sep, value = line[1:].partition("=")
                if sep:
                    try:
                        constants[key.strip()] = float(value)
                    except ValueError:
                        pass  # a free-text comment with '=' in it
                continue
            fields = [s.strip() for s in line.split(",")]
            if header is None:
                header = fields
                missing = [c for c in COLUMNS if c not in header]
                if missing:
                    raise ValueError("%s:%d: header lacks %s" % (path, number, ", ".join(missing)))
                continue
            if len(fields) != len(header):
                raise ValueError("%s:%d: %d fields, expected %d" % (path, number, len(fields), len(header)))
            row = dict(zip(header, fields))
            grains.append({k: (int(row[k]) if k == "grain" else float(row[k])) for k in COLUMNS})
    missing = [k for k in CONSTANTS if k not in constants]
    if missing:
        raise ValueError("%s: no '# key = value' line for %s" % (path, ", ".join(missing)))
    if not grains:
        raise ValueError("%s: no grain rows" % path)
    return constants, grains


def rotation_matrix(qw, qx, qy, qz):
    """Rows of the body-to-world rotation of a unit quaternion (w, x, y, z)."""
    return ((1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qw * qz), 2 * (qx * qz + qw * qy)),
            (2 * (qx * qy + qw * qz), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qw * qx)),
            (2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx), 1 - 2 * (qx * qx + qy * qy)))


def support(axes, row):
    """Half-extent, along the world axis whose matrix row is `row`, of an ellipsoid."""
    return math.sqrt(sum((row[i] * axes[i])**2 for i in range(3)))


def make_test_packing(n, out, nodes=500, layers=None, seed=7):
    """N ellipsoids (r, 0.9r, 0.8r), r ~ 1.15 mm, random orientations, on a loose grid of
    columns: the lowest layer just touches the floor z = 0, the others float a little
    above the grain below, so the stack settles in a few hundred steps."""
    rng = random.Random(seed)
    if layers is None:
        layers = max(1, int(round(n**(1.0 / 3.0) / 2)))
    side = int(math.ceil(math.sqrt(n / float(layers))))
    kn, density, factor = 3e4, 2650.0, 0.15
    # Radii 1.15 mm +- 6 %, binned into 16 classes (each grain takes its class's smallest
    # radius), as Burrow's benchmark does: 16 distinct level sets to build.
    radii = [1.15e-3 * (1 + 0.06 * max(-2.0, min(2.0, rng.gauss(0, 1)))) for _ in range(n)]
    r_lo, classes = min(radii), 16
    step = (max(radii) - r_lo) / classes + 1e-12
    grains = []
    for r in radii:
        r = r_lo + min(classes - 1, int((r - r_lo) / step)) * step
        q = [rng.gauss(0, 1) for _ in range(4)]
        norm = math.sqrt(sum(v * v for v in q))
        grains.append({"axes": (r, 0.9 * r, 0.8 * r), "q": [v / norm for v in q]})
    r_max = max(g["axes"][0] for g in grains)
    pitch = 2.05 * r_max  # no two columns can touch, whatever the orientations
    top = {}
    for i, g in enumerate(grains):
        column = i % (side * side)
        R = rotation_matrix(*g["q"])
        h = support(g["axes"], R[2])
        base = top.get(column)
        z = h * 1.0001 if base is None else base + h + 0.01 * g["axes"][0]
        top[column] = z + h
        g["pos"] = ((column % side) * pitch, (column // side) * pitch, z)
    m_min = min(density * 4.0 / 3.0 * math.pi * g["axes"][0] * g["axes"][1] * g["axes"][2]
                for g in grains)
    lines = ["# burrow-like test packing for levelset_side_by_side.py (SI units)"]
    values = {"time_step": factor * math.sqrt(m_min / kn), "normal_stiffness": kn,
              "shear_stiffness": 0.8 * kn, "friction": 0.45, "restitution": 0.4,
              "density": density, "global_damping": 100.0, "gravity": -9.81,
              "cells_per_radius": 10.0, "nodes": float(nodes), "floor_z": 0.0}
    for k in CONSTANTS:
        lines.append("# %s = %.17g" % (k, values[k]))
    lines.append(",".join(COLUMNS))
    for i, g in enumerate(grains):
        lines.append(",".join([str(i)] + ["%.17g" % v for v in list(g["axes"]) + list(g["pos"]) + g["q"]]))
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("wrote %d grains (%d layers of up to %d) to %s" % (n, layers, side * side, out))


# ---------------------------------------------------------------------------------------
# Scene


def build_scene(constants, grains, opts):
    """Bodies, material, floor and engines; returns a dict of what was chosen."""
    O.reset()
    mu = constants["friction"]
    O.materials.append(FrictMat(density=constants["density"], frictionAngle=math.atan(mu),
                                young=1e8, poisson=0.3, label="grains"))
    nodes = int(opts.nodes if opts.nodes else constants["nodes"])
    cells = constants["cells_per_radius"]
    templates = {}  # one Fast Marching distance field per distinct shape
    t0 = time.perf_counter()
    for g in grains:
        axes = (g["a"], g["b"], g["c"])
        if axes not in templates:
            r_eq = (axes[0] * axes[1] * axes[2])**(1.0 / 3.0)
            t = utils.levelSetBody("superellipsoid", extents=axes, epsilons=(1, 1), spacing=r_eq / cells,
                                   nSurfNodes=nodes, nodesPath=opts.nodes_path)
            templates[axes] = (t.shape.lsGrid, t.shape.distField)
        grid, field = templates[axes]
        # Quaternion(w, x, y, z): minieigen follows Eigen's constructor order.
        ori = Quaternion(g["qw"], g["qx"], g["qy"], g["qz"])
        ori.normalize()
        O.bodies.append(utils.levelSetBody(grid=grid, distField=field, center=(g["x"], g["y"], g["z"]),
                                           orientation=ori, nSurfNodes=nodes, nodesPath=opts.nodes_path,
                                           dynamic=True))
    build_seconds = time.perf_counter() - t0
    floor = O.bodies.append(utils.wall((0, 0, constants["floor_z"]), axis=2))

    r_min = min((g["a"] * g["b"] * g["c"])**(1.0 / 3.0) for g in grains)
    verlet = opts.verlet * r_min
    kn = constants["normal_stiffness"] * opts.kn_factor
    ks = constants["shear_stiffness"] * opts.kn_factor
    e = constants["restitution"]
    damping = opts.damping if opts.damping is not None else (1 - e * e) / (1 + e * e)
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_LevelSet_Aabb(), Bo1_Wall_Aabb()], verletDist=verlet, label="collider"),
        InteractionLoop([Ig2_LevelSet_LevelSet_ScGeom(), Ig2_Wall_LevelSet_ScGeom()],
                        [Ip2_FrictMat_FrictMat_FrictPhys(kn=MatchMaker(algo="val", val=kn),
                                                         ks=MatchMaker(algo="val", val=ks))],
                        [Law2_ScGeom_FrictPhys_CundallStrack(sphericalBodies=False)], label="loop"),
        NewtonIntegrator(damping=damping, gravity=(0, 0, constants["gravity"]), label="newton"),
    ]
    O.dt = constants["time_step"]
    masses = [b.state.mass for b in O.bodies if b.id != floor]
    analytic = [constants["density"] * 4.0 / 3.0 * math.pi * g["a"] * g["b"] * g["c"] for g in grains]
    return {
        "floor": floor, "build_seconds": build_seconds, "distinct_shapes": len(templates),
        "nodes": nodes, "kn": kn, "ks": ks, "damping": damping, "verlet_dist": verlet,
        "mass_ratio": sum(masses) / sum(analytic),
        "mean_surface_nodes": sum(len(O.bodies[i].shape.surfNodes) for i in range(len(grains))) / float(len(grains)),
    }


def contact_counts(floor):
    """(real interactions, of which with the floor, of which with overlap > 0)."""
    real = with_floor = touching = 0
    for i in O.interactions:
        if not i.isReal:
            continue
        real += 1
        if floor in (i.id1, i.id2):
            with_floor += 1
        if i.geom.penetrationDepth > 0:
            touching += 1
    return real, with_floor, touching


def heights(floor, floor_z):
    """(lowest centre, lowest surface node) above the floor, over the grains near it."""
    centres = [(b.state.pos[2], b) for b in O.bodies if b.id != floor]
    low_centre = min(z for z, _ in centres)
    reach = max(b.shape.lsGrid.spacing * max(b.shape.lsGrid.nGP) for _, b in centres)  # > a grain diameter
    low_node = float("inf")
    for z, b in centres:
        if z - low_centre > reach:
            continue
        q, p = b.state.ori, b.state.pos
        for n in b.shape.surfNodes:
            low_node = min(low_node, (p + q * n)[2])
    return low_centre - floor_z, low_node - floor_z


# ---------------------------------------------------------------------------------------
# Orientation check


def check_orientation(opts):
    """One ellipsoid rotated 90 degrees about z must have its long axis (a, body x) along
    world y: checked on the body's bound and on its distance field."""
    a, b, c = 1.15e-3, 0.9 * 1.15e-3, 0.8 * 1.15e-3
    half = math.sqrt(0.5)
    constants = {"time_step": 1e-6, "normal_stiffness": 3e4, "shear_stiffness": 2.4e4, "friction": 0.45,
                 "restitution": 0.4, "density": 2650.0, "global_damping": 100.0, "gravity": 0.0,
                 "cells_per_radius": 10.0, "nodes": 500.0, "floor_z": -1.0}
    grain = {"grain": 0, "a": a, "b": b, "c": c, "x": 0.0, "y": 0.0, "z": 0.0,
             "qw": half, "qx": 0.0, "qy": 0.0, "qz": half}
    chosen = build_scene(constants, [grain], opts)
    O.run(1, True)
    body = O.bodies[0]
    lo, hi = body.bound.min, body.bound.max
    # The collider inflates bounds by verletDist; take it off.
    ext = [(hi[k] - lo[k]) / 2 - chosen["verlet_dist"] for k in range(3)]
    spacing = body.shape.lsGrid.spacing
    ori = body.state.ori
    print("state.ori (w,x,y,z) = (%.6f, %.6f, %.6f, %.6f); body x axis in world: %s"
          % (ori[3], ori[0], ori[1], ori[2], tuple(round(v, 6) for v in ori * Vector3(1, 0, 0))))
    print("bound half-extents less verletDist (m): x %.4g, y %.4g, z %.4g (grid spacing %.3g; expected about b, a, c + spacing = %.4g, %.4g, %.4g)"
          % (ext[0], ext[1], ext[2], spacing, b + spacing, a + spacing, c + spacing))

    def phi_world(p):
        return body.shape.distance(ori.conjugate() * (Vector3(*p) - body.state.pos))

    on_y, on_x = phi_world((0, a, 0)), phi_world((a, 0, 0))
    print("distance at world (0, a, 0): %.3g m (expected 0); at (a, 0, 0): %.3g m (expected about a - b = %.3g)"
          % (on_y, on_x, a - b))
    ok = (ext[1] > ext[0] and abs(ext[1] - a) < 2 * spacing and abs(on_y) < 0.2 * spacing
          and abs(on_x - (a - b)) < 0.2 * spacing)
    print("90 degrees about z, long axis along world y:", "PASS" if ok else "FAIL")

    # A 90-degree turn cannot tell body->world from world->body; a generic one can. Put the
    # grain's lowest point (as the body->world reading predicts it) `depth` below the floor
    # and ask YADE's own wall contact how deep its lowest node is.
    q = [0.8, 0.3, -0.4, 0.35]
    norm = math.sqrt(sum(v * v for v in q))
    q = [v / norm for v in q]
    R = rotation_matrix(*q)
    h = support((a, b, c), R[2])
    h_transposed = support((a, b, c), [R[0][2], R[1][2], R[2][2]])
    depth = 2e-5
    constants.update(floor_z=0.0)
    grain.update(z=h - depth, qw=q[0], qx=q[1], qy=q[2], qz=q[3])
    chosen = build_scene(constants, [grain], opts)
    O.run(1, True)
    found = [i.geom.penetrationDepth for i in O.interactions if i.isReal]
    measured = found[0] if found else float("nan")
    print("generic quaternion: floor overlap %.3g m (expected %.3g; a world->body reading would give %.3g)"
          % (measured, depth, depth + h - h_transposed))
    ok2 = bool(found) and abs(measured - depth) < 0.1 * abs(h - h_transposed) and abs(measured - depth) < 5e-6
    print("generic quaternion is body->world:", "PASS" if ok2 else "FAIL")
    print("orientation check:", "PASS" if ok and ok2 else "FAIL")
    return ok and ok2


# ---------------------------------------------------------------------------------------
# Benchmark


def env(name, default=None):
    return os.environ.get(ENV_PREFIX + name, default)


def parse(argv):
    p = argparse.ArgumentParser(prog="yade [-j N] -n -x levelset_side_by_side.py",
                                description="Time YADE's LevelSet engine on a Burrow packing.")
    p.add_argument("packing", nargs="?", default=env("PACKING"), help="packing CSV (or $BURROW_YADE_PACKING)")
    p.add_argument("--steps", type=int, default=int(env("STEPS", 100)), help="timed steps (100)")
    p.add_argument("--warmup", type=int, default=int(env("WARMUP", 20)), help="untimed steps first (20)")
    p.add_argument("--settle", type=int, default=int(env("SETTLE", 0)),
                   help="extra untimed steps after the warm-up, e.g. to let a test packing land (0)")
    p.add_argument("--threads", type=int, default=int(env("THREADS", 0)),
                   help="expected OpenMP threads: fails unless yade was started with -j THREADS")
    p.add_argument("--json", default=env("JSON"), help="write the results here as a JSON object")
    p.add_argument("--nodes", type=int, default=int(env("NODES", 0)),
                   help="surface nodes per grain (0: the file's `nodes`)")
    p.add_argument("--nodes-path", type=int, default=2, choices=(1, 2),
                   help="YADE LevelSet.nodesPath: 2 = spiral, evenly spread (default); 1 = theta-phi grid")
    p.add_argument("--kn-factor", type=float, default=float(env("KN_FACTOR", 1.0)),
                   help="YADE pair stiffness = factor x the file's per-node stiffness (1)")
    p.add_argument("--damping", type=float, default=None,
                   help="NewtonIntegrator local damping (default (1-e^2)/(1+e^2) from restitution e)")
    p.add_argument("--verlet", type=float, default=float(env("VERLET", 0.2)),
                   help="collider verletDist in smallest grain radii (0.2, as Burrow's skin; 0 = YADE's examples)")
    p.add_argument("--timing", action="store_true", help="also print YADE's per-engine times")
    p.add_argument("--make-test-packing", nargs=2, metavar=("N", "OUT"), help="write a test packing and stop")
    p.add_argument("--layers", type=int, default=None, help="layers of the test packing")
    p.add_argument("--check-orientation", action="store_true", help="check the quaternion convention and stop")
    return p.parse_args(argv)


def run_benchmark(opts):
    constants, grains = read_packing(opts.packing)
    threads = O.numThreads
    if opts.threads and opts.threads != threads:
        raise SystemExit("yade runs %d OpenMP threads, %d asked: start it as `yade -j %d -n -x ...`"
                         % (threads, opts.threads, opts.threads))
    chosen = build_scene(constants, grains, opts)
    floor = chosen["floor"]
    n = len(grains)
    print("built %d LevelSet grains (%d distinct shapes, %.0f surface nodes each) in %.2f s"
          % (n, chosen["distinct_shapes"], chosen["mean_surface_nodes"], chosen["build_seconds"]))
    print("dt %.3g s, kn %.4g N/m and ks %.4g N/m per contact, local damping %.3f, verletDist %.3g m, "
          "YADE mass / analytic mass %.4f" % (O.dt, chosen["kn"], chosen["ks"], chosen["damping"],
                                              chosen["verlet_dist"], chosen["mass_ratio"]))
    before = heights(floor, constants["floor_z"])
    O.timingEnabled = bool(opts.timing)
    t0 = time.perf_counter()
    O.run(opts.warmup + opts.settle, True)
    untimed = time.perf_counter() - t0
    start_counts = contact_counts(floor)
    collider = [e for e in O.engines if isinstance(e, InsertionSortCollider)][0]
    runs_before = collider.numAction
    t0 = time.perf_counter()
    O.run(opts.steps, True)
    seconds = time.perf_counter() - t0
    end_counts = contact_counts(floor)
    after = heights(floor, constants["floor_z"])
    result = {
        "code": "yade " + yade.config.version,
        "packing": os.path.abspath(opts.packing),
        "grains": n,
        "nodes": chosen["nodes"],
        "threads": threads,
        "steps": opts.steps,
        "warmup_steps": opts.warmup + opts.settle,
        "seconds": seconds,
        "grain_steps_per_s": n * opts.steps / seconds,
        "seconds_building": chosen["build_seconds"],
        "seconds_untimed_steps": untimed,
        "interactions_per_grain": end_counts[0] / float(n),
        "touching_per_grain": end_counts[2] / float(n),
        "floor_contacts": end_counts[1],
        "interactions_per_grain_at_start": start_counts[0] / float(n),
        "potential_pairs": len(O.interactions),
        "collider_runs_in_window": collider.numAction - runs_before,
        "time_step": O.dt,
        "kn": chosen["kn"],
        "ks": chosen["ks"],
        "local_damping": chosen["damping"],
        "verlet_dist": chosen["verlet_dist"],
        "mass_ratio": chosen["mass_ratio"],
        "lowest_centre_above_floor_before": before[0],
        "lowest_centre_above_floor_after": after[0],
        "lowest_node_above_floor_before": before[1],
        "lowest_node_above_floor_after": after[1],
    }
    print("grains %d  nodes %d  threads %d  steps %d" % (n, result["nodes"], threads, opts.steps))
    print("seconds %.4f  grain_steps_per_s %.1f  (building %.2f s, %d untimed steps %.2f s)"
          % (seconds, result["grain_steps_per_s"], result["seconds_building"], result["warmup_steps"], untimed))
    print("real interactions per grain %.3f (%.3f at the window's start; %.3f overlapping; %d with the floor); "
          "%d potential pairs; collider ran %d times in the window"
          % (result["interactions_per_grain"], result["interactions_per_grain_at_start"],
             result["touching_per_grain"], result["floor_contacts"], result["potential_pairs"],
             result["collider_runs_in_window"]))
    print("lowest centre above floor %.4g -> %.4g m; lowest surface node %.3g -> %.3g m"
          % (before[0], after[0], before[1], after[1]))
    if opts.timing:
        from yade import timing
        timing.stats()
    if opts.json:
        with open(opts.json, "w") as f:
            json.dump(result, f, indent=2)
            f.write("\n")
        print("wrote", opts.json)
    return result


def main():
    opts = parse(sys.argv[1:])
    if opts.make_test_packing:
        make_test_packing(int(opts.make_test_packing[0]), opts.make_test_packing[1],
                          nodes=opts.nodes or 500, layers=opts.layers)
    elif opts.check_orientation:
        if not check_orientation(opts):
            raise SystemExit(1)
    elif not opts.packing:
        raise SystemExit("no packing: give its path (or set %sPACKING)" % ENV_PREFIX)
    else:
        run_benchmark(opts)


main()
