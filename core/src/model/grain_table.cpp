#include "burrow/model/grain_table.h"

namespace burrow {

void GrainTable::resize(std::size_t n) {
  id.resize(n, 0);
  voxel_count.resize(n, 0);
  volume.resize(n, 0);
  centroid.resize(n, Vec3{0, 0, 0});
  principal_inertia.resize(n, Vec3{0, 0, 0});
  orientation.resize(n, Quat{1, 0, 0, 0});
  radius.resize(n, 0);
  equivalent_radius.resize(n, 0);
  bounding_box.resize(n, {0, 0, 0, 0, 0, 0});
  flags.resize(n, 0);
  surface_area.resize(n, 0);
  sphericity.resize(n, 0);
  coordination.resize(n, 0);
}

bool GrainTable::consistent() const {
  const std::size_t n = id.size();
  return voxel_count.size() == n && volume.size() == n && centroid.size() == n &&
         principal_inertia.size() == n && orientation.size() == n && radius.size() == n &&
         equivalent_radius.size() == n && bounding_box.size() == n && flags.size() == n &&
         surface_area.size() == n && sphericity.size() == n && coordination.size() == n;
}

}  // namespace burrow
