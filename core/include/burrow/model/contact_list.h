#pragma once
// Which grains of the reference scan touch, as a list of pairs.

#include <array>
#include <cstdint>
#include <vector>

namespace burrow {

/// Pairs of grain ids (a < b, sorted) whose labels share at least one voxel face, with the
/// shared area. `pairs` and `area` have the same length.
struct ContactList {
  std::vector<std::array<std::uint32_t, 2>> pairs;
  std::vector<double> area;  ///< m², shared voxel faces × face area

  [[nodiscard]] std::size_t size() const { return pairs.size(); }
  friend bool operator==(const ContactList&, const ContactList&) = default;
};

}  // namespace burrow
