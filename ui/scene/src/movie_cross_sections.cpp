// Movie S1: a tunnel's cross sections, from its end nearest the container top to the
// other, one panel (scene::CrossSectionPanel) per scan, with the position along the tunnel
// and the digging angle in the title band.

#include <vtkRenderer.h>
#include <vtkTextActor.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "burrow/scene/cross_section_panel.h"
#include "movie_scene.h"

namespace burrow::scene::detail {

namespace {

class CrossSectionScene final : public MovieScene {
 public:
  CrossSectionScene(const MovieContext& c, const Tunnel& tunnel, SectionPath path,
                    std::size_t frames)
      : path_(std::move(path)), frames_(frames) {
    const double force_scale = section_force_scale(c.project);
    const std::vector<int> scans = scans_in_range(c.project, c.options);
    const double band = 0.08;  // top strip for the title
    const double aspect = double(c.options.width) / (c.options.height * (1 - band));
    const auto n = static_cast<int>(scans.size());
    const int columns = std::max(1, static_cast<int>(std::ceil(std::sqrt(n * aspect))));
    const int rows = (n + columns - 1) / columns;
    // Behind the grid, so cells a partial last row leaves empty have the background too.
    c.canvas.add_viewport(0, 0, 1, 1, c.options.background);
    vtkRenderer* top = c.canvas.add_viewport(0, 1 - band, 1, 1, c.options.background);
    add_title(top, c.options, "tunnel " + std::to_string(tunnel.id) + " cross sections", 4);
    where_ = add_label(top, "", 5, font_pixels(c.options, 0.03));
    for (int k = 0; k < n; ++k) {
      const int col = k % columns, row = k / columns;
      const double x0 = double(col) / columns, x1 = double(col + 1) / columns;
      const double y1 = (1 - band) * (1 - double(row) / rows);
      const double y0 = (1 - band) * (1 - double(row + 1) / rows);
      vtkRenderer* renderer = c.canvas.add_viewport(x0, y0, x1, y1, c.options.background);
      panels_.push_back(std::make_unique<CrossSectionPanel>(
          c.project, c.meshes, renderer, scans[k], path_, c.options.colour_map, force_scale,
          font_pixels(c.options, 0.022 * std::min(1.0, 2.0 / rows))));
    }
  }

  void draw(std::size_t frame) override {
    const std::size_t i =
        std::min(path_.samples.size() - 1, frame * path_.samples.size() / frames_);
    const TunnelSample& s = path_.samples[i];
    std::array<char, 96> text{};
    std::snprintf(text.data(), text.size(), "%.1f mm from the top end · digging %.0f°",
                  std::abs(s.arc_length - path_.samples.front().arc_length) * 1e3,
                  s.digging_angle * 180 / std::numbers::pi);
    where_->SetInput(text.data());
    for (auto& panel : panels_) {
      panel->draw(s, path_.up[i]);
    }
  }

 private:
  SectionPath path_;
  std::size_t frames_;
  std::vector<std::unique_ptr<CrossSectionPanel>> panels_;
  vtkTextActor* where_{};
};

}  // namespace

MovieRecipe cross_sections_recipe(const Project& project, const RenderOptions& options) {
  (void)scans_in_range(project, options);
  const Tunnel& t = chosen_tunnel(project, options, "cross-sections");
  SectionPath path = section_path(t);
  const std::size_t frames = options.duration_s > 0 ? frames_for(options, 0) : path.samples.size();
  return {frames, [&t, path = std::move(path), frames](const MovieContext& c) {
            return std::make_unique<CrossSectionScene>(c, t, path, frames);
          }};
}

}  // namespace burrow::scene::detail
