#pragma once
// Writing triangle meshes: binary STL and VTK XML PolyData (.vtp), both atomically.

#include <filesystem>

#include "burrow/avatar/surface_mesh.h"

namespace burrow::io {

/// Binary STL in millimetres (what slicers and CAD tools assume), one solid for all
/// triangles. Throws FileError naming the path when it cannot be written.
void write_stl(const avatar::TriangleMesh& mesh, const std::filesystem::path& path);

/// VTK XML PolyData in metres, binary appended data (ParaView, VTK), with the cell array
/// `grain_id`. Throws FileError naming the path when it cannot be written.
void write_vtp(const avatar::TriangleMesh& mesh, const std::filesystem::path& path);

}  // namespace burrow::io
