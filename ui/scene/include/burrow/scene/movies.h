#pragma once
// The movies of an experiment (the paper's supplementary movies S1–S4 and two overviews),
// rendered frame by frame off screen at any size, and stills of any of their frames.
// No Qt: `burrow-cli render` and the app's export dialog call the same functions.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "burrow/model/project.h"
#include "burrow/progress.h"
#include "burrow/scene/grain_meshes.h"
#include "burrow/scene/offscreen_canvas.h"

namespace burrow::scene {

enum class MovieKind : std::uint8_t {
  cross_sections,  ///< S1: a tunnel's cross sections along it, one panel per scan
  surface,         ///< S2: tunnel-surface grains, to-be-removed ones and contact forces
  flythrough,      ///< S3: an ant's view along a tunnel
  repose,          ///< S4: the rotating section through a pile, hull and flank lines
  orbit,           ///< a turntable of the sample
  timeline,        ///< the excavation in time: removed grains as they go, tunnels growing
};

[[nodiscard]] std::string_view movie_kind_name(MovieKind kind);
/// "cross-sections", "surface", "flythrough", "repose", "orbit" or "timeline"; throws
/// ParameterError naming them for anything else.
[[nodiscard]] MovieKind parse_movie_kind(std::string_view name);
/// Every kind, in the order above.
[[nodiscard]] std::span<const MovieKind> movie_kinds();

struct RenderOptions {
  int width = 1280, height = 720;  ///< pixels, even
  double fps = 24;                 ///< frames per second of the movie
  /// Seconds; 0 gives each kind's natural length (orbit 8 s, timeline and surface 1 s per
  /// scan, cross-sections one frame per spline point, flythrough from --speed, repose 6 s).
  double duration_s = 0;
  /// Scans shown: frame indices first..last of the excavation (−1: from the reference scan
  /// / to the last scan). The orbit and the flythrough show the state at `last_frame`.
  int first_frame = -1, last_frame = -1;
  std::string colour_map = "viridis";   ///< for forces and removal times
  Colour background{0.07, 0.08, 0.10};  ///< RGB in [0, 1]
  std::string title;                    ///< empty: the kind's own title
  bool time_label = true;               ///< scan number and minutes
  int tunnel_id = -1;                   ///< −1: the longest tunnel
  double speed_mm_s = 4;                ///< flythrough camera speed along the spline
  double look_ahead_mm = 0;             ///< flythrough: look at the point this far ahead
  /// Mesh detail: level-set cells across a grain radius (GrainMeshes); more is smoother
  /// and slower to draw.
  int mesh_cells_per_radius = 4;
};

struct MovieReport {
  std::size_t frames = 0;
  double seconds = 0;            ///< wall time of rendering and writing
  double frames_per_second = 0;  ///< frames / seconds
};

/// Receives each frame: width·height·3 bytes, RGB, rows from top to bottom.
using FrameSink = std::function<void(std::span<const std::uint8_t>)>;

/// Renders movie `kind` of `project` into `sink`. Needs an X display (VirtualDisplay).
/// Throws ParameterError for options out of range or data the kind needs and the project
/// lacks (no tunnels, no simulation, no pile), naming the stage to run; Cancelled.
MovieReport render_movie(const Project& project, MovieKind kind, const RenderOptions& options,
                         const FrameSink& sink, Progress progress = {});

/// The movie's frame at `at` ∈ [0, 1] of its length, as RGB rows top to bottom.
[[nodiscard]] std::vector<std::uint8_t> render_still(const Project& project, MovieKind kind,
                                                     const RenderOptions& options, double at,
                                                     Progress progress = {});

/// The same with grain meshes made beforehand (GrainMeshes of `project` at the options'
/// detail), so that several movies and stills of one project mesh its grains once.
MovieReport render_movie(const Project& project, const GrainMeshes& meshes, MovieKind kind,
                         const RenderOptions& options, const FrameSink& sink,
                         Progress progress = {});
[[nodiscard]] std::vector<std::uint8_t> render_still(const Project& project,
                                                     const GrainMeshes& meshes, MovieKind kind,
                                                     const RenderOptions& options, double at);

/// Throws the ParameterError render_movie would for options out of range (before any
/// project is loaded).
void check_render_options(const RenderOptions& options);

/// Frames the movie will have (without rendering); throws like render_movie.
[[nodiscard]] std::size_t movie_frame_count(const Project& project, MovieKind kind,
                                            const RenderOptions& options);

}  // namespace burrow::scene
