#include "burrow/track/frame_image.h"

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <span>

#include "burrow/error.h"
#include "burrow/io/volume_io.h"

namespace burrow::track {

namespace {

template <typename T>
void convert_slice(std::span<const std::byte> bytes, float* out) {
  const std::size_t n = bytes.size() / sizeof(T);
  for (std::size_t i = 0; i < n; ++i) {
    T v;
    std::memcpy(&v, bytes.data() + i * sizeof(T), sizeof(T));
    out[i] = static_cast<float>(v);
  }
}

}  // namespace

FrameImage load_frame_image(const std::filesystem::path& path,
                            std::optional<double> voxel_size_mm) {
  FrameImage image;
  load_frame_image(path, voxel_size_mm, image);
  return image;
}

void load_frame_image(const std::filesystem::path& path, std::optional<double> voxel_size_mm,
                      FrameImage& image) {
  io::ReadOptions options;
  options.voxel_size_mm = voxel_size_mm;
  const std::unique_ptr<io::VolumeReader> reader = io::open_volume(path, options);
  const io::VolumeInfo& info = reader->info();
  if (!info.spacing)
    throw ParameterError("'" + path.string() +
                         "': the file does not say its voxel size; give it (--voxel-size MM)");
  const Vec3& s = *info.spacing;
  if (std::abs(s[0] - s[1]) > 1e-6 * s[0] || std::abs(s[0] - s[2]) > 1e-6 * s[0])
    throw ParameterError("'" + path.string() + "': voxels of " + std::to_string(s[0] * 1e3) +
                         " × " + std::to_string(s[1] * 1e3) + " × " + std::to_string(s[2] * 1e3) +
                         " mm; expected cubic voxels");
  image.dims = info.dims;
  image.spacing = s[0];
  image.origin = info.origin;
  image.type = info.type;
  const auto plane = static_cast<std::size_t>(info.dims[0] * info.dims[1]);
  image.grey.resize(plane * static_cast<std::size_t>(info.dims[2]));
  std::vector<std::byte> slice(info.slice_bytes());
  for (std::int64_t z = 0; z < info.dims[2]; ++z) {
    reader->read_slice(z, slice);
    float* out = image.grey.data() + static_cast<std::size_t>(z) * plane;
    switch (info.type) {
      case VoxelType::uint8:
        convert_slice<std::uint8_t>(slice, out);
        break;
      case VoxelType::uint16:
        convert_slice<std::uint16_t>(slice, out);
        break;
      case VoxelType::float32:
        convert_slice<float>(slice, out);
        break;
      case VoxelType::uint32:
        convert_slice<std::uint32_t>(slice, out);
        break;
    }
  }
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
