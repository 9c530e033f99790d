// Broad phase: candidate pairs from bounding spheres in a uniform cell grid, rebuilt only
// when a body has moved more than half the Verlet skin, carrying shear history over.

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>

#include "engine.h"
#include "parallel.h"

namespace burrow::dem {

using namespace detail;

namespace {

/// Moves the springs and last results of pairs that are still candidates from `old_pairs`
/// into `pairs` (both sorted by key), so contact history survives a rebuild, and so do the
/// results that pairs of sleeping bodies keep, and grain pairs' node lists; `results` comes
/// out sized to `pairs`.
template <typename P, typename R, typename Key>
void carry_history(std::vector<P>& old_pairs, const std::vector<R>& old_results,
                   std::vector<P>& pairs, std::vector<R>& results, Key key) {
  std::vector<R> next(pairs.size());
  std::size_t o = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    P& p = pairs[k];
    while (o < old_pairs.size() && key(old_pairs[o]) < key(p))
      ++o;
    if (o < old_pairs.size() && key(old_pairs[o]) == key(p)) {
      p.springs = std::move(old_pairs[o].springs);
      p.scratch = std::move(old_pairs[o].scratch);
      p.computed = old_pairs[o].computed && o < old_results.size();
      if constexpr (requires { p.lists; }) {
        for (int d = 0; d < 2; ++d)
          p.lists[d] = std::move(old_pairs[o].lists[d]);
      }
      if (p.computed)
        next[k] = old_results[o];
    }
  }
  results = std::move(next);
}

template <typename GetBodies>
void build_body_lists(BodyLists& lists, std::size_t bodies, std::size_t items, GetBodies get) {
  lists.offset.assign(bodies + 1, 0);
  for (std::size_t i = 0; i < items; ++i) {
    const auto [a, b] = get(i);
    ++lists.offset[a + 1];
    if (b != UINT32_MAX)
      ++lists.offset[b + 1];
  }
  for (std::size_t i = 0; i < bodies; ++i)
    lists.offset[i + 1] += lists.offset[i];
  lists.entry.resize(lists.offset[bodies]);
  std::vector<std::uint32_t> cursor(lists.offset.begin(), lists.offset.end() - 1);
  for (std::size_t i = 0; i < items; ++i) {
    const auto [a, b] = get(i);
    const auto index = static_cast<std::uint32_t>(i);
    lists.entry[cursor[a]++] = index << 1;
    if (b != UINT32_MAX)
      lists.entry[cursor[b]++] = (index << 1) | 1u;
  }
}

}  // namespace

bool Simulation::Impl::moved_past_skin() const {
  const double limit2 = 0.25 * model.verlet_skin * model.verlet_skin;
  const std::size_t n = model.size();
  return parallel::reduce(
      tbb::blocked_range<std::size_t>(0, n, 4096), false,
      [&](const tbb::blocked_range<std::size_t>& r, bool any) {
        for (std::size_t i = r.begin(); i < r.end() && !any; ++i)
          any = state.alive[i] && norm2(state.position[i] - reference_position[i]) > limit2;
        return any;
      },
      [](bool x, bool y) { return x || y; });
}

void Simulation::Impl::rebuild_candidates() {
  const std::size_t n = model.size();
  const double skin = model.verlet_skin;
  double max_radius = 0;
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (std::size_t i = 0; i < n; ++i) {
    if (!state.alive[i])
      continue;
    max_radius = std::max(max_radius, model.bounding_radius[i]);
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], state.position[i][d]);
      hi[d] = std::max(hi[d], state.position[i][d]);
    }
  }
  const double cell = 2 * max_radius + skin;
  std::array<std::int64_t, 3> dims{1, 1, 1};
  if (max_radius > 0)
    for (int d = 0; d < 3; ++d)
      dims[d] =
          std::clamp<std::int64_t>(static_cast<std::int64_t>((hi[d] - lo[d]) / cell) + 1, 1, 1024);
  const auto cell_coord = [&](const Vec3& x, int d) {
    return std::clamp<std::int64_t>(static_cast<std::int64_t>((x[d] - lo[d]) / cell), 0,
                                    dims[d] - 1);
  };
  const std::size_t cells = static_cast<std::size_t>(dims[0] * dims[1] * dims[2]);
  // Counting sort of bodies into cells; bodies stay in index order inside a cell.
  std::vector<std::uint32_t> cell_start(cells + 1, 0), cell_of(n, 0), cell_bodies;
  for (std::size_t i = 0; i < n; ++i) {
    if (!state.alive[i])
      continue;
    const Vec3& x = state.position[i];
    cell_of[i] = static_cast<std::uint32_t>(
        cell_coord(x, 0) + dims[0] * (cell_coord(x, 1) + dims[1] * cell_coord(x, 2)));
    ++cell_start[cell_of[i] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c)
    cell_start[c + 1] += cell_start[c];
  cell_bodies.resize(cell_start[cells]);
  {
    std::vector<std::uint32_t> cursor(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      if (state.alive[i])
        cell_bodies[cursor[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  }

  // Two passes over bodies (count, then fill), each body's partners sorted: the pair list
  // comes out sorted by (a, b) whatever the thread count.
  std::vector<std::uint32_t> partner_offset(n + 1, 0);
  std::vector<std::uint32_t> partners;
  const auto visit_partners = [&](std::size_t a, auto&& emit) {
    const Vec3& xa = state.position[a];
    const std::int64_t cx = cell_coord(xa, 0), cy = cell_coord(xa, 1), cz = cell_coord(xa, 2);
    for (std::int64_t z = std::max<std::int64_t>(cz - 1, 0); z <= std::min(cz + 1, dims[2] - 1);
         ++z)
      for (std::int64_t y = std::max<std::int64_t>(cy - 1, 0); y <= std::min(cy + 1, dims[1] - 1);
           ++y)
        for (std::int64_t x = std::max<std::int64_t>(cx - 1, 0); x <= std::min(cx + 1, dims[0] - 1);
             ++x) {
          const std::size_t c = static_cast<std::size_t>(x + dims[0] * (y + dims[1] * z));
          for (std::uint32_t k = cell_start[c]; k < cell_start[c + 1]; ++k) {
            const std::uint32_t b = cell_bodies[k];
            if (b <= a)
              continue;
            const double reach = model.bounding_radius[a] + model.bounding_radius[b] + skin;
            if (norm2(state.position[b] - xa) < reach * reach)
              emit(b);
          }
        }
  };
  parallel::for_each(tbb::blocked_range<std::size_t>(0, n, 256),
                     [&](const tbb::blocked_range<std::size_t>& r) {
                       for (std::size_t a = r.begin(); a < r.end(); ++a) {
                         std::uint32_t count = 0;
                         if (state.alive[a])
                           visit_partners(a, [&](std::uint32_t) { ++count; });
                         partner_offset[a + 1] = count;
                       }
                     });
  for (std::size_t a = 0; a < n; ++a)
    partner_offset[a + 1] += partner_offset[a];
  partners.resize(partner_offset[n]);
  parallel::for_each(
      tbb::blocked_range<std::size_t>(0, n, 256), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t a = r.begin(); a < r.end(); ++a) {
          if (!state.alive[a])
            continue;
          std::uint32_t k = partner_offset[a];
          visit_partners(a, [&](std::uint32_t b) { partners[k++] = b; });
          std::sort(partners.begin() + partner_offset[a], partners.begin() + partner_offset[a + 1]);
        }
      });

  std::vector<Pair> next(partners.size());
  for (std::size_t a = 0; a < n; ++a)
    for (std::uint32_t k = partner_offset[a]; k < partner_offset[a + 1]; ++k) {
      next[k].a = static_cast<std::uint32_t>(a);
      next[k].b = partners[k];
    }
  const auto pair_key = [](const Pair& p) { return (std::uint64_t{p.a} << 32) | p.b; };
  carry_history(pairs, pair_results, next, pair_results, pair_key);
  pairs = std::move(next);

  std::vector<WallPair> next_walls;
  for (std::size_t i = 0; i < n; ++i) {
    if (!state.alive[i] || model.fixed[i])
      continue;
    for (std::size_t w = 0; w < model.walls.size(); ++w) {
      Vec3 normal;
      if (wall_distance(model.walls[w], state.position[i], normal) <
          model.bounding_radius[i] + skin) {
        WallPair p;
        p.body = static_cast<std::uint32_t>(i);
        p.wall = static_cast<std::uint32_t>(w);
        next_walls.push_back(std::move(p));
      }
    }
  }
  const auto wall_key = [](const WallPair& p) { return (std::uint64_t{p.body} << 32) | p.wall; };
  carry_history(wall_pairs, wall_results, next_walls, wall_results, wall_key);
  wall_pairs = std::move(next_walls);

  rebuild_pair_lists();
  reference_position = state.position;
  rebuild_needed = false;
  ++statistics.broad_phase_rebuilds;
}

void Simulation::Impl::rebuild_pair_lists() {
  const std::size_t n = model.size();
  build_body_lists(body_pairs, n, pairs.size(), [&](std::size_t i) {
    return std::pair{pairs[i].a, pairs[i].b};
  });
  build_body_lists(body_walls, n, wall_pairs.size(), [&](std::size_t i) {
    return std::pair{wall_pairs[i].body, std::uint32_t{UINT32_MAX}};
  });
}

void Simulation::Impl::rebuild_bond_lists() {
  build_body_lists(body_bonds, model.size(), bonds.size(), [&](std::size_t i) {
    return std::pair{bonds[i].a, bonds[i].b};
  });
  bond_results.assign(bonds.size(), BondResult{});
}

}  // namespace burrow::dem
