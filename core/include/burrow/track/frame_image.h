#pragma once
// A low-resolution frame as floats in memory, and trilinear sampling of it at points of
// the reference scan's world frame.

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <vector>

#include "burrow/model/types.h"
#include "burrow/model/volume.h"

namespace burrow::track {

/// Grey values on a regular grid: voxel (i, j, k) at origin + (i, j, k) · spacing (m, the
/// frame's own world frame), x fastest.
struct FrameImage {
  Index3 dims{0, 0, 0};
  double spacing = 0;                 ///< m
  Vec3 origin{};                      ///< m
  VoxelType type{VoxelType::uint16};  ///< the type the file stores (grey is float whatever it is)
  std::vector<float> grey;
};

/// Reads a frame (any format of io/volume_io.h, any voxel type) into floats. The voxel
/// size comes from the file, or from `voxel_size_mm` when given. Throws FileError naming
/// the file when it cannot be read, ParameterError when it says nothing of its voxel size
/// and none is given, or when its voxels are not cubes.
[[nodiscard]] FrameImage load_frame_image(const std::filesystem::path& path,
                                          std::optional<double> voxel_size_mm = {});
/// The same, streaming slice by slice into `image`, whose buffer is reused: a series of
/// frames of one size then costs no fresh allocation (and no page zeroing) per frame.
void load_frame_image(const std::filesystem::path& path, std::optional<double> voxel_size_mm,
                      FrameImage& image);

/// Frame voxel coordinates (fractional: 0 is the centre of voxel 0).
using VoxelPoint = std::array<double, 3>;

/// Samples a frame at reference-world points through the frame's registration
/// (x_reference = R x_frame + t).
class FrameSampler {
 public:
  FrameSampler(const FrameImage& image, const RigidTransform& frame_to_reference);

  /// Frame voxel coordinates of a reference-world point.
  [[nodiscard]] VoxelPoint voxel_of(const std::array<float, 3>& x) const {
    VoxelPoint g;
    for (int r = 0; r < 3; ++r)
      g[r] = to_voxel_[r][0] * x[0] + to_voxel_[r][1] * x[1] + to_voxel_[r][2] * x[2] + offset_[r];
    return g;
  }

  /// The grey value at frame voxel coordinates `g` (trilinear); NaN outside the frame.
  [[nodiscard]] float at_voxel(const VoxelPoint& g) const {
    const Index3& n = image_.dims;
    if (!(g[0] >= 0 && g[1] >= 0 && g[2] >= 0 && g[0] <= double(n[0] - 1) &&
          g[1] <= double(n[1] - 1) && g[2] <= double(n[2] - 1)))
      return std::numeric_limits<float>::quiet_NaN();
    std::int64_t c[3];
    double f[3], s[3];
    for (int a = 0; a < 3; ++a) {
      // The last cell along an axis of one sample has no neighbour: stride 0.
      c[a] = std::min<std::int64_t>(static_cast<std::int64_t>(g[a]),
                                    std::max<std::int64_t>(n[a] - 2, 0));
      f[a] = g[a] - double(c[a]);
    }
    s[0] = n[0] > 1 ? 1 : 0;
    s[1] = n[1] > 1 ? double(n[0]) : 0;
    s[2] = n[2] > 1 ? double(n[0] * n[1]) : 0;
    const auto sx = static_cast<std::int64_t>(s[0]), sy = static_cast<std::int64_t>(s[1]),
               sz = static_cast<std::int64_t>(s[2]);
    const float* v =
        image_.grey.data() + static_cast<std::size_t>(c[0] + n[0] * (c[1] + n[1] * c[2]));
    const double c00 = v[0] + f[0] * (v[sx] - v[0]);
    const double c10 = v[sy] + f[0] * (v[sy + sx] - v[sy]);
    const double c01 = v[sz] + f[0] * (v[sz + sx] - v[sz]);
    const double c11 = v[sy + sz] + f[0] * (v[sy + sz + sx] - v[sy + sz]);
    const double c0 = c00 + f[1] * (c10 - c00), c1 = c01 + f[1] * (c11 - c01);
    return static_cast<float>(c0 + f[2] * (c1 - c0));
  }

  /// The grey value at a reference-world point; NaN outside the frame.
  [[nodiscard]] float at(const std::array<float, 3>& x) const { return at_voxel(voxel_of(x)); }

  [[nodiscard]] const FrameImage& image() const { return image_; }

 private:
  const FrameImage& image_;
  double to_voxel_[3][3];  // reference world → frame voxel coordinates: linear part
  double offset_[3];
};

}  // namespace burrow::track
