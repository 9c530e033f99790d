#include "burrow/track/frame_image.h"

#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <cmath>

#include "burrow/error.h"
#include "burrow/io/volume_io.h"

namespace burrow::track {

FrameImage load_frame_image(const std::filesystem::path& path,
                            std::optional<double> voxel_size_mm) {
  io::ReadOptions options;
  options.voxel_size_mm = voxel_size_mm;
  const Volume volume = io::read_volume(path, options);
  const Vec3& s = volume.spacing;
  if (std::abs(s[0] - s[1]) > 1e-6 * s[0] || std::abs(s[0] - s[2]) > 1e-6 * s[0])
    throw ParameterError("'" + path.string() + "': voxels of " + std::to_string(s[0] * 1e3) +
                         " × " + std::to_string(s[1] * 1e3) + " × " + std::to_string(s[2] * 1e3) +
                         " mm; expected cubic voxels");
  FrameImage image;
  image.dims = volume.dims;
  image.spacing = s[0];
  image.origin = volume.origin;
  image.grey.resize(static_cast<std::size_t>(volume.voxel_count()));
  tbb::parallel_for(
      std::size_t{0}, image.grey.size(), std::size_t{1} << 16, [&](std::size_t begin) {
        const std::size_t end = std::min(image.grey.size(), begin + (std::size_t{1} << 16));
        for (std::size_t i = begin; i < end; ++i)
          image.grey[i] = static_cast<float>(volume.value(i));
      });
  return image;
}

FrameSampler::FrameSampler(const FrameImage& image, const RigidTransform& frame_to_reference)
    : image_(image) {
  const Quat& q = frame_to_reference.rotation;
  const Eigen::Matrix3d r =
      Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  const Eigen::Vector3d t(frame_to_reference.translation[0], frame_to_reference.translation[1],
                          frame_to_reference.translation[2]);
  // x_frame = Rᵀ (x_reference − t); voxel = (x_frame − origin) / spacing.
  const Eigen::Matrix3d linear = r.transpose() / image.spacing;
  const Eigen::Vector3d offset =
      -(r.transpose() * t + Eigen::Vector3d(image.origin[0], image.origin[1], image.origin[2])) /
      image.spacing;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      to_voxel_[i][j] = linear(i, j);
    offset_[i] = offset[i];
  }
}

}  // namespace burrow::track
