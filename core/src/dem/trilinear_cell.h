#pragma once
// One cell of a shape's level set and its trilinear interpolant, shared by the contact
// kernel (nodes in a slave's level set) and bond creation (closest points).

#include <cstdint>

#include "engine.h"

namespace burrow::dem::detail {

/// The eight corner samples of cell (i, j, k) and the position (fx, fy, fz) ∈ [0, 1]³ in it.
struct TrilinearCell {
  double c000, c100, c010, c110, c001, c101, c011, c111;
  double fx, fy, fz;

  TrilinearCell(const ShapeRef& s, std::int64_t i, std::int64_t j, std::int64_t k, double x,
                double y, double z)
      : fx(x), fy(y), fz(z) {
    const std::int64_t sy = s.nx, sz = s.nx * s.ny;
    const float* c = s.phi + i + sy * j + sz * k;
    c000 = c[0];
    c100 = c[1];
    c010 = c[sy];
    c110 = c[sy + 1];
    c001 = c[sz];
    c101 = c[sz + 1];
    c011 = c[sz + sy];
    c111 = c[sz + sy + 1];
  }

  [[nodiscard]] double value() const {
    const double x00 = c000 + fx * (c100 - c000), x10 = c010 + fx * (c110 - c010);
    const double x01 = c001 + fx * (c101 - c001), x11 = c011 + fx * (c111 - c011);
    const double y0 = x00 + fy * (x10 - x00), y1 = x01 + fy * (x11 - x01);
    return y0 + fz * (y1 - y0);
  }

  /// Gradient of the interpolant per grid cell (multiply by 1/h for per metre).
  [[nodiscard]] Vec3 gradient() const {
    const double x00 = c000 + fx * (c100 - c000), x10 = c010 + fx * (c110 - c010);
    const double x01 = c001 + fx * (c101 - c001), x11 = c011 + fx * (c111 - c011);
    const double y0 = x00 + fy * (x10 - x00), y1 = x01 + fy * (x11 - x01);
    const double dx0 = (c100 - c000) + fy * ((c110 - c010) - (c100 - c000));
    const double dx1 = (c101 - c001) + fy * ((c111 - c011) - (c101 - c001));
    return {dx0 + fz * (dx1 - dx0), (x10 - x00) + fz * ((x11 - x01) - (x10 - x00)), y1 - y0};
  }
};

}  // namespace burrow::dem::detail
