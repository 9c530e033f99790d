#include "burrow/model/project.h"

#include <algorithm>
#include <chrono>
#include <ctime>

#include "burrow/params/parameters_io.h"
#include "burrow/version.h"

namespace burrow {

Provenance make_provenance(std::string stage, const Parameters& parameters,
                           std::vector<std::string> inputs) {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return {std::move(stage), version_string, text, parameters_to_toml(parameters),
          std::move(inputs)};
}

const Provenance* Project::provenance_of(const std::string& stage) const {
  const auto it = std::find_if(provenance.begin(), provenance.end(),
                               [&](const Provenance& p) { return p.stage == stage; });
  return it == provenance.end() ? nullptr : &*it;
}

void Project::set_provenance(Provenance p) {
  const auto it = std::find_if(provenance.begin(), provenance.end(),
                               [&](const Provenance& q) { return q.stage == p.stage; });
  if (it == provenance.end()) {
    provenance.push_back(std::move(p));
  } else {
    *it = std::move(p);
  }
}

std::vector<std::string> Project::stale_stages() const {
  // Inputs form a DAG of a handful of stages: iterate to a fixed point.
  std::vector<char> stale(provenance.size(), 0);
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t k = 0; k < provenance.size(); ++k) {
      if (stale[k] != 0) {
        continue;
      }
      for (const std::string& input : provenance[k].inputs) {
        if (!input.starts_with("stage:")) {
          continue;
        }
        const std::string input_stage = input.substr(6);
        for (std::size_t j = 0; j < provenance.size(); ++j) {
          if (j != k && provenance[j].stage == input_stage &&
              (provenance[j].created_utc > provenance[k].created_utc || stale[j] != 0)) {
            stale[k] = 1;
            changed = true;
          }
        }
      }
    }
  }
  std::vector<std::string> names;
  for (std::size_t k = 0; k < provenance.size(); ++k) {
    if (stale[k] != 0) {
      names.push_back(provenance[k].stage);
    }
  }
  return names;
}

}  // namespace burrow
