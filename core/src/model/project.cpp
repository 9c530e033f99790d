#include "burrow/model/project.h"

#include <algorithm>

namespace burrow {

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
