// synth: a synthetic time-lapse experiment with exact ground truth.

#include <iostream>
#include <nlohmann/json.hpp>

#include "burrow/synth/experiment.h"
#include "commands.h"

namespace burrow::cli {

Command add_synth_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand(
      "synth", "write a synthetic experiment: scan-hr.tif, frames/frame-NNN.tif and truth.h5");
  struct Options {
    std::string preset = "demo", out;
    std::uint64_t seed = 1;
    std::int64_t grains = 0;
    int frames = 0;
    double noise = -1, misalign_deg = -1, misalign_voxels = -1, voxel_size_mm = -1;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--preset", o->preset, "tiny (≈300 grains), demo (≈3,000) or paper (≈60,000)")
      ->check(CLI::IsMember({"tiny", "demo", "paper"}))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "random seed: grains, tunnels and noise")
      ->check(seed_number)
      ->capture_default_str();
  cmd->add_option("--grains", o->grains, "override the preset's number of grains")
      ->check(CLI::Range(2, 2000000));
  cmd->add_option("--frames", o->frames, "override the preset's number of frames")
      ->check(CLI::Range(1, 999));
  cmd->add_option("--noise", o->noise,
                  "noise σ as a fraction of the solid-pore contrast (default 0.1)")
      ->check(CLI::Range(0.0, 2.0));
  cmd->add_option("--misalign-deg", o->misalign_deg,
                  "largest rotation of a frame against the scan, degrees (default 0.5)")
      ->check(CLI::Range(0.0, 45.0));
  cmd->add_option("--misalign-voxels", o->misalign_voxels,
                  "largest shift of a frame along each axis, frame voxels (default 1)")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--voxel-size", o->voxel_size_mm,
                  "voxel size of the high-resolution scan, mm (default 0.07; the frames keep "
                  "theirs, 0.14): coarser voxels make a smaller scan of the same sand")
      ->check(CLI::Range(0.01, 1.0));
  cmd->add_option("--out", o->out, "output folder")->required();
  cmd->add_flag("--json", o->json, "print what was generated as JSON");
  return {cmd, [o, &global] {
            synth::ExperimentOptions options = synth::experiment_preset(o->preset);
            options.seed = o->seed;
            if (o->grains > 0)
              options.grains = o->grains;
            if (o->frames > 0)
              options.frames = o->frames;
            if (o->noise >= 0)
              options.noise_fraction = o->noise;
            if (o->misalign_deg >= 0)
              options.frame_misalignment_deg = o->misalign_deg;
            if (o->misalign_voxels >= 0)
              options.frame_misalignment_voxels = o->misalign_voxels;
            if (o->voxel_size_mm > 0)
              options.hr_voxel_mm = o->voxel_size_mm;
            TerminalProgress sink(global.verbosity(), CancelToken{});
            const synth::ExperimentSummary s =
                synth::write_experiment(options, o->out, sink.progress());
            sink.finish();
            const nlohmann::json j{{"out", o->out},
                                   {"preset", options.preset},
                                   {"seed", options.seed},
                                   {"grains", s.grains},
                                   {"sphere_packing_fraction", s.sphere_packing_fraction},
                                   {"solid_fraction", s.solid_fraction},
                                   {"mean_coordination", s.mean_coordination},
                                   {"overlapping_voxels", s.overlapping_voxels},
                                   {"removed_grains", s.removed_grains},
                                   {"tunnels", s.tunnels},
                                   {"hr_dims", s.hr_dims},
                                   {"lr_dims", s.lr_dims},
                                   {"frames", s.frame_indices},
                                   {"seconds", s.seconds}};
            if (o->json) {
              std::cout << j.dump(2) << "\n";
            } else if (global.verbosity() != Verbosity::quiet) {
              std::cout << "wrote " << o->out << ": " << s.grains << " grains, solid fraction "
                        << s.solid_fraction << ", mean coordination " << s.mean_coordination << ", "
                        << s.tunnels << " tunnel(s) removing " << s.removed_grains
                        << " grains over " << s.frame_indices.size() << " frames, in " << s.seconds
                        << " s\n";
            }
            return 0;
          }};
}

}  // namespace burrow::cli
