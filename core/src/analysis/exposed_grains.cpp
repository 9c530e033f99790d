#include "burrow/analysis/exposed_grains.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>

namespace burrow::analysis {

std::vector<std::uint8_t> exposed_grains(std::span<const Vec3> centres,
                                         std::span<const std::uint8_t> solid, double diameter,
                                         bool near_absent) {
  assert(solid.size() == centres.size() && diameter > 0);
  const std::size_t n = centres.size();
  std::vector<std::uint8_t> exposed(n, 0);
  if (n == 0) {
    return exposed;
  }
  const double h = 1.5 * diameter;
  Vec3 low{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
           std::numeric_limits<double>::infinity()};
  Vec3 high{-low[0], -low[1], -low[2]};
  for (const Vec3& c : centres) {
    for (int k = 0; k < 3; ++k) {
      low[k] = std::min(low[k], c[k]);
      high[k] = std::max(high[k], c[k]);
    }
  }
  std::array<std::int64_t, 3> dims{};
  for (int k = 0; k < 3; ++k) {
    low[k] -= h;  // the one-cell margin around everything
    dims[k] = static_cast<std::int64_t>(std::floor((high[k] - low[k]) / h)) + 2;
  }
  const auto cell_of = [&](const Vec3& c) {
    std::array<std::int64_t, 3> ijk{};
    for (int k = 0; k < 3; ++k) {
      ijk[k] =
          std::clamp<std::int64_t>(static_cast<std::int64_t>((c[k] - low[k]) / h), 0, dims[k] - 1);
    }
    return ijk;
  };
  const auto index = [&](std::int64_t i, std::int64_t j, std::int64_t k) {
    return static_cast<std::size_t>(i + dims[0] * (j + dims[1] * k));
  };
  const std::size_t cells = static_cast<std::size_t>(dims[0] * dims[1] * dims[2]);
  // 0 empty, 1 solid, 2 outside.
  std::vector<std::uint8_t> state(cells, 0);
  for (std::size_t g = 0; g < n; ++g) {
    if (solid[g] != 0) {
      const auto c = cell_of(centres[g]);
      state[index(c[0], c[1], c[2])] = 1;
    }
  }
  // Flood the outside from the margin (a stack, no recursion).
  std::vector<std::size_t> stack;
  const auto push = [&](std::int64_t i, std::int64_t j, std::int64_t k) {
    if (i < 0 || j < 0 || k < 0 || i >= dims[0] || j >= dims[1] || k >= dims[2]) {
      return;
    }
    const std::size_t c = index(i, j, k);
    if (state[c] == 0) {
      state[c] = 2;
      stack.push_back(c);
    }
  };
  for (std::int64_t k = 0; k < dims[2]; ++k) {
    for (std::int64_t j = 0; j < dims[1]; ++j) {
      for (std::int64_t i = 0; i < dims[0]; ++i) {
        if (i == 0 || j == 0 || k == 0 || i == dims[0] - 1 || j == dims[1] - 1 ||
            k == dims[2] - 1) {
          push(i, j, k);
        }
      }
    }
  }
  while (!stack.empty()) {
    const std::size_t c = stack.back();
    stack.pop_back();
    const auto i = static_cast<std::int64_t>(c % static_cast<std::size_t>(dims[0]));
    const auto j = static_cast<std::int64_t>((c / static_cast<std::size_t>(dims[0])) %
                                             static_cast<std::size_t>(dims[1]));
    const auto k = static_cast<std::int64_t>(c / static_cast<std::size_t>(dims[0] * dims[1]));
    push(i - 1, j, k);
    push(i + 1, j, k);
    push(i, j - 1, k);
    push(i, j + 1, k);
    push(i, j, k - 1);
    push(i, j, k + 1);
  }
  // Absent grains as cells, for the tunnel-wall rule.
  std::vector<std::uint8_t> absent_cell(near_absent ? cells : 0, 0);
  if (near_absent) {
    for (std::size_t g = 0; g < n; ++g) {
      if (solid[g] == 0) {
        const auto c = cell_of(centres[g]);
        absent_cell[index(c[0], c[1], c[2])] = 1;
      }
    }
  }
  for (std::size_t g = 0; g < n; ++g) {
    if (solid[g] == 0) {
      continue;
    }
    const auto c = cell_of(centres[g]);
    bool seen = false;
    for (std::int64_t dk = -1; dk <= 1 && !seen; ++dk) {
      for (std::int64_t dj = -1; dj <= 1 && !seen; ++dj) {
        for (std::int64_t di = -1; di <= 1 && !seen; ++di) {
          const std::int64_t i = c[0] + di, j = c[1] + dj, k = c[2] + dk;
          if (i < 0 || j < 0 || k < 0 || i >= dims[0] || j >= dims[1] || k >= dims[2]) {
            seen = true;
            continue;
          }
          const std::size_t m = index(i, j, k);
          seen = state[m] == 2 || (near_absent && absent_cell[m] != 0);
        }
      }
    }
    exposed[g] = seen ? 1 : 0;
  }
  return exposed;
}

}  // namespace burrow::analysis
