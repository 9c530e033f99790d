#pragma once
// The Caltech LS-DEM morphology format (Kawamoto et al. 2016 and its descendants): one
// text file per grain, so that LS-DEM users can run their own code on Burrow's avatars
// and bring avatars made elsewhere (docs/file-format.md "LS-DEM morphologies").
//
// morph_<k>.dat, k = 1, 2, … — eight lines, lengths in voxels (kg–voxel–s units):
//   1  mass (kg)
//   2  principal moments of inertia Ixx Iyy Izz (kg·voxel²)
//   3  centre of mass in the level-set grid's index coordinates (cmLset)
//   4  number of surface nodes n
//   5  the nodes, 3n numbers: x y z relative to the centre of mass, principal frame
//   6  bounding radius (voxels)
//   7  level-set grid dimensions nx ny nz (integers)
//   8  the level set, nx·ny·nz numbers, x fastest, voxels (negative inside)
// Beside them Burrow writes positions.dat (centre of mass x y z in voxels, one grain per
// line), rotations.dat (unit quaternion w x y z, principal frame → world), grain_ids.dat
// (Burrow's grain id per line) and README.txt stating the voxel size.

#include <filesystem>

#include "burrow/model/avatar.h"
#include "burrow/model/project.h"
#include "burrow/progress.h"

namespace burrow::io {

/// Writes every avatar as morph_<k>.dat (k = row + 1) plus the files above into
/// `directory` (created if missing). Level sets are resampled (trilinearly) onto a grid of
/// spacing `voxel_size` (m), as the format has one cell per voxel. Each file is written
/// atomically. Throws ParameterError for a non-positive voxel size, FileError when a file
/// cannot be written.
void write_lsdem_morphologies(const AvatarSet& avatars, const std::filesystem::path& directory,
                              double voxel_size, Progress progress = {});

/// Reads morph_1.dat, morph_2.dat, … (consecutive from 1) from `directory`, with
/// positions.dat, rotations.dat and grain_ids.dat when present (else centres at the
/// origin, identity rotations, ids 1, 2, …). `voxel_size` (m) converts the files' voxel
/// units to metres. Throws FileError naming the file and line for anything malformed
/// (counts that disagree, non-numbers, NaN, non-positive mass or dimensions).
[[nodiscard]] AvatarSet read_lsdem_morphologies(const std::filesystem::path& directory,
                                                double voxel_size, Progress progress = {});

/// A project of imported avatars: one grain row per avatar with what the avatar tells (id,
/// volume = mass / density (default density), centre of mass, principal inertia and
/// orientation, bounding radius as the radius, equivalent radius), nothing removed.
[[nodiscard]] Project project_from_avatars(AvatarSet avatars);

}  // namespace burrow::io
