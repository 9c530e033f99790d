#include "demo_report.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "burrow/io/atomic_file.h"
#include "burrow/version.h"

namespace burrow::cli {

namespace {

std::string number(double v, const char* format = "%.3g") {
  if (!std::isfinite(v)) {
    return "–";
  }
  std::array<char, 48> text{};
  std::snprintf(text.data(), text.size(), format, v);
  return text.data();
}

std::string escaped(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

constexpr double degrees = 180 / std::numbers::pi;

/// The findings over seeds with the paper's protocol, measured by
/// tests/benchmarks/findings.sh (docs/performance.md, "The findings over seeds",
/// 2026-12-25), for a single run's figures to be read against.
constexpr const char* findings_over_seeds =
    "<p>Over seeds (<code>tests/benchmarks/findings.sh</code>, docs/performance.md \"The "
    "findings over seeds\"): the <code>arching</code> packing, 0.73 ± 0.02 over five seeds, "
    "every frame below 1; the demo preset's seed 1, 0.64 (0.50–0.85, all twelve frames below "
    "1); the tiny preset, 1.08 ± 0.31 over five seeds — too few grains line its tunnel to "
    "tell the finding from noise.</p>\n";
constexpr const char* repose_over_seeds =
    "<p>Over three seeds of this pile: 26.9° ± 0.6° dry, 33.2° ± 2.1° with moisture bonds; "
    "the dry silo's critical hole lies between 3 and 4 grain diameters, moist sand arches "
    "over every hole up to 5 (docs/performance.md, \"The findings over seeds\").</p>\n";

}  // namespace

void write_demo_report(const DemoReport& r, const std::filesystem::path& path) {
  const Project& p = *r.project;
  std::ostringstream h;
  h << "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
    << "<title>Burrow demo: " << escaped(p.name) << "</title>\n"
    << "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;"
       "color:#222}table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;"
       "padding:3px 8px;text-align:right}th{background:#f3f1ec}td:first-child,th:first-child"
       "{text-align:left}figure{display:inline-block;margin:0.5em;vertical-align:top;"
       "width:46%}figure img,figure video{width:100%}.note{color:#666}</style></head><body>\n";
  h << "<h1>Burrow demo — the <code>" << escaped(r.preset) << "</code> experiment</h1>\n"
    << "<p>A synthetic time-lapse CT experiment with exact ground truth, run through the whole "
       "pipeline of Buarque de Macedo et al., PNAS 118 (2021): segmentation into level-set "
       "avatars, removal tracking, tunnel morphology, the excavation re-run in LS-DEM with "
       "moisture bonds, and the forces around the tunnels. Burrow "
    << burrow::version_string << ". Project: <code>demo.burrow</code> (open it with "
    << "<code>burrow demo.burrow</code>).</p>\n";

  h << "<h2>Pipeline</h2>\n<table><tr><th>step</th><th>seconds</th><th>result</th></tr>\n";
  double total = 0;
  for (const DemoStep& s : r.steps) {
    total += s.seconds;
    h << "<tr><td>" << escaped(s.name) << "</td><td>" << number(s.seconds, "%.1f") << "</td><td>"
      << escaped(s.detail) << "</td></tr>\n";
  }
  h << "<tr><th>total</th><th>" << number(total, "%.1f") << "</th><th></th></tr></table>\n";

  h << "<h2>Tunnels</h2>\n<table><tr><th>tunnel</th><th>length (mm)</th><th>removed grains"
       "</th><th>digging angle, median (°)</th><th>10–90 % (°)</th><th>hull radius, median (mm)"
       "</th><th>tube radius (mm)</th><th>straight stretches (°)</th></tr>\n";
  for (const auto& t : r.statistics.tunnels) {
    std::string stretches;
    for (const double a : t.segment_angles) {
      stretches += (stretches.empty() ? "" : ", ") + number(a * degrees, "%.0f");
    }
    h << "<tr><td>" << t.id << "</td><td>" << number(t.length * 1e3, "%.1f") << "</td><td>"
      << t.removed_grains << "</td><td>" << number(t.digging_angle.median * degrees, "%.1f")
      << "</td><td>" << number(t.digging_angle.p10 * degrees, "%.0f") << "–"
      << number(t.digging_angle.p90 * degrees, "%.0f") << "</td><td>"
      << number(t.radius.median * 1e3, "%.2f") << "</td><td>" << number(t.tube_radius * 1e3, "%.2f")
      << "</td><td>" << stretches << "</td></tr>\n";
  }
  h << "</table>\n";
  const auto& s = r.statistics;
  if (s.volumes_known) {
    h << "<p>Grain-size selection: " << s.removed << " removed against " << s.kept
      << " kept grains, median volume " << number(s.median_removed_volume * 1e9, "%.2f")
      << " mm³ against " << number(s.median_kept_volume * 1e9, "%.2f")
      << " mm³; two-sample Kolmogorov–Smirnov D = " << number(s.volume_ks.statistic, "%.3f")
      << ", p = " << number(s.volume_ks.p_value, "%.3g") << ".</p>\n";
  }

  h << "<h2>Simulation</h2>\n";
  if (r.simulated.empty()) {
    h << "<p class=\"note\">Not simulated.</p>\n";
  } else {
    h << "<p>Each frame starts from the previous one, deletes the grains removed since and "
         "runs until the kinetic energy is below "
      << number(r.kinetic_energy_threshold, "%.3g") << " J (the paper's 5 kg·voxel²/s²)"
      << (r.protocol.fire_relaxation || r.protocol.force_balance_criterion
              ? " and the unbalanced force is small"
              : "");
    if (r.max_steps_per_frame > 0) {
      h << ", or for at most " << r.max_steps_per_frame
        << " steps (the demo's budget; <code>burrow-cli simulate</code> runs to equilibrium)";
    }
    h << ".</p>\n<p>Protocol: "
      << (r.protocol.fire_relaxation
              ? std::string("FIRE relaxation to each frame's equilibrium (an option, not the "
                            "paper's)")
              : "the paper's damped dynamics (global damping " +
                    number(r.protocol.global_damping, "%g") + " /s)")
      << ", contacts of restitution " << number(r.protocol.restitution, "%g")
      << (r.protocol.sleep_velocity > 0 ? ", sleeping grains" : "") << ", step factor "
      << number(r.protocol.time_step_factor, "%g") << ".";
    if (r.relaxation_steps > 0) {
      h << " Before its bonds formed, frame 0 was brought to rest without them in "
        << r.relaxation_steps << " steps (deepest overlap left "
        << number(r.relaxed_overlap * 1e6, "%.2g") << " µm); " << r.bonds_created
        << " bonds formed on it.";
    }
    h << "</p>\n<table><tr><th>frame</th><th>removed</th><th>steps</th><th>kinetic energy "
         "(J)</th><th>unbalanced force</th><th>at equilibrium</th><th>intact bonds</th>"
         "<th>seconds</th></tr>\n";
    for (std::size_t k = 0; k < r.simulated.size(); ++k) {
      const auto& f = r.simulated[k];
      std::size_t intact = 0;
      if (k < p.simulation_frames.size())
        for (const BondRecord& b : p.simulation_frames[k].bonds)
          intact += b.intact ? 1 : 0;
      h << "<tr><td>" << f.frame_index << "</td><td>" << f.removed << "</td><td>" << f.steps
        << "</td><td>" << number(f.kinetic_energy) << "</td><td>"
        << number(f.unbalanced_force_ratio) << "</td><td>" << (f.converged ? "yes" : "no")
        << "</td><td>" << intact << "</td><td>" << number(f.seconds, "%.1f") << "</td></tr>\n";
    }
    h << "</table>\n";
  }
  if (!r.forces.empty()) {
    h << "<h3>Forces around the tunnels</h3>\n<p>Load of a grain = Σ |contact force|. "
         "Surface grains lie within "
      << number(p.parameters.tunnel.surface_distance_mm, "%.1f")
      << " mm of an excavated grain; the depth-matched ratio compares them with far grains "
         "at the same height (the paper finds surface grains lightly loaded: arches shield "
         "the tunnel).</p>\n";
    bool all_at_rest = !r.simulated.empty();
    for (const auto& f : r.simulated) {
      all_at_rest = all_at_rest && f.converged;
    }
    if (!all_at_rest) {
      h << "<p class=\"note\">Frames that are not at equilibrium still carry the loads of "
           "grains in motion: their ratios are not the settled ones and say nothing yet "
           "about arching. Run <code>burrow-cli simulate --project demo.burrow</code>, then "
           "<code>burrow-cli forces --project demo.burrow</code>.</p>\n";
    }
    h << "<table><tr><th>frame</th><th>excavated</th><th>surface grains"
         "</th><th>surface load (mN)</th><th>far load (mN)</th><th>surface / far</th>"
         "<th>depth-matched ratio</th></tr>\n";
    for (const auto& f : r.forces) {
      h << "<tr><td>" << f.frame_index << "</td><td>" << f.removed_so_far << "</td><td>"
        << f.surface_grains << "</td><td>" << number(f.surface_mean_force * 1e3) << "</td><td>"
        << number(f.far_mean_force * 1e3) << "</td><td>" << number(f.ratio(), "%.2f") << "</td><td>"
        << number(f.depth_matched_ratio, "%.2f") << "</td></tr>\n";
    }
    h << "</table>\n";
    double sum = 0;
    int dug = 0, below = 0;
    for (const auto& f : r.forces)
      if (f.removed_so_far > 0 && std::isfinite(f.depth_matched_ratio)) {
        sum += f.depth_matched_ratio;
        ++dug;
        below += f.depth_matched_ratio < 1 ? 1 : 0;
      }
    if (dug > 0)
      h << "<p>This run: a mean depth-matched ratio of " << number(sum / dug, "%.2f") << " over "
        << dug << " dug frames, " << below << " of them below 1.</p>\n";
    h << findings_over_seeds;
  }

  if (r.repose_grains > 0) {
    h << "<h2>Angle of repose</h2>\n<p>The SI's first validation: " << r.repose_grains
      << " ellipsoidal grains poured from a column onto a plate in LS-DEM"
      << (r.repose_converged ? " and run to rest" : " (not at rest within the step budget)")
      << " (<code>pile.burrow</code>); in 18 vertical sections through its axis the "
         "centroids' convex hull and a line fitted to each flank give "
      << number(r.repose.mean_angle_rad * degrees, "%.1f") << "° ± "
      << number(r.repose.std_angle_rad * degrees, "%.1f") << "° over " << r.repose.flanks
      << " flanks. The paper finds that ants dig at about the angle of repose: compare the "
         "digging angles above.</p>\n"
      << repose_over_seeds;
  }
  h << "<h2>Movies</h2>\n";
  for (const DemoMedia& m : r.media) {
    h << "<figure>";
    if (!m.movie.empty()) {
      h << "<video controls loop muted src=\"" << escaped(m.movie) << "\" poster=\""
        << escaped(m.still) << "\"></video>";
    } else if (!m.still.empty()) {
      h << "<img src=\"" << escaped(m.still) << "\" alt=\"" << escaped(m.kind) << "\">";
    }
    h << "<figcaption><b>" << escaped(m.kind) << "</b> " << escaped(m.note);
    if (!m.movie.empty()) {
      h << " — <a href=\"" << escaped(m.movie) << "\">" << escaped(m.movie) << "</a>";
    }
    h << "</figcaption></figure>\n";
  }
  h << "</body></html>\n";
  io::write_file_atomically(path, h.str());
}

}  // namespace burrow::cli
