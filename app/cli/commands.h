#pragma once
// The subcommands of burrow-cli. Each registers itself on the CLI11 app and runs later
// through the callback it sets; results go to stdout, progress and errors to stderr.

#include <CLI/CLI.hpp>
#include <functional>

#include "terminal_progress.h"

namespace burrow::cli {

/// Options every command shares, filled by the top-level parser.
struct GlobalOptions {
  bool quiet = false;
  bool verbose = false;
  [[nodiscard]] Verbosity verbosity() const {
    return quiet ? Verbosity::quiet : (verbose ? Verbosity::verbose : Verbosity::normal);
  }
};

/// Checks a --seed: a whole number ≥ 0 (CLI11 would read -1 into an unsigned seed as
/// 18446744073709551615).
inline const CLI::Validator seed_number(
    [](std::string& text) -> std::string {
      if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos)
        return "a seed is a whole number from 0, not '" + text + "'";
      return {};
    },
    "SEED");

/// A command's body; its return value is the process's exit code.
using CommandBody = std::function<int()>;

/// A registered subcommand and what runs when it was given.
struct Command {
  CLI::App* parser;
  CommandBody body;
};

Command add_info_command(CLI::App& app, const GlobalOptions& global);
Command add_reseal_command(CLI::App& app, const GlobalOptions& global);
Command add_version_command(CLI::App& app, const GlobalOptions& global);
Command add_demo_command(CLI::App& app, const GlobalOptions& global);
Command add_params_command(CLI::App& app, const GlobalOptions& global);
Command add_volume_command(CLI::App& app, const GlobalOptions& global);
Command add_synth_command(CLI::App& app, const GlobalOptions& global);
Command add_evaluate_command(CLI::App& app, const GlobalOptions& global);
Command add_segment_command(CLI::App& app, const GlobalOptions& global);
Command add_export_command(CLI::App& app, const GlobalOptions& global);
Command add_import_command(CLI::App& app, const GlobalOptions& global);
Command add_track_command(CLI::App& app, const GlobalOptions& global);
Command add_tunnels_command(CLI::App& app, const GlobalOptions& global);
Command add_knots_command(CLI::App& app, const GlobalOptions& global);
Command add_verify_command(CLI::App& app, const GlobalOptions& global);
Command add_simulate_command(CLI::App& app, const GlobalOptions& global);
Command add_bench_command(CLI::App& app, const GlobalOptions& global);
Command add_forces_command(CLI::App& app, const GlobalOptions& global);
Command add_repose_command(CLI::App& app, const GlobalOptions& global);
Command add_arching_command(CLI::App& app, const GlobalOptions& global);
Command add_silo_command(CLI::App& app, const GlobalOptions& global);
#ifdef BURROW_HAS_SCENE
Command add_render_command(CLI::App& app, const GlobalOptions& global);
#endif

}  // namespace burrow::cli
