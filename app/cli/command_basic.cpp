// version, info and params: commands that read or print without running a stage.

#include <iostream>
#include <nlohmann/json.hpp>

#include "burrow/io/file_guard.h"
#include "burrow/io/project_file.h"
#include "burrow/params/parameters_io.h"
#include "burrow/version.h"
#include "commands.h"
#include "output_guard.h"

namespace burrow::cli {

Command add_version_command(CLI::App& app, const GlobalOptions&) {
  auto* cmd = app.add_subcommand("version", "print the version of Burrow and its project schema");
  auto json = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "machine-readable output");
  return {cmd, [json] {
            if (*json) {
              std::cout << nlohmann::json{{"version", version_string},
                                          {"project_schema_version", io::project_schema_version}}
                               .dump(2)
                        << "\n";
            } else {
              std::cout << "burrow " << version_string << " (project schema "
                        << io::project_schema_version << ")\n";
            }
            return 0;
          }};
}

Command add_reseal_command(CLI::App& app, const GlobalOptions&) {
  auto* cmd = app.add_subcommand(
      "reseal", "accept a change another program (h5py) made to a project: check it, seal it");
  auto path = std::make_shared<std::string>();
  cmd->add_option("PROJECT", *path, "the .burrow project file")->required();
  return {cmd, [path] {
            const io::ProjectLock lock = io::ProjectLock::acquire(*path, "burrow-cli reseal");
            io::reseal_project(*path);
            std::cout << *path << ": checked and sealed\n";
            return 0;
          }};
}

Command add_info_command(CLI::App& app, const GlobalOptions&) {
  auto* cmd = app.add_subcommand("info", "summarise a .burrow project without loading it whole");
  auto path = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  cmd->add_option("PROJECT", *path, "the .burrow project file")->required();
  cmd->add_flag("--json", *json, "machine-readable output");
  return {cmd, [path, json] {
            const io::ProjectSummary s = io::summarize_project(*path);
            if (*json) {
              nlohmann::json out{{"path", *path},
                                 {"name", s.name},
                                 {"schema_version", s.schema_version},
                                 {"software_version", s.software_version},
                                 {"file_bytes", s.file_bytes},
                                 {"scans", s.scans},
                                 {"grains", s.grains},
                                 {"avatars", s.avatars},
                                 {"avatar_nodes", s.avatar_nodes},
                                 {"frames", s.frames},
                                 {"removed_grains", s.removed_grains},
                                 {"tunnels", s.tunnels},
                                 {"simulation_frames", s.simulation_frames},
                                 {"stages", s.stages}};
              std::cout << out.dump(2) << "\n";
              return 0;
            }
            std::cout << *path << ": Burrow project \"" << s.name << "\"\n"
                      << "  schema " << s.schema_version << ", written by Burrow "
                      << s.software_version << ", " << s.file_bytes << " bytes\n"
                      << "  scans:             " << s.scans << "\n"
                      << "  grains:            " << s.grains << "\n"
                      << "  avatars:           " << s.avatars << " (" << s.avatar_nodes
                      << " surface nodes)\n"
                      << "  frames:            " << s.frames << " (" << s.removed_grains
                      << " grains removed)\n"
                      << "  tunnels:           " << s.tunnels << "\n"
                      << "  simulation frames: " << s.simulation_frames << "\n"
                      << "  stages run:        ";
            for (std::size_t i = 0; i < s.stages.size(); ++i) {
              std::cout << (i ? ", " : "") << s.stages[i];
            }
            std::cout << (s.stages.empty() ? "none\n" : "\n");
            return 0;
          }};
}

Command add_params_command(CLI::App& app, const GlobalOptions&) {
  auto* cmd = app.add_subcommand("params",
                                 "print the default parameters as TOML, or check a parameter file");
  auto check = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  cmd->add_option("--check", *check, "validate this TOML file and print it with every value");
  cmd->add_option("--out", *out, "write the TOML here (atomically) instead of stdout");
  return {cmd, [check, out] {
            refuse_overwriting("params", {{"--check", *check}}, {{"--out", *out}});
            const Parameters parameters = check->empty() ? Parameters{} : load_parameters(*check);
            if (out->empty()) {
              std::cout << parameters_to_toml(parameters);
            } else {
              save_parameters(parameters, *out);
            }
            return 0;
          }};
}

}  // namespace burrow::cli
