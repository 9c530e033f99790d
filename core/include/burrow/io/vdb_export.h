#pragma once
// Avatars as OpenVDB level sets (.vdb), which Blender, Houdini and OpenVDB's own tools open.

#include <filesystem>

#include "burrow/model/avatar.h"
#include "burrow/progress.h"

namespace burrow::io {

/// Writes one FloatGrid per avatar, named "grain_<id>", of class level set, holding its
/// signed distance (m) in a narrow band of ±3 cells (sign-flood-filled beyond) and a
/// linear transform that places the grid in the world: index (i, j, k) ↦ R (origin +
/// spacing·(i, j, k)) + centre of mass. Atomic. Throws FileError naming the path.
void write_vdb(const AvatarSet& avatars, const std::filesystem::path& path, Progress progress = {});

}  // namespace burrow::io
