// burrow-cli: every stage of Burrow from the command line.
//
// Exit codes: 0 success, 1 user error (one line on stderr), 2 internal error,
// 130 cancelled by Ctrl-C.

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "burrow/error.h"
#include "burrow/version.h"
#include "commands.h"

int main(int argc, char** argv) {
  using namespace burrow::cli;
  CLI::App app{"burrow-cli: segment, track, measure and simulate ant-tunnelling XRCT experiments",
               "burrow-cli"};
  app.set_version_flag("--version", std::string("burrow-cli ") + burrow::version_string);
  app.require_subcommand(1);
  // Global flags may follow the subcommand: `burrow-cli demo --quiet`.
  app.fallthrough();
  GlobalOptions global;
  app.add_flag("-q,--quiet", global.quiet, "print no progress")->configurable(false);
  app.add_flag("-v,--verbose", global.verbose, "print every progress report");

  std::vector<Command> commands{add_version_command(app, global),  add_info_command(app, global),
                                add_reseal_command(app, global),   add_params_command(app, global),
                                add_volume_command(app, global),   add_synth_command(app, global),
                                add_evaluate_command(app, global), add_segment_command(app, global),
                                add_export_command(app, global),   add_import_command(app, global),
                                add_track_command(app, global),    add_tunnels_command(app, global),
                                add_knots_command(app, global),    add_verify_command(app, global),
                                add_simulate_command(app, global), add_bench_command(app, global),
                                add_forces_command(app, global),   add_repose_command(app, global),
                                add_silo_command(app, global),     add_arching_command(app, global),
                                add_demo_command(app, global)};
#ifdef BURROW_HAS_SCENE
  commands.push_back(add_render_command(app, global));
#endif

  // A mistyped command is named, with the ones there are (CLI11 would only say that a
  // subcommand is required).
  if (argc > 1 && argv[1][0] != '-') {
    std::string known;
    bool found = false;
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
      found = found || sub->get_name() == argv[1];
      known += (known.empty() ? "" : ", ") + sub->get_name();
    }
    if (!found) {
      std::fprintf(stderr, "burrow-cli: error: unknown command '%s'; expected one of: %s\n",
                   argv[1], known.c_str());
      return 1;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with exit code 0 in CLI11.
    if (e.get_exit_code() == 0) {
      return app.exit(e);
    }
    std::fprintf(stderr, "burrow-cli: error: %s (see burrow-cli --help)\n", e.what());
    return 1;
  }

  install_interrupt_handler();
  try {
    for (const Command& command : commands) {
      if (command.parser->parsed()) {
        return command.body();
      }
    }
    return 2;
  } catch (const burrow::Cancelled&) {
    std::fprintf(stderr, "burrow-cli: cancelled; nothing was written\n");
    return 130;
  } catch (const burrow::Error& e) {
    std::fprintf(stderr, "burrow-cli: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "burrow-cli: internal error: %s\n", e.what());
    return 2;
  } catch (...) {
    std::fprintf(stderr, "burrow-cli: internal error of unknown type\n");
    return 2;
  }
}
