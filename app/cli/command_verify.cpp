// verify: the LS-DEM verification suite, each case against its analytic answer.

#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "burrow/dem/verification.h"
#include "commands.h"

namespace burrow::cli {

Command add_verify_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand(
      "verify", "run the simulation's verification cases against their analytic answers");
  struct Options {
    std::string filter;
    bool json = false;
    bool list = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--case", o->filter, "run only the cases whose name contains this");
  cmd->add_flag("--list", o->list, "list the cases and exit");
  cmd->add_flag("--json", o->json, "print the results as JSON");
  return {cmd, [o, &global] {
            if (o->list) {
              for (const std::string& name : dem::verification_case_names())
                std::cout << name << "\n";
              return 0;
            }
            TerminalProgress sink(global.verbosity(), CancelToken{});
            const auto cases = dem::run_verification(o->filter, sink.progress());
            sink.finish();
            bool all = true;
            nlohmann::json j{{"cases", nlohmann::json::array()}};
            for (const dem::VerificationCase& c : cases) {
              all = all && c.passed;
              j["cases"].push_back({{"name", c.name},
                                    {"description", c.description},
                                    {"measured", c.measured},
                                    {"expected", c.expected},
                                    {"relative_error", c.relative_error},
                                    {"tolerance", c.tolerance},
                                    {"passed", c.passed}});
            }
            if (o->json) {
              std::cout << j.dump(1) << "\n";
            } else {
              std::cout << std::left << std::setw(28) << "case" << std::right << std::setw(15)
                        << "measured" << std::setw(15) << "expected" << std::setw(11) << "rel.err"
                        << std::setw(11) << "tolerance"
                        << "  result\n";
              for (const dem::VerificationCase& c : cases)
                std::cout << std::left << std::setw(28) << c.name << std::right
                          << std::setprecision(6) << std::setw(15) << c.measured << std::setw(15)
                          << c.expected << std::setprecision(3) << std::setw(11) << c.relative_error
                          << std::setw(11) << c.tolerance << "  " << (c.passed ? "pass" : "FAIL")
                          << "\n";
            }
            return all ? 0 : 1;
          }};
}

}  // namespace burrow::cli
