#pragma once
// Triangle meshes of avatar surfaces, for export (.stl, .vtp) and for checks.

#include <array>
#include <cstdint>
#include <vector>

#include "burrow/avatar/level_set.h"
#include "burrow/model/avatar.h"

namespace burrow::avatar {

/// An indexed triangle mesh; triangles are counter-clockwise seen from outside (their
/// normals point to φ > 0). `triangle_grain` holds the grain id of every triangle.
struct TriangleMesh {
  std::vector<std::array<float, 3>> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<std::uint32_t> triangle_grain;
};

/// The zero level set of `grid` by marching tetrahedra (six per cell, split along the
/// cell's main diagonal, so that no case table is needed and the result is watertight:
/// vertices on shared grid edges are shared). Vertices are in the grid's frame. With
/// `stride` s > 1 only every s-th sample along each axis is used: s² times fewer
/// triangles (a 10-cells-per-radius avatar gives about 10⁴ triangles at s = 1).
void extract_surface(const LevelSetRef& grid, std::uint32_t grain_id, TriangleMesh& mesh,
                     int stride = 1);

/// The surfaces of every avatar, placed in the world by its centre of mass and orientation.
[[nodiscard]] TriangleMesh avatar_surfaces(const AvatarSet& avatars, int stride = 1);

/// The volume enclosed by a closed mesh (divergence theorem) and its area, for checks.
[[nodiscard]] double enclosed_volume(const TriangleMesh& mesh);
[[nodiscard]] double surface_area(const TriangleMesh& mesh);

}  // namespace burrow::avatar
