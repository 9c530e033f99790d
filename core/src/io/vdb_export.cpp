#include "burrow/io/vdb_export.h"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/SignedFloodFill.h>

#include <Eigen/Geometry>
#include <cmath>

#include "burrow/error.h"
#include "burrow/io/atomic_file.h"

namespace burrow::io {

void write_vdb(const AvatarSet& avatars, const std::filesystem::path& path, Progress progress) {
  openvdb::initialize();  // idempotent; registers the grid types
  progress.begin_step("writing OpenVDB level sets");
  openvdb::GridPtrVec grids;
  grids.reserve(avatars.size());
  for (std::size_t a = 0; a < avatars.size(); ++a) {
    const AvatarView v = avatars.view(a);
    const double h = v.grid_spacing;
    const float band = static_cast<float>(3 * h);
    openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(band);
    grid->setGridClass(openvdb::GRID_LEVEL_SET);
    grid->setName("grain_" + std::to_string(v.grain_id));
    const Eigen::Matrix3d r =
        Eigen::Quaterniond(v.orientation[0], v.orientation[1], v.orientation[2], v.orientation[3])
            .normalized()
            .toRotationMatrix();
    const Eigen::Vector3d t =
        r * Eigen::Vector3d(v.grid_origin[0], v.grid_origin[1], v.grid_origin[2]) +
        Eigen::Vector3d(v.center_of_mass[0], v.center_of_mass[1], v.center_of_mass[2]);
    // OpenVDB maps row vectors: world = ijk · M, translation in the last row.
    openvdb::math::Mat4d m = openvdb::math::Mat4d::identity();
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j)
        m(i, j) = h * r(j, i);
      m(3, i) = t[i];
    }
    grid->setTransform(openvdb::math::Transform::createLinearTransform(m));
    auto accessor = grid->getAccessor();
    std::size_t at = 0;
    for (std::int64_t k = 0; k < v.grid_dims[2]; ++k)
      for (std::int64_t j = 0; j < v.grid_dims[1]; ++j)
        for (std::int64_t i = 0; i < v.grid_dims[0]; ++i, ++at) {
          const float phi = v.phi[at];
          if (std::abs(phi) < band)
            accessor.setValue(
                openvdb::Coord(static_cast<int>(i), static_cast<int>(j), static_cast<int>(k)), phi);
        }
    openvdb::tools::signedFloodFill(grid->tree());
    grids.push_back(grid);
    if ((a & 255) == 0) {
      progress.update(0.9 * double(a) / double(avatars.size()));
      progress.check_cancelled();
    }
  }
  AtomicReplacement replacement(path);
  try {
    openvdb::io::File file(replacement.temporary().string());
    file.write(grids);
    file.close();
  } catch (const openvdb::Exception& e) {
    throw FileError("'" + path.string() + "': cannot write OpenVDB file: " + e.what());
  }
  replacement.commit();
  progress.update(1.0);
}

}  // namespace burrow::io
