#pragma once
// Contacts between grains from a label volume: labels that share voxel faces touch
// (spam's contactingLabels, docs/algorithms.md "Measurements").

#include <cstdint>

#include "burrow/model/contact_list.h"
#include "burrow/model/grain_table.h"
#include "burrow/model/volume.h"
#include "burrow/progress.h"

namespace burrow::segment {

/// Every pair of different non-zero labels of `labels` (in-memory uint32) that share at
/// least `min_faces` voxel faces, sorted by (a, b), with the shared area (faces × face
/// area, m²). Throws FileError for a volume that is not an in-memory uint32 volume.
[[nodiscard]] ContactList find_label_contacts(const Volume& labels, std::int64_t min_faces = 1,
                                              Progress progress = {});

/// Sets `grains.coordination` to the number of contacts of each grain in `contacts`
/// (grains not in the table are ignored).
void count_coordination(GrainTable& grains, const ContactList& contacts);

}  // namespace burrow::segment
