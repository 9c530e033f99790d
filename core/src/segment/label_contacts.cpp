#include "burrow/segment/label_contacts.h"

#include <algorithm>
#include <unordered_map>

#include "burrow/error.h"

namespace burrow::segment {

ContactList find_label_contacts(const Volume& labels, std::int64_t min_faces, Progress progress) {
  if (labels.type != VoxelType::uint32 || !labels.in_memory()) {
    throw FileError("find_label_contacts: expected an in-memory uint32 label volume, got " +
                    std::string(voxel_type_name(labels.type)));
  }
  progress.begin_step("finding contacts");
  const std::int64_t nx = labels.dims[0], ny = labels.dims[1], nz = labels.dims[2];
  const std::span<const std::uint32_t> v = labels.as<std::uint32_t>();
  // Faces per unordered pair, keyed a << 32 | b with a < b; per face direction because
  // the face area differs with anisotropic spacing.
  std::unordered_map<std::uint64_t, std::array<std::int64_t, 3>> faces;
  auto touch = [&](std::uint32_t a, std::uint32_t b, int direction) {
    if (a == 0 || b == 0 || a == b)
      return;
    const auto [lo, hi] = std::minmax(a, b);
    ++faces[(std::uint64_t{lo} << 32) | hi][direction];
  };
  const std::int64_t sy = nx, sz = nx * ny;
  for (std::int64_t k = 0; k < nz; ++k) {
    for (std::int64_t j = 0; j < ny; ++j) {
      const std::uint32_t* row = v.data() + j * sy + k * sz;
      for (std::int64_t i = 0; i < nx; ++i) {
        const std::uint32_t a = row[i];
        if (a == 0)
          continue;
        if (i + 1 < nx)
          touch(a, row[i + 1], 0);
        if (j + 1 < ny)
          touch(a, row[i + sy], 1);
        if (k + 1 < nz)
          touch(a, row[i + sz], 2);
      }
    }
    if ((k & 15) == 0) {
      progress.update(double(k) / double(nz));
      progress.check_cancelled();
    }
  }
  const double face_area[3] = {labels.spacing[1] * labels.spacing[2],
                               labels.spacing[0] * labels.spacing[2],
                               labels.spacing[0] * labels.spacing[1]};
  std::vector<std::pair<std::uint64_t, std::array<std::int64_t, 3>>> sorted(faces.begin(),
                                                                            faces.end());
  std::sort(sorted.begin(), sorted.end(),
            [](const auto& x, const auto& y) { return x.first < y.first; });
  ContactList out;
  for (const auto& [key, count] : sorted) {
    if (count[0] + count[1] + count[2] < min_faces)
      continue;
    out.pairs.push_back(
        {static_cast<std::uint32_t>(key >> 32), static_cast<std::uint32_t>(key & 0xffffffffu)});
    out.area.push_back(double(count[0]) * face_area[0] + double(count[1]) * face_area[1] +
                       double(count[2]) * face_area[2]);
  }
  progress.update(1.0);
  return out;
}

void count_coordination(GrainTable& grains, const ContactList& contacts) {
  std::unordered_map<std::uint32_t, std::size_t> row_of;
  row_of.reserve(grains.size());
  for (std::size_t r = 0; r < grains.size(); ++r)
    row_of.emplace(grains.id[r], r);
  grains.coordination.assign(grains.size(), 0);
  for (const auto& [a, b] : contacts.pairs) {
    for (const std::uint32_t id : {a, b}) {
      if (auto it = row_of.find(id); it != row_of.end())
        ++grains.coordination[it->second];
    }
  }
}

}  // namespace burrow::segment
