#include "burrow/tunnel/camera_path.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "burrow/error.h"
#include "burrow/tunnel/spline.h"

namespace burrow::tunnel {

namespace {

double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
Vec3 sub(const Vec3& a, const Vec3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
Vec3 axpy(double s, const Vec3& x, const Vec3& y) {
  return {s * x[0] + y[0], s * x[1] + y[1], s * x[2] + y[2]};
}
Vec3 normalised(const Vec3& v) {
  const double n = std::sqrt(dot(v, v));
  return n > 0 ? Vec3{v[0] / n, v[1] / n, v[2] / n} : v;
}
// `v` with its component along unit `t` removed, normalised; a fallback ⟂ direction when
// `v` is (nearly) parallel to `t`.
Vec3 perpendicular(const Vec3& v, const Vec3& t) {
  Vec3 p = axpy(-dot(v, t), t, v);
  if (dot(p, p) < 1e-12 * std::max(1.0, dot(v, v))) {
    const Vec3 other = std::abs(t[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    p = axpy(-dot(other, t), t, other);
  }
  return normalised(p);
}

}  // namespace

std::vector<Vec3> parallel_transport_up(std::span<const Vec3> positions,
                                        std::span<const Vec3> tangents, const Vec3& initial_up) {
  std::vector<Vec3> up(positions.size());
  if (positions.empty()) {
    return up;
  }
  up[0] = perpendicular(initial_up, tangents[0]);
  for (std::size_t i = 0; i + 1 < positions.size(); ++i) {
    // Reflect frame i in the plane bisecting the chord, then in the plane bisecting the
    // reflected tangent and the next one.
    const Vec3 v1 = sub(positions[i + 1], positions[i]);
    const double c1 = dot(v1, v1);
    if (c1 <= 0) {
      up[i + 1] = perpendicular(up[i], tangents[i + 1]);
      continue;
    }
    const Vec3 r_left = axpy(-2 * dot(v1, up[i]) / c1, v1, up[i]);
    const Vec3 t_left = axpy(-2 * dot(v1, tangents[i]) / c1, v1, tangents[i]);
    const Vec3 v2 = sub(tangents[i + 1], t_left);
    const double c2 = dot(v2, v2);
    const Vec3 r_next = c2 > 0 ? axpy(-2 * dot(v2, r_left) / c2, v2, r_left) : r_left;
    up[i + 1] = perpendicular(r_next, tangents[i + 1]);  // removes rounding drift only
  }
  return up;
}

std::vector<CameraPose> flythrough_path(const Tunnel& tunnel, double step_m, double look_ahead_m) {
  if (tunnel.knots.size() < 4) {
    throw ParameterError("flythrough: tunnel " + std::to_string(tunnel.id) + " has " +
                         std::to_string(tunnel.knots.size()) + " knots; expected at least 4");
  }
  if (!(step_m > 0) || !(look_ahead_m >= 0) || !std::isfinite(step_m) ||
      !std::isfinite(look_ahead_m)) {
    throw ParameterError("flythrough: step " + std::to_string(step_m) + " m and look-ahead " +
                         std::to_string(look_ahead_m) +
                         " m; expected a positive step and a look-ahead ≥ 0");
  }
  // Sample finely enough for both the camera step and a smooth transport.
  const double length = sample_by_arc_length(tunnel.knots, 2).back().arc_length;
  if (!(length > 0)) {
    throw ParameterError("flythrough: tunnel " + std::to_string(tunnel.id) +
                         " has zero length (all its knots coincide); expected a curve");
  }
  const auto fine_count = static_cast<std::size_t>(
      std::clamp(std::ceil(length / std::min(step_m, length / 200)), 2.0, 1.0e6));
  const std::vector<TunnelSample> fine = sample_by_arc_length(tunnel.knots, fine_count + 1);
  std::vector<Vec3> positions(fine.size()), tangents(fine.size());
  for (std::size_t i = 0; i < fine.size(); ++i) {
    positions[i] = fine[i].position;
    tangents[i] = fine[i].tangent;
  }
  const std::vector<Vec3> up = parallel_transport_up(positions, tangents, Vec3{0, 0, 1});

  // Linear interpolation between fine samples, by arc length.
  const double fine_step = length / static_cast<double>(fine.size() - 1);
  const auto at = [&](double s) {
    const double u = std::clamp(s / fine_step, 0.0, static_cast<double>(fine.size() - 1));
    const auto i = std::min(static_cast<std::size_t>(u), fine.size() - 2);
    return std::pair{i, u - static_cast<double>(i)};
  };
  const auto lerp = [](const Vec3& a, const Vec3& b, double w) {
    return Vec3{a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1]), a[2] + w * (b[2] - a[2])};
  };
  std::vector<CameraPose> poses;
  const auto count = static_cast<std::size_t>(std::floor(length / step_m)) + 1;
  poses.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    const double s = std::min(length, static_cast<double>(k) * step_m);
    const auto [i, w] = at(s);
    CameraPose pose;
    pose.arc_length = s;
    pose.position = lerp(positions[i], positions[i + 1], w);
    Vec3 forward = normalised(lerp(tangents[i], tangents[i + 1], w));
    // Towards the point ahead, clamped to the tunnel's end so the view does not snap back
    // to the tangent there; at the very end the tangent.
    if (look_ahead_m > 0 && s < length) {
      const auto [j, wj] = at(std::min(length, s + look_ahead_m));
      const Vec3 target = lerp(positions[j], positions[j + 1], wj);
      const Vec3 towards = sub(target, pose.position);
      if (dot(towards, towards) > 0) {
        forward = normalised(towards);
      }
    }
    pose.forward = forward;
    pose.up = perpendicular(lerp(up[i], up[i + 1], w), forward);
    poses.push_back(pose);
  }
  return poses;
}

}  // namespace burrow::tunnel
