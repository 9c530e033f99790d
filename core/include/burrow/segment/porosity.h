#pragma once
// Grey-level (partial-volume) porosity of the sand, in windows and in bulk
// (notes/science.md §1 "Normalisation and porosity").

#include <cstdint>
#include <vector>

#include "burrow/model/porosity_field.h"
#include "burrow/model/project.h"
#include "burrow/model/volume.h"
#include "burrow/progress.h"
#include "burrow/segment/segmentation.h"

namespace burrow::segment {

/// Porosity from grey values: a voxel at the pore peak is all pore (1), one at the solid
/// peak all solid (0), and one between holds pore in proportion (the partial-volume
/// reading of a voxel on a grain's edge); window and bulk means are clamped to [0, 1] (not
/// each voxel: noise beyond the peaks would bias them).
///
/// Counted: voxels inside the container (when defined, shrunk by one voxel: the wall is not
/// sand; without one the whole volume counts, as for a scan cropped to the sand — air
/// around an uncropped sample would then read as pore, so give or detect the container)
/// and below the sand's surface — the highest slice whose solid fraction is at least
/// half the median of the slices that hold sand; the air above the sand is not pore space.
/// The windows are cubes of `window_m` (rounded to whole voxels) tiling the scan from voxel
/// 0; a window with less than half its voxels counted is NaN. Deterministic. Throws
/// ParameterError for a non-positive window or peaks the wrong way round, FileError when
/// no slice holds sand.
[[nodiscard]] PorosityField measure_porosity(const Volume& scan, const GreyPeaks& peaks,
                                             const Container& container, double window_m,
                                             Progress progress = {});

}  // namespace burrow::segment
