#pragma once
// Surface meshes of every grain, made once in each grain's own (principal) frame and then
// placed at any poses, for any subset, with any per-grain value: what each frame of a
// movie draws, without re-contouring level sets per frame.

#include <vtkSmartPointer.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "burrow/model/project.h"
#include "burrow/progress.h"

class vtkPolyData;

namespace burrow::scene {

/// Where each grain (GrainTable row) is and whether it is there.
struct GrainPoses {
  std::vector<Vec3> position;         ///< m, centre of the grain's mesh frame
  std::vector<Quat> orientation;      ///< mesh frame → world
  std::vector<std::uint8_t> present;  ///< 0: absent (removed, or not in a simulation frame)
};

class GrainMeshes {
 public:
  /// The zero level set of each grain's avatar (matched by grain id), or, for a grain
  /// without one, a sphere of its equivalent radius. The level set is sampled at a stride
  /// that leaves about `cells_per_radius` (≥ 2) cells across a grain's radius, which bounds
  /// the triangles per grain (≈ 25·cells²) whatever the avatars' resolution: a software
  /// renderer (llvmpipe) draws about 13 frames/s of 300 grains at 4 cells, 4 at 8. Reports
  /// progress; cancellable.
  explicit GrainMeshes(const Project& project, int cells_per_radius = 4, Progress progress = {});

  [[nodiscard]] std::size_t grain_count() const { return point_offset_.size() - 1; }
  [[nodiscard]] std::size_t triangle_count() const { return triangles_.size() / 3; }

  /// The reference scan: every grain present, at its avatar's pose (or centroid).
  [[nodiscard]] const GrainPoses& reference() const { return reference_; }
  /// The grains present in simulation frame `frame`, at their simulated poses.
  [[nodiscard]] GrainPoses simulated(const SimulationFrame& frame) const;

  /// One mesh of the grains with `poses.present[row]` and `select[row]` (an empty
  /// `select` takes all), placed at their poses, with a cell array "value" holding
  /// `value[row]` (an empty `value` gives 0), a cell array "grain_row" (for picking) and point
  /// normals.
  [[nodiscard]] vtkSmartPointer<vtkPolyData> assemble(const GrainPoses& poses,
                                                      std::span<const std::uint8_t> select,
                                                      std::span<const float> value) const;

 private:
  std::vector<float> points_;             ///< xyz per vertex, mesh frame, concatenated per grain
  std::vector<float> normals_;            ///< likewise
  std::vector<std::uint32_t> triangles_;  ///< local vertex indices, 3 per triangle
  std::vector<std::uint64_t> point_offset_{0};  ///< per grain, into vertices
  std::vector<std::uint64_t> triangle_offset_{0};
  GrainPoses reference_;
};

}  // namespace burrow::scene
