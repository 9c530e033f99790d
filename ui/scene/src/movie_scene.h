#pragma once
// What every movie kind shares: a recipe (frame count, then a scene that draws frame i on
// the canvas) and helpers for scans, tunnels, labels and actors. Private to burrow_scene.

#include <vtkSmartPointer.h>

#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "burrow/scene/grain_meshes.h"
#include "burrow/scene/movies.h"
#include "burrow/scene/offscreen_canvas.h"

class vtkActor;
class vtkCamera;
class vtkLookupTable;
class vtkPolyData;
class vtkRenderer;
class vtkTextActor;

namespace burrow::scene::detail {

struct MovieContext {
  const Project& project;
  const RenderOptions& options;
  const GrainMeshes& meshes;
  OffscreenCanvas& canvas;
};

class MovieScene {
 public:
  virtual ~MovieScene() = default;
  /// Sets the canvas up for frame `frame` (0 ≤ frame < the recipe's frames).
  virtual void draw(std::size_t frame) = 0;
};

struct MovieRecipe {
  std::size_t frames = 0;
  std::function<std::unique_ptr<MovieScene>(const MovieContext&)> build;
};

// One recipe per kind (each in its own file). They check the data they need and throw
// ParameterError naming the stage that makes it.
MovieRecipe orbit_recipe(const Project& project, const RenderOptions& options);
MovieRecipe timeline_recipe(const Project& project, const RenderOptions& options);
MovieRecipe flythrough_recipe(const Project& project, const RenderOptions& options);
MovieRecipe cross_sections_recipe(const Project& project, const RenderOptions& options);
MovieRecipe surface_recipe(const Project& project, const RenderOptions& options);
MovieRecipe repose_recipe(const Project& project, const RenderOptions& options);

/// Frames for `natural_s` seconds unless options.duration_s says otherwise (at least 1).
[[nodiscard]] std::size_t frames_for(const RenderOptions& options, double natural_s);

/// The scans in options' range: 0 (the reference) and the excavation's frame indices.
[[nodiscard]] std::vector<int> scans_in_range(const Project& project, const RenderOptions& options);
/// "reference scan" or "scan 3 · 45 min".
[[nodiscard]] std::string scan_label(const Project& project, int scan);
/// Per GrainTable row: 1 when the grain is still there at `scan`.
[[nodiscard]] std::vector<std::uint8_t> present_at(const Project& project, int scan);
/// The scan after `scan` in the excavation (−1 when it is the last).
[[nodiscard]] int next_scan(const Project& project, int scan);
/// The simulation frame of `scan`, or nullptr.
[[nodiscard]] const SimulationFrame* simulation_at(const Project& project, int scan);
/// options.tunnel_id's tunnel, or the longest; throws ParameterError without tunnels.
[[nodiscard]] const Tunnel& chosen_tunnel(const Project& project, const RenderOptions& options,
                                          std::string_view movie);

/// A text actor in a corner of `renderer` (0 top-left, 1 top-right, 2 bottom-left,
/// 3 bottom-right, 4 left and 5 right at mid-height, for title bands), font size in pixels.
vtkTextActor* add_label(vtkRenderer* renderer, const std::string& text, int corner,
                        int font_pixels);
/// The title (options.title or `fallback`) on `renderer`, sized to the canvas.
vtkTextActor* add_title(vtkRenderer* renderer, const RenderOptions& options,
                        const std::string& fallback, int corner = 0);
[[nodiscard]] int font_pixels(const RenderOptions& options, double fraction_of_height);

/// 12 sand tones for values row % 12 (neighbouring grains look different).
[[nodiscard]] vtkSmartPointer<vtkLookupTable> sand_palette();
/// Per row: float(row % 12), for sand_palette.
[[nodiscard]] std::vector<float> sand_values(std::size_t rows);

/// sand_palette's 12 tones as values 0–11 and `highlight` as value 12 (the paper's yellow
/// for grains removed before the next scan).
[[nodiscard]] vtkSmartPointer<vtkLookupTable> sand_palette_with(const Colour& highlight);
inline constexpr Colour removal_yellow{1.0, 0.85, 0.1};

/// An unlit actor of one colour (points and lines drawn over the scene), empty until
/// set_mesh gives it data.
vtkSmartPointer<vtkActor> plain_actor(const Colour& colour, double line_width = 1.0);

/// A vertical colour bar for `table` at `x` (normalised viewport), labelled with `format`.
void add_colour_bar(vtkRenderer* renderer, vtkLookupTable* table, const std::string& title,
                    const char* format, int labels, double x, const RenderOptions& options);

/// An actor for `mesh` coloured by its cell scalars through `table` over [low, high].
vtkSmartPointer<vtkActor> mesh_actor(vtkPolyData* mesh, vtkLookupTable* table, double low,
                                     double high);
/// Replaces the actor's mesh (keeps its colouring).
void set_mesh(vtkActor* actor, vtkPolyData* mesh);

/// Line segments a[k]–b[k] with point scalar "value" = values[k] on both ends.
[[nodiscard]] vtkSmartPointer<vtkPolyData> segments(std::span<const Vec3> a,
                                                    std::span<const Vec3> b,
                                                    std::span<const float> values);
/// The median of `values` (0 for none): the typical grain radius that sizes tubes, handles
/// and slabs.
[[nodiscard]] double median(std::vector<double> values);
/// Per GrainTable row (`rows` of them), its index into `frame`'s arrays, or −1 when the
/// grain is not in the frame.
[[nodiscard]] std::vector<std::int64_t> frame_index_of_rows(const SimulationFrame& frame,
                                                            std::size_t rows);

/// Tubes along the segments a[k]–b[k] of radius radius[k] (m), the radius also their point
/// scalar (for colouring by force); empty input gives an empty mesh.
[[nodiscard]] vtkSmartPointer<vtkPolyData> branch_tubes(std::span<const Vec3> a,
                                                        std::span<const Vec3> b,
                                                        std::span<const float> radius);
/// Puts `camera` at `start` turned by `degrees` about the vertical through its focal point.
void orbit_camera(vtkCamera* camera, const std::array<double, 3>& start, double degrees);

/// The container outline actor (or nullptr without a container).
vtkSmartPointer<vtkActor> container_actor(const Project& project);

}  // namespace burrow::scene::detail
