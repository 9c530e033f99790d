// demo: the README's first command. Generates the starter sample, writes the project and
// opens the desktop app on it when a display exists.

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "burrow/error.h"
#include "burrow/io/project_file.h"
#include "burrow/params/parameters_io.h"
#include "burrow/synth/starter_sample.h"
#include "commands.h"

extern char** environ;

namespace burrow::cli {

namespace {

std::filesystem::path own_directory() {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path(".") : self.parent_path();
}

bool display_available() {
  const char* x = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  return (x != nullptr && *x != '\0') || (wayland != nullptr && *wayland != '\0');
}

int open_in_app(const std::filesystem::path& project) {
  const auto app = own_directory() / "burrow";
  if (!std::filesystem::exists(app)) {
    std::cerr << "burrow-cli: the desktop app was not built (" << app.string()
              << " is missing); open " << project.string() << " with it later\n";
    return 0;
  }
  std::string app_text = app.string(), project_text = project.string();
  char* args[] = {app_text.data(), project_text.data(), nullptr};
  pid_t pid = 0;
  if (posix_spawn(&pid, app_text.c_str(), nullptr, nullptr, args, environ) != 0) {
    throw Error("cannot start " + app_text);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 2;
}

}  // namespace

Command add_demo_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand(
      "demo", "generate the built-in sample, write DIR/demo.burrow and open the app on it");
  struct Options {
    std::string out;
    bool no_gui = false;
    bool json = false;
    synth::StarterOptions starter;
    std::string params;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--out", o->out, "output directory (created if missing)")->required();
  cmd->add_flag("--no-gui", o->no_gui, "do not open the desktop app afterwards");
  cmd->add_option("--seed", o->starter.seed, "random seed of the sample")->capture_default_str();
  cmd->add_option("--grains", o->starter.grains, "grains to deposit")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--params", o->params, "TOML file of parameters (see burrow-cli params)");
  cmd->add_flag("--json", o->json, "print the step timings as JSON");
  return {
      cmd, [o, &global] {
        using clock = std::chrono::steady_clock;
        const auto dir = std::filesystem::path(o->out);
        std::error_code ec;
        std::filesystem::create_directories(dir, ec);
        if (ec) {
          throw FileError("cannot create output directory '" + dir.string() + "': " + ec.message());
        }
        TerminalProgress sink(global.verbosity(), CancelToken{});
        Progress progress = sink.progress();
        nlohmann::json timings = nlohmann::json::object();

        auto t0 = clock::now();
        Project project = synth::make_starter_project(o->starter, progress.sub_range(0, 0.8));
        if (!o->params.empty()) {
          project.parameters = load_parameters(o->params);
        }
        timings["synthesise_s"] = std::chrono::duration<double>(clock::now() - t0).count();

        t0 = clock::now();
        const auto path = dir / "demo.burrow";
        io::save_project(project, path, progress.sub_range(0.8, 1.0));
        timings["save_s"] = std::chrono::duration<double>(clock::now() - t0).count();
        sink.finish();

        if (o->json) {
          std::cout << nlohmann::json{{"project", path.string()},
                                      {"grains", project.grains.size()},
                                      {"timings", timings}}
                           .dump(2)
                    << "\n";
        } else if (global.verbosity() != Verbosity::quiet) {
          std::cout << "wrote " << path.string() << " (" << project.grains.size() << " grains)\n";
          for (const auto& [step, seconds] : timings.items()) {
            std::cout << "  " << step << ": " << seconds.get<double>() << "\n";
          }
        }
        if (!o->no_gui && display_available()) {
          return open_in_app(path);
        }
        return 0;
      }};
}

}  // namespace burrow::cli
