// The tunnels of one track's tree of cluster centres. Ants dig straight on: where two
// tunnels cross, the longest path of the tree is not a tunnel, so a path goes on along the
// arm that turns least, and a branch that meets a centreline goes on across it.

#include "burrow/tunnel/centrelines.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>

namespace burrow::tunnel {

using Eigen::Vector3d;

CentrelineRules centreline_rules(const TunnelParameters& p) {
  return {p.min_branch_mm * 1e-3, p.min_climb_mm * 1e-3, p.junction_look_mm * 1e-3,
          std::cos(p.junction_max_turn_deg * std::numbers::pi / 180)};
}

std::vector<std::vector<Vec3>> tree_centrelines(std::span<const Vec3> points,
                                                const CentrelineRules& rules) {
  const std::size_t n = points.size();
  if (n <= 2) {
    std::vector<Vec3> out(points.begin(), points.end());
    if (n == 2 && out[1][2] > out[0][2])
      std::swap(out[0], out[1]);
    return {out};
  }
  std::vector<Vector3d> nodes;
  for (const Vec3& p : points) {
    assert(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]));
    nodes.emplace_back(p[0], p[1], p[2]);
  }
  // Prim's algorithm, O(n²): n is the number of clusters (hundreds).
  std::vector<double> best(n, std::numeric_limits<double>::infinity());
  std::vector<std::size_t> from(n, n);
  std::vector<char> in(n, 0);
  std::vector<std::vector<std::pair<std::size_t, double>>> adjacent(n);
  best[0] = 0;
  for (std::size_t added = 0; added < n; ++added) {
    std::size_t u = n;
    for (std::size_t v = 0; v < n; ++v)
      if (!in[v] && (u == n || best[v] < best[u]))
        u = v;
    in[u] = 1;
    if (from[u] != n) {
      adjacent[u].push_back({from[u], best[u]});
      adjacent[from[u]].push_back({u, best[u]});
    }
    for (std::size_t v = 0; v < n; ++v) {
      const double d = (nodes[u] - nodes[v]).norm();
      if (!in[v] && d < best[v])
        best[v] = d, from[v] = u;
    }
  }
  // Tree distances from a set of sources, with the way back in `parent`.
  auto walk = [&](const std::vector<std::size_t>& sources, std::vector<std::size_t>& parent) {
    std::vector<double> distance(n, -1);
    parent.assign(n, n);
    std::vector<std::size_t> stack = sources;
    for (const std::size_t s : sources)
      distance[s] = 0;
    while (!stack.empty()) {
      const std::size_t u = stack.back();
      stack.pop_back();
      for (const auto& [v, w] : adjacent[u])
        if (distance[v] < 0) {
          distance[v] = distance[u] + w;
          parent[v] = u;
          stack.push_back(v);
        }
    }
    return distance;
  };
  auto farthest = [](const std::vector<double>& distance) {
    return static_cast<std::size_t>(std::max_element(distance.begin(), distance.end()) -
                                    distance.begin());
  };
  // The arm of the tree that leaves u through its neighbour v: distances from u, the way
  // back, the nodes (parents before children) and the farthest distance below each node.
  struct Arm {
    std::vector<double> distance;
    std::vector<std::size_t> back, order;
    std::vector<double> below;
  };
  auto arm_from = [&](std::size_t u, std::size_t v) {
    Arm arm{
        std::vector<double>(n, -1), std::vector<std::size_t>(n, n), {}, std::vector<double>(n, -1)};
    arm.distance[u] = 0;
    arm.distance[v] = (nodes[v] - nodes[u]).norm();
    arm.back[v] = u;
    std::vector<std::size_t> stack{v};
    while (!stack.empty()) {
      const std::size_t x = stack.back();
      stack.pop_back();
      arm.order.push_back(x);
      for (const auto& [y, w] : adjacent[x])
        if (arm.distance[y] < 0) {
          arm.distance[y] = arm.distance[x] + w;
          arm.back[y] = x;
          stack.push_back(y);
        }
    }
    for (auto it = arm.order.rbegin(); it != arm.order.rend(); ++it) {
      arm.below[*it] = std::max(arm.below[*it], arm.distance[*it]);
      if (arm.back[*it] != u)
        arm.below[arm.back[*it]] = std::max(arm.below[arm.back[*it]], arm.below[*it]);
    }
    return arm;
  };
  // How straight on from `heading` an arm goes: the best cosine, over its ways that reach
  // `min_reach` from u, of the direction from u to where the way has gone `look` (or its end).
  auto straightness = [&](const Arm& arm, std::size_t u, const Vector3d& heading,
                          double min_reach) {
    double cosine = -2;
    for (const std::size_t x : arm.order) {
      const bool crosses_look = arm.distance[x] >= rules.look &&
                                (arm.back[x] == u || arm.distance[arm.back[x]] < rules.look);
      const bool short_end = arm.distance[x] < rules.look && arm.below[x] == arm.distance[x];
      if ((crosses_look || short_end) && arm.below[x] >= min_reach)
        cosine = std::max(cosine, heading.dot((nodes[x] - nodes[u]).normalized()));
    }
    return cosine;
  };
  // The direction in which a path of nodes arrives at its last node, over `look`.
  auto heading_of = [&](const std::vector<std::size_t>& path) {
    Vector3d start = nodes[path.front()];
    double walked = 0;
    for (std::size_t k = path.size() - 1; k > 0; --k) {
      walked += (nodes[path[k]] - nodes[path[k - 1]]).norm();
      if (walked >= rules.look) {
        start = nodes[path[k - 1]];
        break;
      }
    }
    return Vector3d((nodes[path.back()] - start).normalized());
  };
  // Extends a path through nodes not `seen`, straight on at each junction.
  auto go_straight = [&](std::vector<std::size_t>& path, std::vector<char>& seen) {
    for (;;) {
      const std::size_t u = path.back();
      std::vector<std::size_t> next;
      for (const auto& [v, w] : adjacent[u])
        if (!seen[v])
          next.push_back(v);
      if (next.empty())
        return;
      std::size_t chosen = next[0];
      if (next.size() > 1) {
        std::vector<Arm> arms;
        double deepest = -1;
        for (std::size_t k = 0; k < next.size(); ++k) {
          arms.push_back(arm_from(u, next[k]));
          const double reach = arms[k].below[next[k]];
          if (reach > deepest)
            deepest = reach, chosen = next[k];
        }
        if (path.size() > 1) {
          const Vector3d heading = heading_of(path);
          double straightest = -2;
          for (std::size_t k = 0; k < next.size(); ++k) {
            const double reach = arms[k].below[next[k]];
            if (reach < 0.5 * deepest || reach < 0.5 * rules.look)
              continue;
            const double cosine = straightness(arms[k], u, heading, 0.5 * rules.look);
            if (cosine > straightest)
              straightest = cosine, chosen = next[k];
          }
        }
      }
      seen[chosen] = 1;
      path.push_back(chosen);
    }
  };
  const auto top = static_cast<std::size_t>(
      std::max_element(nodes.begin(), nodes.end(),
                       [](const Vector3d& p, const Vector3d& q) { return p[2] < q[2]; }) -
      nodes.begin());
  std::vector<std::size_t> parent;
  const std::size_t a = farthest(walk({0}, parent));
  std::size_t b = farthest(walk({a}, parent));
  // The longest path, unless the highest node (the mouth) lies far from both its ends —
  // two tunnels from nearby mouths make such a path from one bottom to the other; then
  // the first centreline runs from the highest node to the node farthest from it.
  std::size_t other_end = a;
  const std::size_t higher = nodes[a][2] > nodes[b][2] ? a : b;
  std::vector<std::size_t> from_top;
  const std::vector<double> depth = walk({top}, from_top);
  if (depth[higher] > rules.min_branch) {
    b = farthest(depth);
    other_end = top;
  }
  std::vector<std::size_t> on_paths{nodes[other_end][2] > nodes[b][2] ? other_end : b};
  std::vector<char> seen(n, 0);
  seen[on_paths[0]] = 1;
  go_straight(on_paths, seen);
  std::vector<std::vector<Vector3d>> out(1);
  for (const std::size_t v : on_paths)
    out[0].push_back(nodes[v]);
  if (out[0].back()[2] > out[0].front()[2])
    std::reverse(out[0].begin(), out[0].end());
  for (;;) {
    std::vector<std::size_t> back;
    const std::vector<double> away = walk(on_paths, back);
    const std::size_t leaf = farthest(away);
    if (away[leaf] < rules.min_branch || !(away[leaf] > 0))  // every point on one already
      break;
    // The branch leaves the centrelines at `junction`. Near the top it is a tunnel of its
    // own, dug from a nearby mouth: it starts at its own first node, since the junction's
    // grains are the other tunnel's (a path from the shared top pulls its upper part over
    // to the other mouth). Deeper down it is a branch, from the junction.
    std::size_t junction = leaf;
    while (back[junction] != n)
      junction = back[junction];
    const bool own_mouth = depth[junction] <= rules.min_branch;
    std::vector<std::size_t> path;  // from the leaf
    for (std::size_t v = leaf; v != n && !(own_mouth && v == junction); v = back[v])
      path.push_back(v);
    bool across_centrelines = false;
    if (!own_mouth) {
      // Across the centrelines: the arms leaving them within `look` of the junction
      // (along them), the straightest if it turns little enough.
      std::vector<char> on(n, 0), in_arm(n, 0);
      for (const std::size_t v : on_paths)
        on[v] = 1;
      for (const std::size_t v : path)
        in_arm[v] = 1;
      const Vector3d heading = heading_of(path);
      std::vector<double> along(n, -1);
      std::vector<std::size_t> via(n, n);
      along[junction] = 0;
      std::vector<std::size_t> stack{junction};
      double straightest = rules.max_turn_cos;
      std::size_t exit = n, into = n;
      while (!stack.empty()) {
        const std::size_t q = stack.back();
        stack.pop_back();
        for (const auto& [x, w] : adjacent[q]) {
          if (on[x]) {
            if (along[x] < 0 && along[q] + w <= rules.look) {
              along[x] = along[q] + w;
              via[x] = q;
              stack.push_back(x);
            }
          } else if (!in_arm[x]) {
            const double cosine = straightness(arm_from(q, x), q, heading, rules.look);
            if (cosine > straightest)
              straightest = cosine, exit = q, into = x;
          }
        }
      }
      if (exit != n) {
        std::vector<std::size_t> across;
        for (std::size_t v = exit; v != junction; v = via[v])
          across.push_back(v);
        path.insert(path.end(), across.rbegin(), across.rend());
        path.push_back(into);
        std::vector<char> taken = on;
        for (const std::size_t v : path)
          taken[v] = 1;
        go_straight(path, taken);
        across_centrelines = true;
      }
    }
    std::vector<Vector3d> line;
    for (const std::size_t v : path) {
      line.push_back(nodes[v]);
      on_paths.push_back(v);
    }
    // A branch from the junction (or its own first node) to its leaf; a tunnel across
    // the centrelines from its higher end.
    if (!across_centrelines || line.back()[2] > line.front()[2])
      std::reverse(line.begin(), line.end());
    out.push_back(std::move(line));
  }
  // A centreline that goes down and then climbs again by `min_climb` is two tunnels dug
  // from the surface whose bottoms the tree joined (ants dig down): each runs from its own
  // top to the lowest node.
  std::vector<std::vector<Vec3>> lines;
  const auto as_points = [](const std::vector<Vector3d>& line) {
    std::vector<Vec3> v;
    for (const Vector3d& x : line)
      v.push_back({x[0], x[1], x[2]});
    return v;
  };
  for (std::vector<Vector3d>& line : out) {
    const auto low = std::min_element(line.begin(), line.end(),
                                      [](const auto& p, const auto& q) { return p[2] < q[2]; });
    const double climb = std::min(line.front()[2], line.back()[2]) - (*low)[2];
    if (low == line.begin() || low + 1 == line.end() || climb < rules.min_climb) {
      lines.push_back(as_points(line));
      continue;
    }
    // Cut the longest link among the nodes near the bottom — where the tree jumped from
    // one tunnel's bottom to the other's — or else at the lowest node itself.
    const auto m = static_cast<std::size_t>(low - line.begin());
    std::size_t cut = m;
    double longest = -1;
    for (std::size_t k = 1; k + 2 < line.size(); ++k) {
      const double band = (*low)[2] + 0.25 * climb;
      const double length = (line[k + 1] - line[k]).norm();
      if (line[k][2] <= band && line[k + 1][2] <= band && length > longest)
        longest = length, cut = k;
    }
    const auto split = line.begin() + static_cast<std::ptrdiff_t>(cut);
    std::vector<Vector3d> first(line.begin(), split + 1);
    std::vector<Vector3d> second(longest >= 0 ? split + 1 : split, line.end());
    std::reverse(second.begin(), second.end());
    lines.push_back(as_points(first));
    lines.push_back(as_points(second));
  }
  return lines;
}

}  // namespace burrow::tunnel
