// render: the experiment's movies and stills, off screen, at any size (ui/scene).

#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "burrow/error.h"
#include "burrow/io/png.h"
#include "burrow/io/project_file.h"
#include "burrow/scene/colour_map.h"
#include "burrow/scene/movie_writer.h"
#include "burrow/scene/movies.h"
#include "burrow/scene/virtual_display.h"
#include "commands.h"
#include "output_guard.h"
#include "size_option.h"

namespace burrow::cli {

namespace {

scene::Colour parse_colour(const std::string& text) {
  if (text == "black")
    return {0, 0, 0};
  if (text == "white")
    return {1, 1, 1};
  if (text == "dark")
    return {0.07, 0.08, 0.10};
  unsigned r = 0, g = 0, b = 0;
  if (text.size() == 7 && text[0] == '#' &&
      std::sscanf(text.c_str() + 1, "%2x%2x%2x", &r, &g, &b) == 3) {
    return {r / 255.0, g / 255.0, b / 255.0};
  }
  double dr = 0, dg = 0, db = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf", &dr, &dg, &db) == 3) {
    return {dr, dg, db};
  }
  throw ParameterError("--background '" + text +
                       "'; expected #rrggbb, r,g,b in 0–1, black, white or dark");
}

std::pair<int, int> parse_frames(const std::string& text) {
  int a = -1, b = -1;
  if (text.empty())
    return {a, b};
  if (std::sscanf(text.c_str(), "%d:%d", &a, &b) != 2 || a < 0 || b < a) {
    throw ParameterError("--frames '" + text + "'; expected A:B with 0 ≤ A ≤ B (scan indices)");
  }
  return {a, b};
}

}  // namespace

Command add_render_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand(
      "render",
      "render a movie (cross-sections, surface, flythrough, repose, orbit, timeline) "
      "or a still, without a display");
  struct Options {
    std::string project, movie, still, out, format, size = "1280x720", frames, background = "dark";
    scene::RenderOptions render;
    double at = 0;
    bool no_time_label = false, json = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--project", o->project, "the project to render")->required();
  auto* movie = cmd->add_option("--movie", o->movie,
                                "movie kind: cross-sections, surface, flythrough, repose, orbit, "
                                "timeline");
  auto* still = cmd->add_option("--still", o->still, "a still of that view (PNG) instead");
  movie->excludes(still);
  cmd->add_option("--out", o->out,
                  "output: FILE.mp4|.webm|.gif|.ogv, a folder name for PNG frames, or FILE.png "
                  "for --still")
      ->required();
  cmd->add_option("--format", o->format, "mp4, webm, gif, ogv or png (default: from --out)");
  cmd->add_option("--size", o->size, "WxH, 720p, 1080p or 4K (even sizes)")->capture_default_str();
  cmd->add_option("--fps", o->render.fps, "frames per second")->capture_default_str();
  cmd->add_option("--duration", o->render.duration_s,
                  "seconds (default: the kind's natural length)");
  cmd->add_option("--frames", o->frames, "scans A:B to show (default: all)");
  cmd->add_option("--colour-map,--colormap", o->render.colour_map,
                  "colour map for forces and times: " + scene::colour_map_names())
      ->capture_default_str();
  cmd->add_option("--background", o->background, "#rrggbb, r,g,b, black, white or dark")
      ->capture_default_str();
  cmd->add_option("--title", o->render.title, "title text (default: the kind's)");
  cmd->add_flag("--no-time-label", o->no_time_label, "leave out the scan and time label");
  cmd->add_option("--tunnel", o->render.tunnel_id, "tunnel id (default: the longest)");
  cmd->add_option("--speed-mm-s", o->render.speed_mm_s, "flythrough speed along the spline")
      ->capture_default_str();
  cmd->add_option("--look-ahead-mm", o->render.look_ahead_mm,
                  "flythrough: look at the point this far ahead (0: along the tangent)")
      ->capture_default_str();
  cmd->add_option("--detail", o->render.mesh_cells_per_radius,
                  "mesh detail: level-set cells across a grain radius (2–64)")
      ->capture_default_str();
  cmd->add_option("--at", o->at, "--still: where in the movie, 0–1")->capture_default_str();
  cmd->add_flag("--json", o->json, "print what was rendered as JSON");
  return {cmd, [o, &global] {
            if (o->movie.empty() == o->still.empty()) {
              throw ParameterError("render: give --movie KIND or --still VIEW");
            }
            const bool is_still = !o->still.empty();
            const scene::MovieKind kind = scene::parse_movie_kind(is_still ? o->still : o->movie);
            std::tie(o->render.width, o->render.height) = parse_size(o->size);
            std::tie(o->render.first_frame, o->render.last_frame) = parse_frames(o->frames);
            o->render.background = parse_colour(o->background);
            o->render.time_label = !o->no_time_label;
            (void)scene::make_colour_map(o->render.colour_map, 0, 1);  // refuse an unknown name now
            const std::filesystem::path out(o->out);
            const scene::MovieFormat format =
                is_still ? scene::MovieFormat::png
                         : (o->format.empty() ? scene::movie_format_for_path(out)
                                              : scene::parse_movie_format(o->format));
            if (is_still && out.extension() != ".png") {
              throw ParameterError("render --still writes a PNG; expected --out FILE.png, not '" +
                                   o->out + "'");
            }

            // Everything that can be refused without the project is refused first.
            scene::check_render_options(o->render);
            if (!is_still) {
              scene::check_movie_encoder(format);
            }
            TerminalProgress sink(global.verbosity(), CancelToken{});
            Progress progress = sink.progress();
            refuse_overwriting("render", {{"--project", o->project}}, {{"--out", o->out}});
            const Project project = io::load_project(o->project, progress.sub_range(0, 0.05));
            refuse_overwriting("render", scans_of(project), {{"--out", o->out}});
            // Checks the options and the data before a display or an encoder is started.
            (void)scene::movie_frame_count(project, kind, o->render);
            const auto display = scene::VirtualDisplay::ensure(o->render.width, o->render.height);
            nlohmann::json j{{"kind", std::string(scene::movie_kind_name(kind))},
                             {"out", o->out},
                             {"width", o->render.width},
                             {"height", o->render.height},
                             {"display", display ? display->name() : std::string("existing")}};
            if (is_still) {
              const auto rgb =
                  scene::render_still(project, kind, o->render, o->at, progress.sub_range(0.05, 1));
              io::write_png(out, o->render.width, o->render.height, 3, rgb);
              sink.finish();
              j["at"] = o->at;
            } else {
              scene::MovieWriter writer(out, format, o->render.width, o->render.height,
                                        o->render.fps);
              const scene::MovieReport report = scene::render_movie(
                  project, kind, o->render,
                  [&writer](std::span<const std::uint8_t> rgb) { writer.add_frame(rgb); },
                  progress.sub_range(0.05, 1));
              writer.finish();
              sink.finish();
              j["format"] = std::string(scene::movie_format_name(format));
              j["frames"] = report.frames;
              j["fps"] = o->render.fps;
              j["seconds"] = report.seconds;
              j["frames_per_second"] = report.frames_per_second;
            }
            if (o->json) {
              std::cout << j.dump(1) << "\n";
            } else if (global.verbosity() != Verbosity::quiet) {
              std::cout << "wrote " << o->out;
              if (!is_still) {
                std::cout << " (" << j["frames"].get<std::size_t>() << " frames, "
                          << j["frames_per_second"].get<double>() << " frames/s rendered)";
              }
              std::cout << "\n";
            }
            return 0;
          }};
}

}  // namespace burrow::cli
