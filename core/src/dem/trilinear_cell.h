#pragma once
// One cell of a shape's level set: its trilinear interpolant, and a gradient continuous
// across cells; shared by the contact kernel (nodes in a slave's level set) and bond
// creation (closest points).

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
};

/// A gradient that is continuous across cell faces (per grid cell; multiply by 1/h): the
/// central differences of φ at the cell's eight corners (one-sided on the grid's edge),
/// interpolated trilinearly to (fx, fy, fz).
///
/// The trilinear interpolant's own gradient jumps where a point crosses a face, by up to
/// tens of degrees near a grain's edges. A contact node held on such a face is pushed
/// back from both sides: measured on the demo packing, one single-node contact flipped
/// its force direction by 32° every step while its grain moved 10⁻¹³ m, so no relaxation
/// could bring the unbalanced force below a few per cent. With this normal the force is
/// continuous in the node's position.
[[nodiscard]] inline Vec3 continuous_gradient(const ShapeRef& s, std::int64_t i, std::int64_t j,
                                              std::int64_t k, double fx, double fy, double fz) {
  const std::int64_t n[3] = {s.nx, s.ny, s.nz};
  const std::int64_t stride[3] = {1, s.nx, s.nx * s.ny};
  const std::int64_t base[3] = {i, j, k};
  const double f[3] = {fx, fy, fz};
  Vec3 gradient{0, 0, 0};
  for (int corner = 0; corner < 8; ++corner) {
    std::int64_t at[3];
    double weight = 1;
    for (int d = 0; d < 3; ++d) {
      const int up = (corner >> d) & 1;
      at[d] = base[d] + up;
      weight *= up ? f[d] : 1 - f[d];
    }
    const std::int64_t index = at[0] + stride[1] * at[1] + stride[2] * at[2];
    for (int d = 0; d < 3; ++d) {
      const std::int64_t lo = at[d] > 0 ? 1 : 0, hi = at[d] < n[d] - 1 ? 1 : 0;
      const double difference =
          static_cast<double>(s.phi[index + hi * stride[d]]) - s.phi[index - lo * stride[d]];
      gradient[d] += weight * difference / static_cast<double>(lo + hi);
    }
  }
  return gradient;
}

}  // namespace burrow::dem::detail
