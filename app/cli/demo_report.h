#pragma once
// The demo's report: DIR/report.html with the pipeline's figures and numbers, written
// atomically, opening in any browser (relative links to the movies and stills beside it).

#include <filesystem>
#include <string>
#include <vector>

#include "burrow/analysis/angle_of_repose.h"
#include "burrow/analysis/tunnel_forces.h"
#include "burrow/dem/simulate_stage.h"
#include "burrow/model/project.h"
#include "burrow/params/parameters.h"
#include "burrow/tunnel/statistics.h"

namespace burrow::cli {

struct DemoStep {
  std::string name;
  double seconds = 0;
  std::string detail;  ///< one line: what the step found
};

struct DemoMedia {
  std::string kind;   ///< movie kind
  std::string movie;  ///< path relative to the report, empty when not rendered
  std::string still;  ///< likewise
  std::string note;   ///< why it is missing, or frames and speed
};

struct DemoReport {
  std::string preset;
  const Project* project = nullptr;
  tunnel::TunnelStatistics statistics;
  std::vector<dem::SimulatedFrame> simulated;
  std::int64_t max_steps_per_frame = 0;
  double kinetic_energy_threshold = 0;  ///< J
  DemParameters protocol;               ///< the dem.* the simulation ran with
  std::int64_t relaxation_steps = 0;    ///< the relaxed start (SimulateResult)
  double relaxed_overlap = 0;           ///< m
  std::uint64_t bonds_created = 0;
  std::vector<analysis::TunnelForceFrame> forces;
  analysis::ReposeMeasurement repose;
  bool repose_converged = false;
  std::size_t repose_grains = 0;
  std::vector<DemoStep> steps;
  std::vector<DemoMedia> media;
};

/// Writes `report` as HTML to `path` atomically. Throws FileError.
void write_demo_report(const DemoReport& report, const std::filesystem::path& path);

}  // namespace burrow::cli
