#!/usr/bin/python3
"""Cross-check of Burrow's tunnel geometry against SciPy, on Burrow's own exports.

    scipy_tunnels.py REMOVALS.csv VOXEL_MM KNOTS.json TUNNEL_DIR HALF_WIDTH_MM [--json OUT]

From the knots alone, scipy.interpolate.BSpline (clamped uniform cubic, the knot vector
docs/algorithms.md gives) rebuilds each spline; Burrow's 300 samples must lie on it, its
numerical length (scipy.integrate.quad) must equal Burrow's, and at 25 samples per tunnel
the cross section is recomputed with scipy.spatial.ConvexHull and NumPy (area centroid,
mean distance by arc length integrated numerically) and compared with Burrow's radius.
A section holds the removed centroids seen from its point through dug space: every point
of the line to them, every 4·half/16, has a removed grain as its nearest grain
(scipy.spatial.cKDTree over all grains, against Burrow's own grid).
Prints the largest differences; exits 1 when one exceeds its tolerance.
"""
import csv, json, sys
import numpy as np
from scipy.interpolate import BSpline
from scipy.integrate import quad
from scipy.optimize import minimize_scalar
from scipy.spatial import ConvexHull, cKDTree

removals, voxel_mm, knots_file, tunnel_dir, half = sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4], float(sys.argv[5])
out = sys.argv[sys.argv.index("--json") + 1] if "--json" in sys.argv else None
rows = list(csv.DictReader(open(removals)))
centroids = np.array([[float(r["x"]), float(r["y"]), float(r["z"])] for r in rows]) * voxel_mm
gone = np.array([int(r["removed_scan"]) >= 0 for r in rows])
removed = centroids[gone]
tree = cKDTree(centroids)


def seen_through_dug_space(p, q, step):
    n = int(np.ceil(np.linalg.norm(q - p) / step))
    if n < 2:
        return True
    points = p + np.outer(np.arange(1, n) / n, q - p)
    return bool(gone[tree.query(points)[1]].all())


def spline(knots):
    k = np.asarray(knots)
    spans = len(k) - 3
    t = np.concatenate([[0, 0, 0], np.linspace(0, 1, spans + 1), [1, 1, 1]])
    return BSpline(t, k, 3)


def hull_radius(points2):
    hull = ConvexHull(points2)
    poly = points2[hull.vertices]  # counter-clockwise
    x, y = poly[:, 0], poly[:, 1]
    xs, ys = np.roll(x, -1), np.roll(y, -1)
    cross = x * ys - xs * y
    area2 = cross.sum()
    c = np.array([((x + xs) * cross).sum(), ((y + ys) * cross).sum()]) / (3 * area2)
    total, perimeter = 0.0, 0.0
    u = (np.arange(2000) + 0.5) / 2000  # midpoint rule along each edge
    for a, b in zip(poly, np.roll(poly, -1, axis=0)):
        length = np.linalg.norm(b - a)
        pts = a + np.outer(u, b - a)
        total += np.linalg.norm(pts - c, axis=1).mean() * length
        perimeter += length
    return total / perimeter


worst = {"on_curve_mm": 0.0, "length_rel": 0.0, "radius_mm": 0.0}
compared = 0
for t in json.load(open(knots_file))["tunnels"]:
    b = spline(t["knots_mm"])
    d = b.derivative()
    samples = list(csv.DictReader(open(f"{tunnel_dir}/tunnel_{t['id']}.csv")))
    pos = np.array([[float(s["x_mm"]), float(s["y_mm"]), float(s["z_mm"])] for s in samples])
    # Span by span: the speed is smooth inside a span, not across its ends.
    edges = np.linspace(0, 1, len(t["knots_mm"]) - 2)
    length = sum(quad(lambda u: np.linalg.norm(d(u)), a, c, limit=200, epsabs=1e-12, epsrel=1e-12)[0]
                 for a, c in zip(edges, edges[1:]))
    worst["length_rel"] = max(worst["length_rel"], abs(length - float(samples[-1]["s_mm"])) / length)
    dense_u = np.linspace(0, 1, 20001)
    dense = b(dense_u)
    for i in range(0, len(samples), 12):
        p = pos[i]
        u0 = dense_u[np.argmin(np.linalg.norm(dense - p, axis=1))]
        r = minimize_scalar(lambda u: np.linalg.norm(b(u) - p), bounds=(max(0, u0 - 1e-4), min(1, u0 + 1e-4)), method="bounded", options={"xatol": 1e-12})
        worst["on_curve_mm"] = max(worst["on_curve_mm"], r.fun)
        tangent = d(r.x) / np.linalg.norm(d(r.x))
        near = removed[np.linalg.norm(removed - p, axis=1) <= 4 * half]
        near = near[np.abs((near - p) @ tangent) <= half]
        near = np.array([q for q in near if seen_through_dug_space(p, q, 4 * half / 16)]).reshape(-1, 3)
        e1 = np.cross([0, 0, 1], tangent)
        e1 = e1 / np.linalg.norm(e1) if np.linalg.norm(e1) > 1e-9 else np.array([1.0, 0, 0])
        e2 = np.cross(tangent, e1)
        plane = np.column_stack([(near - p) @ e1, (near - p) @ e2])
        burrow = float(samples[i]["radius_mm"])
        try:
            ours = hull_radius(plane) if len(plane) >= 3 else 0.0
        except Exception:  # collinear points: QhullError; Burrow gives 0 then
            ours = 0.0
        worst["radius_mm"] = max(worst["radius_mm"], abs(ours - burrow))
        compared += 1
print(json.dumps({"sections_compared": compared, **worst}))
if out:
    json.dump({"sections_compared": compared, **worst}, open(out, "w"))
ok = worst["on_curve_mm"] < 1e-4 and worst["length_rel"] < 1e-6 and worst["radius_mm"] < 1e-3
sys.exit(0 if ok and compared > 0 else 1)
