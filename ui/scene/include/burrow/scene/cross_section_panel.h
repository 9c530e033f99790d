#pragma once
// One scan's cross section of a tunnel, drawn into a renderer: the sand of a
// one-grain-thick slab behind the section plane (grains cut open by it), the grains removed
// before the next scan in the paper's yellow, the removed-grain centroids near the plane
// with their convex hull and the tunnel radius as a circle, and the contact branch vectors
// near the plane with width and colour by force. Movie S1 is a grid of these; the app's
// Cross Section view is one, at a point chosen along the tunnel.

#include <vtkSmartPointer.h>

#include <cstddef>
#include <string>
#include <vector>

#include "burrow/model/project.h"
#include "burrow/scene/grain_meshes.h"
#include "burrow/tunnel/cross_section.h"
#include "burrow/tunnel/dug_space.h"

class vtkActor;
class vtkLookupTable;
class vtkPlane;
class vtkRenderer;
class vtkTextActor;

namespace burrow::scene {

/// A tunnel's samples ordered from the end nearest the container top, tangents pointing
/// along, with an in-plane up vector per sample (parallel transport from +z, so sections
/// do not spin).
struct SectionPath {
  std::vector<TunnelSample> samples;
  std::vector<Vec3> up;
};
[[nodiscard]] SectionPath section_path(const Tunnel& tunnel);

/// The force that sets the branch vectors' width: the 99th percentile of contact force
/// magnitudes over every simulation frame (1 N without any), one scale for all panels.
[[nodiscard]] double section_force_scale(const Project& project);

class CrossSectionPanel {
 public:
  /// `project` and `meshes` must outlive the panel. `path` sizes the view (its widest
  /// section); `label_font_px` is the scan label's size (0: no label).
  CrossSectionPanel(const Project& project, const GrainMeshes& meshes, vtkRenderer* renderer,
                    int scan, const SectionPath& path, const std::string& colour_map,
                    double force_scale, int label_font_px);
  ~CrossSectionPanel();
  CrossSectionPanel(const CrossSectionPanel&) = delete;
  CrossSectionPanel& operator=(const CrossSectionPanel&) = delete;

  /// Shows the section at sample `s` with in-plane up vector `up` (sets the camera).
  void draw(const TunnelSample& s, const Vec3& up);

  /// The section last drawn: removed centroids within the half-width, hull, radius.
  [[nodiscard]] const tunnel::CrossSection& section() const { return section_; }
  /// The wall radius of the section last drawn (m): its removed grains against the grains
  /// still standing at the panel's scan, about the sample point (tunnel::wall_radius); 0
  /// without standing grains near.
  [[nodiscard]] double wall_radius() const { return wall_radius_; }
  [[nodiscard]] std::size_t centroid_count() const { return centroids_drawn_; }
  [[nodiscard]] std::size_t force_count() const { return forces_drawn_; }
  [[nodiscard]] std::size_t next_removed_count() const { return next_removed_drawn_; }
  [[nodiscard]] int scan() const { return scan_; }

 private:
  void draw_forces(const TunnelSample& s, const Vec3& right, const Vec3& up, const Vec3& origin);
  [[nodiscard]] double tube_radius(double force) const;

  const Project& project_;
  const GrainMeshes& meshes_;
  vtkRenderer* renderer_;
  int scan_ = 0, next_ = -1;
  const SimulationFrame* simulation_ = nullptr;
  std::vector<std::uint8_t> present_;
  tunnel::DugSpace dug_space_;  ///< a section sees its removed grains through it, as in core
  double grain_radius_ = 0, max_radius_ = 0, view_half_height_ = 0, slab_ = 0, half_width_ = 0;
  double force_scale_ = 1;
  vtkSmartPointer<vtkLookupTable> palette_, force_colours_;
  vtkSmartPointer<vtkActor> grains_, outline_, wall_, centroids_, forces_;
  vtkSmartPointer<vtkPlane> front_, back_;
  vtkTextActor* label_ = nullptr;  ///< held by the renderer
  tunnel::CrossSection section_{};
  double wall_radius_ = 0;
  std::size_t centroids_drawn_ = 0, forces_drawn_ = 0, next_removed_drawn_ = 0;
};

}  // namespace burrow::scene
