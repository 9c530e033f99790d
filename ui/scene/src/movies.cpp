#include "burrow/scene/movies.h"

#include <array>
#include <chrono>
#include <cmath>
#include <string>

#include "burrow/error.h"
#include "movie_scene.h"

namespace burrow::scene {

namespace {

constexpr std::array<MovieKind, 6> all_kinds{MovieKind::cross_sections, MovieKind::surface,
                                             MovieKind::flythrough,     MovieKind::repose,
                                             MovieKind::orbit,          MovieKind::timeline};
constexpr std::array<std::string_view, 6> kind_names{"cross-sections", "surface", "flythrough",
                                                     "repose",         "orbit",   "timeline"};

}  // namespace

void check_render_options(const RenderOptions& o) {
  const bool ok = o.width >= 16 && o.height >= 16 && o.width <= 8192 && o.height <= 8192 &&
                  o.width % 2 == 0 && o.height % 2 == 0 && o.fps > 0 && o.fps <= 240 &&
                  std::isfinite(o.duration_s) && o.duration_s >= 0 && o.duration_s <= 3600 &&
                  std::isfinite(o.speed_mm_s) && o.speed_mm_s > 0 &&
                  std::isfinite(o.look_ahead_mm) && o.look_ahead_mm >= 0 &&
                  o.mesh_cells_per_radius >= 2 && o.mesh_cells_per_radius <= 64;
  if (!ok) {
    throw ParameterError(
        "render options: size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
        ", fps " + std::to_string(o.fps) + ", duration " + std::to_string(o.duration_s) +
        " s, speed " + std::to_string(o.speed_mm_s) + " mm/s, look-ahead " +
        std::to_string(o.look_ahead_mm) + " mm, mesh detail " +
        std::to_string(o.mesh_cells_per_radius) +
        "; expected an even size 16–8192, 0 < fps ≤ 240, 0 ≤ duration ≤ 3600 s, speed > 0, "
        "look-ahead ≥ 0 and detail 2–64 cells per grain radius");
  }
  for (const double c : o.background) {
    if (!(c >= 0 && c <= 1)) {
      throw ParameterError("background colour component " + std::to_string(c) + "; expected 0–1");
    }
  }
}

namespace {

detail::MovieRecipe recipe_for(const Project& project, MovieKind kind,
                               const RenderOptions& options) {
  check_render_options(options);
  if (project.grains.size() == 0) {
    throw ParameterError("project '" + project.name +
                         "' has no grains to render; run "
                         "burrow-cli segment first");
  }
  switch (kind) {
    case MovieKind::cross_sections:
      return detail::cross_sections_recipe(project, options);
    case MovieKind::surface:
      return detail::surface_recipe(project, options);
    case MovieKind::flythrough:
      return detail::flythrough_recipe(project, options);
    case MovieKind::repose:
      return detail::repose_recipe(project, options);
    case MovieKind::orbit:
      return detail::orbit_recipe(project, options);
    case MovieKind::timeline:
      return detail::timeline_recipe(project, options);
  }
  return {};
}

}  // namespace

std::string_view movie_kind_name(MovieKind kind) {
  return kind_names[static_cast<std::size_t>(kind)];
}

MovieKind parse_movie_kind(std::string_view name) {
  for (std::size_t k = 0; k < kind_names.size(); ++k) {
    if (name == kind_names[k]) {
      return all_kinds[k];
    }
  }
  throw ParameterError("movie kind '" + std::string(name) +
                       "' is unknown; expected cross-sections, surface, flythrough, repose, "
                       "orbit or timeline");
}

std::span<const MovieKind> movie_kinds() {
  return all_kinds;
}

std::size_t movie_frame_count(const Project& project, MovieKind kind,
                              const RenderOptions& options) {
  return recipe_for(project, kind, options).frames;
}

MovieReport render_movie(const Project& project, MovieKind kind, const RenderOptions& options,
                         const FrameSink& sink, Progress progress) {
  (void)recipe_for(project, kind, options);  // refuse before meshing
  const GrainMeshes meshes(project, options.mesh_cells_per_radius, progress.sub_range(0, 0.1));
  return render_movie(project, meshes, kind, options, sink, progress.sub_range(0.1, 1));
}

MovieReport render_movie(const Project& project, const GrainMeshes& meshes, MovieKind kind,
                         const RenderOptions& options, const FrameSink& sink, Progress progress) {
  const auto start = std::chrono::steady_clock::now();
  const detail::MovieRecipe recipe = recipe_for(project, kind, options);
  OffscreenCanvas canvas(options.width, options.height);
  const auto scene = recipe.build({project, options, meshes, canvas});
  progress.begin_step("rendering " + std::string(movie_kind_name(kind)));
  for (std::size_t i = 0; i < recipe.frames; ++i) {
    progress.check_cancelled();
    scene->draw(i);
    sink(canvas.render());
    progress.update(double(i + 1) / double(recipe.frames),
                    "frame " + std::to_string(i + 1) + "/" + std::to_string(recipe.frames));
  }
  MovieReport report;
  report.frames = recipe.frames;
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report.frames_per_second = report.seconds > 0 ? double(report.frames) / report.seconds : 0;
  return report;
}

std::vector<std::uint8_t> render_still(const Project& project, MovieKind kind,
                                       const RenderOptions& options, double at, Progress progress) {
  if (!(at >= 0 && at <= 1)) {
    throw ParameterError("still at " + std::to_string(at) +
                         "; expected a fraction of the movie in [0, 1]");
  }
  (void)recipe_for(project, kind, options);
  const GrainMeshes meshes(project, options.mesh_cells_per_radius, progress.sub_range(0, 0.8));
  auto rgb = render_still(project, meshes, kind, options, at);
  progress.update(1.0);
  return rgb;
}

std::vector<std::uint8_t> render_still(const Project& project, const GrainMeshes& meshes,
                                       MovieKind kind, const RenderOptions& options, double at) {
  if (!(at >= 0 && at <= 1)) {
    throw ParameterError("still at " + std::to_string(at) +
                         "; expected a fraction of the movie in [0, 1]");
  }
  const detail::MovieRecipe recipe = recipe_for(project, kind, options);
  OffscreenCanvas canvas(options.width, options.height);
  const auto scene = recipe.build({project, options, meshes, canvas});
  const auto frame =
      std::min(recipe.frames - 1, static_cast<std::size_t>(std::floor(at * double(recipe.frames))));
  scene->draw(frame);
  return canvas.render();
}

}  // namespace burrow::scene
