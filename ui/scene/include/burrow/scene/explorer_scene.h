#pragma once
// The interactive 3D scene of a project, as the desktop app's main view draws it: the
// grains at one moment of the experiment coloured by a chosen property, the grains removed
// by then hidden, ghosted or highlighted, the container, each tunnel's spline as a tube
// with its knots as handles, and the force chains of the simulated frame. No Qt: the app
// drives it, and tests and the CLI can render it off screen.

#include <vtkSmartPointer.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "burrow/model/project.h"
#include "burrow/scene/grain_meshes.h"

class vtkActor;
class vtkLookupTable;
class vtkRenderer;
class vtkScalarBarActor;
class vtkTextActor;

namespace burrow::scene {

/// What the grains' colour shows.
enum class GrainColouring : std::uint8_t {
  grain,          ///< sand tones, neighbours different
  removal_frame,  ///< the scan the ants removed the grain in (grey: never)
  volume,         ///< mm³
  contact_force,  ///< N, Σ|F| over the grain's contacts in the simulated frame
  coordination,   ///< contacts per grain (simulated frame, else the reference scan's)
  porosity,       ///< the grey-level porosity of the window around the grain's centroid
};
[[nodiscard]] std::string_view colouring_name(GrainColouring colouring);
/// Parses colouring_name's words; throws ParameterError naming the choices.
[[nodiscard]] GrainColouring parse_colouring(std::string_view name);

/// How grains removed by the scan shown are drawn.
enum class RemovedGrains : std::uint8_t { hide, ghost, highlight };

/// The moments a project can show: 0 (the reference scan) and each excavation frame.
[[nodiscard]] std::vector<int> time_line(const Project& project);

/// Per GrainTable row, the value `colouring` gives at `scan` (NaN where it has none: a
/// grain never removed, or a force where the scan was not simulated).
[[nodiscard]] std::vector<float> grain_values(const Project& project, GrainColouring colouring,
                                              int scan);
/// The same with the forces and contacts of `frame` (null: none) instead of the stored
/// simulation frame of `scan`.
[[nodiscard]] std::vector<float> grain_values(const Project& project, GrainColouring colouring,
                                              int scan, const SimulationFrame* frame);

struct ExplorerSettings {
  int scan = 0;  ///< an entry of time_line
  GrainColouring colouring = GrainColouring::grain;
  RemovedGrains removed = RemovedGrains::ghost;
  bool simulated_poses = true;  ///< at a simulated scan, grains where the simulation put them
  bool show_grains = true;
  double grain_opacity = 1.0;  ///< < 1 lets tunnels and force chains show through
  /// While the grains are opaque, leave out those buried under others
  /// (analysis::exposed_grains): the same picture, far fewer triangles.
  bool cull_hidden = true;
  bool show_container = true;
  bool show_tunnels = true;
  bool show_force_chains = false;
  /// Chains weaker than this fraction of the frame's 99th-percentile force are not drawn.
  double force_threshold = 0.2;
  /// Only contacts within this distance of a tunnel's centreline (0: everywhere).
  double force_region_mm = 0;
  /// Only contacts whose point lies between these heights (mm, the scan's frame); a range
  /// that is empty or not finite means no limit.
  double force_slab_min_mm = 0, force_slab_max_mm = 0;
  std::string colour_map = "viridis";
  int selected_tunnel = -1;  ///< tunnel id drawn highlighted, with its knots as handles
};

/// A tunnel's knot under the cursor.
struct KnotHandle {
  std::size_t tunnel = 0;  ///< index into Project::tunnels
  std::size_t knot = 0;
};

class ExplorerScene {
 public:
  explicit ExplorerScene(vtkRenderer* renderer);
  ~ExplorerScene();
  ExplorerScene(const ExplorerScene&) = delete;
  ExplorerScene& operator=(const ExplorerScene&) = delete;

  /// Shows `project` with its grains meshed as `meshes` (made from the same project; null
  /// when it has no grains). Keeps the camera unless `reset_camera`.
  void show(std::shared_ptr<const Project> project, std::shared_ptr<const GrainMeshes> meshes,
            bool reset_camera = true);
  /// Redraws everything with `settings`.
  void update(const ExplorerSettings& settings);
  /// Redraws the tunnels only (cheap: while a knot is dragged).
  void update_tunnels();
  /// While the camera moves: when the grains' mesh has more than `lod_triangles`
  /// triangles, each drawn grain is shown as a 20-triangle icosahedron of its equivalent
  /// radius in its colour instead (the level of detail that keeps 60,000 grains moving);
  /// the full meshes come back when the move ends.
  void set_interacting(bool interacting);
  [[nodiscard]] bool showing_coarse() const;
  static constexpr std::size_t lod_triangles = 600'000;
  /// Draws a running simulation's snapshot (poses, forces, chains) instead of the stored
  /// frame of the scan shown; null returns to the stored frames. The label says so.
  void set_live_frame(std::shared_ptr<const SimulationFrame> frame);
  [[nodiscard]] bool live() const { return live_ != nullptr; }
  void clear();

  [[nodiscard]] const ExplorerSettings& settings() const { return settings_; }
  [[nodiscard]] const Project* project() const { return project_.get(); }
  [[nodiscard]] const std::shared_ptr<const GrainMeshes>& meshes() const { return meshes_; }

  /// Outlines grain `row` (the one picked) in red wherever it is drawn now; nullopt clears.
  void set_picked(std::optional<std::size_t> row);
  [[nodiscard]] std::optional<std::size_t> picked() const { return picked_row_; }

  /// GrainTable row of the grain drawn at display pixel (x, y) (VTK's, y up), if any.
  [[nodiscard]] std::optional<std::size_t> grain_at(int x, int y) const;
  /// The knot handle of the selected tunnel (or any tunnel when none is selected) nearest
  /// display pixel (x, y) within `tolerance_px`.
  [[nodiscard]] std::optional<KnotHandle> knot_at(int x, int y, double tolerance_px = 10) const;
  /// The world point under display pixel (x, y) at the depth of `anchor` (on the plane
  /// through it parallel to the screen): where a dragged knot goes.
  [[nodiscard]] Vec3 point_at_depth_of(const Vec3& anchor, int x, int y) const;
  /// The point on a tunnel's centreline nearest display pixel (x, y) within `tolerance_px`:
  /// the tunnel's index and the point (m).
  [[nodiscard]] std::optional<std::pair<std::size_t, Vec3>> tunnel_point_at(
      int x, int y, double tolerance_px = 10) const;

  // What is drawn now (for tests, status text and measurements).
  [[nodiscard]] std::size_t drawn_grains() const { return drawn_grains_; }
  [[nodiscard]] std::size_t ghosted_grains() const { return ghosted_grains_; }
  /// Grains present but left out as buried (cull_hidden).
  [[nodiscard]] std::size_t culled_grains() const { return culled_grains_; }
  [[nodiscard]] std::size_t drawn_force_chains() const { return drawn_chains_; }
  [[nodiscard]] std::size_t drawn_triangles() const { return drawn_triangles_; }
  /// The colour range of the grains now (both 0 for the sand tones).
  [[nodiscard]] std::pair<double, double> value_range() const { return value_range_; }

  [[nodiscard]] vtkActor* grains_actor() const;
  [[nodiscard]] vtkActor* container_actor() const;

 private:
  void draw_grains();
  void draw_force_chains();

  vtkRenderer* renderer_;
  std::shared_ptr<const Project> project_;
  std::shared_ptr<const GrainMeshes> meshes_;
  ExplorerSettings settings_;
  std::shared_ptr<const SimulationFrame> live_;
  bool interacting_ = false;
  std::optional<std::size_t> picked_row_;
  GrainPoses poses_;  ///< where the grains are drawn now (for the picked outline)
  vtkSmartPointer<vtkActor> grains_, coarse_, picked_, ghosts_, container_, tubes_, knots_,
      control_polygons_, chains_;
  vtkSmartPointer<vtkScalarBarActor> bar_;
  vtkSmartPointer<vtkTextActor> label_;
  double grain_radius_ = 0;
  std::size_t drawn_grains_ = 0, ghosted_grains_ = 0, culled_grains_ = 0, drawn_chains_ = 0,
              drawn_triangles_ = 0;
  std::pair<double, double> value_range_{0, 0};
};

}  // namespace burrow::scene
