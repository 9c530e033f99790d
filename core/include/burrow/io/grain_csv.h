#pragma once
// The grain table, the contact list and the porosity field as CSV, for spreadsheets and scripts
// (docs/user-guide.md "Exporting grains and avatars").

#include <string>

#include "burrow/model/project.h"

namespace burrow::io {

/// One row per grain, lengths in mm: id, voxels, volume_mm3, equivalent_radius_mm,
/// radius_mm, x_mm, y_mm, z_mm, axis_a_mm, axis_b_mm, axis_c_mm, elongation, flatness,
/// surface_area_mm2, sphericity, coordination, removal_frame (−1 never), flags.
[[nodiscard]] std::string grains_csv(const Project& project);

/// One row per porosity window that holds sand: x_mm, y_mm, z_mm (its centre), porosity;
/// a first comment line gives the window and the bulk porosity.
[[nodiscard]] std::string porosity_csv(const PorosityField& field);

/// One row per contact: grain_a, grain_b, area_mm2.
[[nodiscard]] std::string contacts_csv(const ContactList& contacts);

}  // namespace burrow::io
