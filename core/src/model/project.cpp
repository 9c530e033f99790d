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

}  // namespace burrow
