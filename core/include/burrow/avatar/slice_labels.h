#pragma once
// Which grain's avatar covers each pixel of a scan slice: the label overlay of the app's
// slice views, computed from the level sets rather than stored label volumes, so it exists
// for every scan of a project (frames included, through their registration) and follows
// the grains that are still there.

#include <cstdint>
#include <span>
#include <vector>

#include "burrow/model/avatar.h"
#include "burrow/model/grain_table.h"
#include "burrow/model/types.h"
#include "burrow/model/volume.h"

namespace burrow::avatar {

/// The pixels of slice `index` across axis `axis` (0: x, a sagittal slice; 1: y, coronal;
/// 2: z, axial) of a volume with the geometry of `volume` (dims, spacing, origin; its voxels
/// are not read). The slice's pixel (u, v) is voxel (index, u, v) for axis 0, (u, index, v)
/// for 1 and (u, v, index) for 2; the result is row-major with u fastest.
struct SliceGeometry {
  int axis = 2;
  std::int64_t index = 0;
  std::int64_t width = 0, height = 0;  ///< pixels along u and v
};
[[nodiscard]] SliceGeometry slice_geometry(const Volume& volume, int axis, std::int64_t index);

/// Per pixel of that slice: 1 + the GrainTable row of the grain whose avatar contains the
/// pixel's centre (φ < 0; the most negative φ where avatars overlap), or 0. Pixel centres
/// are taken into the reference scan's frame by `to_reference` (Scan::to_reference); only
/// grains with `present[row]` set count (empty: all). Avatars are matched to rows by grain
/// id; a grain without one is its equivalent sphere at its centroid. Throws ParameterError
/// for an axis other than 0–2 or an index outside the volume.
[[nodiscard]] std::vector<std::uint32_t> label_slice(const AvatarSet& avatars,
                                                     const GrainTable& grains, const Volume& volume,
                                                     int axis, std::int64_t index,
                                                     const RigidTransform& to_reference = {},
                                                     std::span<const std::uint8_t> present = {});

}  // namespace burrow::avatar
