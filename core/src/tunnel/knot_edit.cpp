#include "burrow/tunnel/knot_edit.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>
#include <vector>

#include "burrow/error.h"
#include "burrow/tunnel/spline.h"
#include "burrow/tunnel/tunnels.h"

namespace burrow::tunnel {

namespace {

double distance_squared(const Vec3& a, const Vec3& b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}

}  // namespace

void apply_knot_edit(Tunnel& tunnel, const KnotEdit& edit, const GrainTable& grains,
                     const Excavation& excavation, const TunnelParameters& p) {
  const std::string name = "tunnel " + std::to_string(tunnel.id);
  using Kind = KnotEdit::Kind;
  if (edit.kind == Kind::lock || edit.kind == Kind::unlock) {
    tunnel.locked = edit.kind == Kind::lock;
    return;
  }
  if (tunnel.locked) {
    throw ParameterError(name + " is locked; unlock it to edit its knots");
  }
  const std::size_t n = tunnel.knots.size();
  const std::size_t last = edit.kind == Kind::insert ? n : n - 1;
  if (n == 0 || edit.knot > last) {
    throw ParameterError("knot " + std::to_string(edit.knot) + " of " + name + "; expected 0.." +
                         std::to_string(last));
  }
  if (edit.kind != Kind::remove && !std::all_of(edit.position.begin(), edit.position.end(),
                                                [](double x) { return std::isfinite(x); })) {
    throw ParameterError("a knot of " + name + " must have finite coordinates");
  }
  if (edit.kind == Kind::remove && n <= 4) {
    throw ParameterError(name + " has " + std::to_string(n) +
                         " knots, the fewest a cubic spline needs");
  }
  Tunnel edited = tunnel;
  const auto at = edited.knots.begin() + static_cast<std::ptrdiff_t>(edit.knot);
  switch (edit.kind) {
    case Kind::move:
      *at = edit.position;
      break;
    case Kind::insert:
      edited.knots.insert(at, edit.position);
      break;
    case Kind::remove:
      edited.knots.erase(at);
      break;
    default:
      assert(false);
  }
  derive_tunnel(edited, grains, excavation, p);
  tunnel = std::move(edited);
}

void record_hand_edit(Project& project) {
  const Provenance* old = project.provenance_of("tunnels");
  std::vector<std::string> inputs = old != nullptr ? old->inputs : std::vector<std::string>{};
  if (std::find(inputs.begin(), inputs.end(), "hand-edited knots") == inputs.end()) {
    inputs.push_back("hand-edited knots");
  }
  project.set_provenance(make_provenance("tunnels", project.parameters, std::move(inputs)));
}

double nearest_parameter(std::span<const Vec3> knots, const Vec3& point) {
  assert(knots.size() >= 4);
  const std::size_t spans = knots.size() - 3;
  const std::size_t samples = 64 * spans;
  std::size_t best = 0;
  double best_d2 = distance_squared(evaluate_spline(knots, 0).position, point);
  for (std::size_t i = 1; i <= samples; ++i) {
    const double d2 = distance_squared(evaluate_spline(knots, double(i) / samples).position, point);
    if (d2 < best_d2) {
      best_d2 = d2;
      best = i;
    }
  }
  double a = double(best > 0 ? best - 1 : 0) / samples;
  double b = double(std::min(best + 1, samples)) / samples;
  const double golden = (std::sqrt(5.0) - 1) / 2;
  const auto f = [&](double t) {
    return distance_squared(evaluate_spline(knots, t).position, point);
  };
  double c = b - golden * (b - a), d = a + golden * (b - a);
  double fc = f(c), fd = f(d);
  while (b - a > 1e-10) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - golden * (b - a);
      fc = f(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + golden * (b - a);
      fd = f(d);
    }
  }
  return 0.5 * (a + b);
}

std::size_t knot_insertion_index(std::size_t knot_count, double t) {
  assert(knot_count >= 4);
  const std::size_t spans = knot_count - 3;
  const double u = std::clamp(t, 0.0, 1.0) * double(spans);
  const std::size_t span = std::min(spans - 1, static_cast<std::size_t>(u));
  // Span j is weighted by knots j..j+3, most by j+1 and j+2.
  return span + 2;
}

}  // namespace burrow::tunnel
