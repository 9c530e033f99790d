#include "marker_watershed.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>

#include "burrow/error.h"
#include "parallel.h"

namespace burrow::segment::detail {

namespace {

constexpr std::uint32_t distance_cap = 65535;  // largest squared distance a uint16 holds
constexpr std::uint32_t unvisited = 0;
constexpr std::uint32_t visited = std::numeric_limits<std::uint32_t>::max();
constexpr std::uint32_t walking = visited - 1;  // on the plateau being walked
// A flood's label with this bit is a claim of the current wave: the rest indexes the claims.
constexpr std::uint32_t claimed = std::uint32_t{1} << 31;
constexpr std::size_t prefetch_distance = 8;  // queued voxels between a prefetch and its use
constexpr std::uint64_t report_every = std::uint64_t{1} << 20;  // voxels between progress reports

// The volume's 26 neighbour offsets, the 13 that come before a voxel in memory order first.
class Grid {
 public:
  explicit Grid(Index3 dims) : nx_(dims[0]), ny_(dims[1]), nz_(dims[2]) {
    int n = 0;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (dx == 0 && dy == 0 && dz == 0)
            continue;
          step_[static_cast<std::size_t>(n)] = {dx, dy, dz};
          offset_[static_cast<std::size_t>(n)] = (std::int64_t{dz} * ny_ + dy) * nx_ + dx;
          ++n;
        }
  }

  [[nodiscard]] std::uint64_t voxels() const { return std::uint64_t(nx_ * ny_ * nz_); }

  // Calls visit(q) for the neighbours [first, last) of voxel `p` at (i, j, k) that lie in
  // the volume: 0..13 precede it in memory order, 13..26 follow it.
  template <typename Visit>
  void neighbours(std::uint64_t p, std::int64_t i, std::int64_t j, std::int64_t k, int first,
                  int last, Visit&& visit) const {
    const bool interior = i > 0 && i + 1 < nx_ && j > 0 && j + 1 < ny_ && k > 0 && k + 1 < nz_;
    for (int n = first; n < last; ++n) {
      const auto& s = step_[static_cast<std::size_t>(n)];
      if (!interior && (!inside(i + s[0], nx_) || !inside(j + s[1], ny_) || !inside(k + s[2], nz_)))
        continue;
      visit(static_cast<std::uint64_t>(static_cast<std::int64_t>(p) +
                                       offset_[static_cast<std::size_t>(n)]));
    }
  }
  // Asks the cache for the rows of `p`'s neighbourhood in `a` and `b`.
  template <typename A, typename B>
  void prefetch_neighbourhood(std::uint64_t p, const A* a, const B* b) const {
    const std::int64_t last = nx_ * ny_ * nz_ - 1;
    for (const std::int64_t dz : {-nx_ * ny_, std::int64_t{0}, nx_ * ny_})
      for (const std::int64_t dy : {-nx_, std::int64_t{0}, nx_}) {
        const std::int64_t q =
            std::clamp<std::int64_t>(static_cast<std::int64_t>(p) + dz + dy - 1, 0, last);
        __builtin_prefetch(a + q);
        __builtin_prefetch(b + q);
      }
  }
  // The same for all 26 neighbours of `p`, its coordinates recovered from the index.
  template <typename Visit>
  void all_neighbours(std::uint64_t p, Visit&& visit) const {
    const auto index = static_cast<std::int64_t>(p);
    const std::int64_t row = index / nx_;
    neighbours(p, index - row * nx_, row % ny_, row / ny_, 0, 26, visit);
  }

 private:
  static bool inside(std::int64_t x, std::int64_t n) { return x >= 0 && x < n; }
  std::int64_t nx_, ny_, nz_;
  std::array<std::array<int, 3>, 26> step_{};
  std::array<std::int64_t, 26> offset_{};
};

// d[q] = min over p of f[p] + (q − p)², capped: the lower envelope of parabolas rooted at
// (p, f[p]) (Felzenszwalb and Huttenlocher 2012). Capped inputs stay exact after the cap:
// min(f_p, C) + b_p lies between min(f_p + b_p, C) and f_p + b_p.
struct LowerEnvelope {
  std::vector<std::int64_t> root;  // parabolas of the envelope
  std::vector<double> start;       // where each begins to be the lowest
  void run(std::uint32_t* f, std::int64_t n) {
    root.resize(static_cast<std::size_t>(n));
    start.resize(static_cast<std::size_t>(n) + 1);
    const auto value = [&](std::int64_t p) { return double(f[p]) + double(p) * double(p); };
    std::int64_t k = 0;
    root[0] = 0;
    start[0] = -std::numeric_limits<double>::infinity();
    start[1] = std::numeric_limits<double>::infinity();
    for (std::int64_t q = 1; q < n; ++q) {
      // start[0] is −∞, so this stops at k = 0 at the latest.
      double s = 0;
      for (;;) {
        const std::int64_t v = root[static_cast<std::size_t>(k)];
        s = (value(q) - value(v)) / double(2 * (q - v));
        if (s > start[static_cast<std::size_t>(k)])
          break;
        --k;
      }
      ++k;
      root[static_cast<std::size_t>(k)] = q;
      start[static_cast<std::size_t>(k)] = s;
      start[static_cast<std::size_t>(k) + 1] = std::numeric_limits<double>::infinity();
    }
    // Written back in place: every f[p] the envelope needs was read above.
    std::vector<std::uint32_t>& out = scratch;
    out.resize(static_cast<std::size_t>(n));
    k = 0;
    for (std::int64_t q = 0; q < n; ++q) {
      while (start[static_cast<std::size_t>(k) + 1] < double(q))
        ++k;
      const std::int64_t v = root[static_cast<std::size_t>(k)];
      const std::int64_t d = (q - v) * (q - v) + std::int64_t{f[v]};
      out[static_cast<std::size_t>(q)] =
          static_cast<std::uint32_t>(std::min<std::int64_t>(d, distance_cap));
    }
    std::copy(out.begin(), out.end(), f);
  }
  std::vector<std::uint32_t> scratch;
};

constexpr std::int64_t tile_width = 32;  // columns gathered at once: 64 bytes of uint16 a row

struct Tile {
  LowerEnvelope envelope;
  std::vector<std::uint32_t> column;
};

// The squared distance along x (two passes per row), then the envelopes along y and z over
// tiles of 32 neighbouring columns, so that every strided read takes a whole cache line.
void squared_distance_map(std::uint16_t* d2, Index3 dims, const Progress& progress) {
  const std::int64_t nx = dims[0], ny = dims[1], nz = dims[2];
  parallel::for_each(tbb::blocked_range<std::int64_t>(0, ny * nz), [&](const auto& rows) {
    for (std::int64_t r = rows.begin(); r < rows.end(); ++r) {
      std::uint16_t* row = d2 + r * nx;
      constexpr std::int64_t far = 256;  // 256² exceeds the cap
      std::int64_t run = far;
      for (std::int64_t i = 0; i < nx; ++i) {
        run = row[i] == 0 ? 0 : std::min(run + 1, far);
        row[i] = static_cast<std::uint16_t>(run);
      }
      run = far;
      for (std::int64_t i = nx - 1; i >= 0; --i) {
        run = row[i] == 0 ? 0 : std::min<std::int64_t>(run + 1, row[i]);
        row[i] = static_cast<std::uint16_t>(std::min<std::int64_t>(run * run, distance_cap));
      }
    }
  });
  progress.check_cancelled();
  tbb::enumerable_thread_specific<Tile> tiles;
  const std::int64_t chunks = (nx + tile_width - 1) / tile_width;
  // Along y (stride nx) for every slice, then along z (stride nx·ny) for every row.
  for (const bool along_z : {false, true}) {
    const std::int64_t n = along_z ? nz : ny, stride = along_z ? nx * ny : nx;
    const std::int64_t lines = along_z ? ny : nz, line_stride = along_z ? nx : nx * ny;
    parallel::for_each(tbb::blocked_range<std::int64_t>(0, lines * chunks), [&](const auto& range) {
      Tile& tile = tiles.local();
      tile.column.resize(static_cast<std::size_t>(n * tile_width));
      for (std::int64_t t = range.begin(); t < range.end(); ++t) {
        const std::int64_t i0 = (t % chunks) * tile_width, width = std::min(tile_width, nx - i0);
        std::uint16_t* base = d2 + (t / chunks) * line_stride + i0;
        for (std::int64_t c = 0; c < width; ++c) {
          std::uint32_t* f = tile.column.data() + c * n;
          for (std::int64_t q = 0; q < n; ++q)
            f[q] = base[q * stride + c];
        }
        for (std::int64_t c = 0; c < width; ++c) {
          std::uint32_t* f = tile.column.data() + c * n;
          // A constant column (all solid, or all pore) is its own envelope.
          if (std::any_of(f, f + n, [&](std::uint32_t v) { return v != f[0]; }))
            tile.envelope.run(f, n);
        }
        for (std::int64_t c = 0; c < width; ++c) {
          const std::uint32_t* f = tile.column.data() + c * n;
          for (std::int64_t q = 0; q < n; ++q)
            base[q * stride + c] = static_cast<std::uint16_t>(f[q]);
        }
      }
    });
    progress.check_cancelled();
  }
}

// The reconstruction by dilation of (distance − h) under the distance, on the solid only
// (Vincent 1993: a raster and an anti-raster scan, then a queue for what they missed).
void reconstruct(Watershed& w, const Grid& grid, const std::vector<float>& distance_of, float h,
                 const Progress& progress) {
  const std::int64_t nx = w.dims[0], ny = w.dims[1], nz = w.dims[2];
  const std::uint16_t* d2 = w.squared_distance.data();
  float* r = w.reconstruction.data();
  const std::uint64_t n = grid.voxels();
  constexpr float pore = -std::numeric_limits<float>::infinity();
  for (std::uint64_t p = 0; p < n; ++p)
    r[p] = d2[p] != 0 ? distance_of[d2[p]] - h : pore;
  std::uint64_t p = 0;
  for (std::int64_t k = 0; k < nz; ++k) {
    for (std::int64_t j = 0; j < ny; ++j)
      for (std::int64_t i = 0; i < nx; ++i, ++p) {
        if (d2[p] == 0)
          continue;
        float top = r[p];
        grid.neighbours(p, i, j, k, 0, 13, [&](std::uint64_t q) { top = std::max(top, r[q]); });
        r[p] = std::min(top, distance_of[d2[p]]);
      }
    progress.check_cancelled();
  }
  w.queue.clear();
  for (std::int64_t k = nz - 1; k >= 0; --k) {
    for (std::int64_t j = ny - 1; j >= 0; --j)
      for (std::int64_t i = nx - 1; i >= 0; --i) {
        --p;
        if (d2[p] == 0)
          continue;
        float top = r[p];
        grid.neighbours(p, i, j, k, 13, 26, [&](std::uint64_t q) { top = std::max(top, r[q]); });
        r[p] = std::min(top, distance_of[d2[p]]);
        bool raises = false;
        grid.neighbours(p, i, j, k, 13, 26, [&](std::uint64_t q) {
          raises = raises || (d2[q] != 0 && r[q] < r[p] && r[q] < distance_of[d2[q]]);
        });
        if (raises)
          w.queue.push_back(p);
      }
    progress.check_cancelled();
  }
  for (std::size_t head = 0; head < w.queue.size(); ++head) {
    const std::uint64_t from = w.queue[head];
    grid.all_neighbours(from, [&](std::uint64_t q) {
      const float limit = distance_of[d2[q]];
      if (d2[q] != 0 && r[q] < r[from] && r[q] != limit) {
        r[q] = std::min(r[from], limit);
        w.queue.push_back(q);
      }
    });
    if (head % report_every == 0)
      progress.check_cancelled();
  }
}

// Labels the regional maxima of the reconstruction on the solid (fully connected plateaus
// with no higher neighbour) 1, 2, … in the order of their first voxel; every other voxel 0.
// A voxel with a higher neighbour is in no maximum: marked first, in parallel, so that only
// the few plateaus without one are walked. A walk from an unmarked voxel meets the rest of
// its plateau, or an equal marked voxel, which rules it out.
std::size_t label_maxima(Watershed& w, const Grid& grid, const Progress& progress) {
  const std::uint16_t* d2 = w.squared_distance.data();
  const float* r = w.reconstruction.data();
  std::uint32_t* labels = w.labels.data();
  const std::uint64_t n = grid.voxels();
  const std::int64_t nx = w.dims[0], ny = w.dims[1], nz = w.dims[2];
  parallel::for_each(tbb::blocked_range<std::int64_t>(0, ny * nz), [&](const auto& rows) {
    for (std::int64_t row = rows.begin(); row < rows.end(); ++row) {
      const std::int64_t j = row % ny, k = row / ny;
      for (std::int64_t i = 0; i < nx; ++i) {
        const auto p = static_cast<std::uint64_t>(row * nx + i);
        bool higher = false;
        if (d2[p] != 0)
          grid.neighbours(p, i, j, k, 0, 26,
                          [&](std::uint64_t q) { higher = higher || r[q] > r[p]; });
        labels[p] = higher ? visited : unvisited;
      }
    }
  });
  progress.check_cancelled();
  std::vector<std::uint64_t>& plateau = w.queue;
  std::uint32_t markers = 0;
  for (std::uint64_t p = 0; p < n; ++p) {
    if (d2[p] == 0 || labels[p] != unvisited)
      continue;
    const float top = r[p];
    bool highest = true;
    plateau.clear();
    plateau.push_back(p);
    labels[p] = walking;
    for (std::size_t head = 0; head < plateau.size(); ++head) {
      grid.all_neighbours(plateau[head], [&](std::uint64_t q) {
        if (d2[q] == 0 || r[q] != top)
          return;
        if (labels[q] == unvisited) {
          labels[q] = walking;
          plateau.push_back(q);
        } else if (labels[q] == visited) {
          highest = false;  // marked for a higher neighbour
        }
      });
    }
    if (highest && markers + 1 == claimed)
      throw Error("more than 2^31 - 1 watershed markers in one block");
    if (highest)
      ++markers;
    for (std::uint64_t q : plateau)
      labels[q] = highest ? markers : visited;
    if (p % report_every == 0)
      progress.check_cancelled();
  }
  parallel::for_each(tbb::blocked_range<std::uint64_t>(0, n), [&](const auto& range) {
    for (std::uint64_t p = range.begin(); p < range.end(); ++p)
      labels[p] = labels[p] == visited ? unvisited : labels[p];
  });
  return markers;
}

// The order of two grains tied for a voxel: a hash of the voxel and the one reaching it, in
// the scan's indices, so that neither the lower label nor the grain first in memory order
// wins every tie (that shifted the boundaries between grains one way, along z: the tiny
// scan's median centroid error read 0.112 voxel against 0.082 with the hash), and every
// block breaks a tie as the whole scan does.
std::uint64_t tie_rank(std::uint64_t from, std::uint64_t voxel) {
  std::uint64_t x = from * 0x9e3779b97f4a7c15ULL ^ voxel;
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  return x;
}

// Floods the solid from the labelled markers, deepest level (largest squared distance)
// first; a voxel reached from a deeper level than its own joins that level's queue.
//
// Each level floods in waves: the voxels it holds when its turn comes, then those they reach
// at this level, then those these reach, … so that every grain's front advances one voxel a
// wave. A voxel reached in one wave by two grains joins the one whose reaching voxel lies
// deeper, a tie of depths going by tie_rank (hashed only when there is a tie): which grain's
// voxel comes first in the wave does not matter.
// So each wave can run in memory order — a level's voxels were queued from every grain of
// the block in turn, and flooding them in that order missed the cache on nearly every
// neighbour (twice the time on the demo scan).
void flood(Watershed& w, const Grid& grid, Progress& progress) {
  const std::uint16_t* d2 = w.squared_distance.data();
  std::uint32_t* labels = w.labels.data();
  const std::uint64_t n = grid.voxels();
  const std::uint16_t deepest = *std::max_element(d2, d2 + n);
  auto& levels = w.levels;
  levels.resize(std::size_t{deepest} + 1);
  for (auto& level : levels)
    level.clear();
  // The markers' voxels start the flood at their own levels.
  for (std::uint64_t p = 0; p < n; ++p)
    if (labels[p] != unvisited)
      levels[d2[p]].push_back(p);
  using Claim = Watershed::FloodClaim;
  std::vector<Claim>& claims = w.claims;
  std::uint64_t flooded = 0;
  for (std::int64_t level = deepest; level >= 1; --level) {
    auto& queue = levels[static_cast<std::size_t>(level)];
    for (std::size_t head = 0; head < queue.size();) {
      const std::size_t wave_end = queue.size();
      std::sort(queue.begin() + static_cast<std::ptrdiff_t>(head),
                queue.begin() + static_cast<std::ptrdiff_t>(wave_end));
      claims.clear();
      for (; head < wave_end; ++head) {
        // The neighbourhood of a voxel a few places ahead is fetched while this one floods.
        if (head + prefetch_distance < wave_end)
          grid.prefetch_neighbourhood(queue[head + prefetch_distance], d2, labels);
        const std::uint64_t p = queue[head];
        const std::uint32_t label = labels[p];
        const std::uint16_t depth = d2[p];
        grid.all_neighbours(p, [&](std::uint64_t q) {
          if (d2[q] == 0)
            return;
          const std::uint32_t held = labels[q];
          if (held == unvisited) {
            labels[q] = claimed | static_cast<std::uint32_t>(claims.size());
            claims.push_back({q, label, depth, p});
          } else if ((held & claimed) != 0) {
            Claim& c = claims[held & ~claimed];
            const std::uint64_t voxel = w.first_voxel + q;
            if (depth > c.depth ||
                (depth == c.depth &&
                 tie_rank(w.first_voxel + p, voxel) < tie_rank(w.first_voxel + c.from, voxel)))
              c.label = label, c.depth = depth, c.from = p;
          }
        });
        if (++flooded % report_every == 0) {
          progress.update(0.5 + 0.5 * double(deepest - level) / double(deepest));
          progress.check_cancelled();
        }
      }
      if (claims.size() >= claimed)
        throw Error("more than 2^31 voxels reached in one wave of the watershed");
      for (const Claim& c : claims) {
        labels[c.voxel] = c.label;
        levels[std::min(d2[c.voxel], static_cast<std::uint16_t>(level))].push_back(c.voxel);
      }
    }
    std::vector<std::uint64_t>().swap(queue);  // a level's voxels are not needed again
  }
}

}  // namespace

std::span<std::uint16_t> Watershed::solid_mask(Index3 size) {
  assert(size[0] > 0 && size[1] > 0 && size[2] > 0);
  dims = size;
  squared_distance.resize(static_cast<std::size_t>(size[0] * size[1] * size[2]));
  return squared_distance;
}

void marker_watershed(Watershed& w, double h_voxels, Progress progress, std::size_t min_markers) {
  const Grid grid(w.dims);
  assert(w.squared_distance.size() == grid.voxels());
  progress.begin_step("distance map");
  squared_distance_map(w.squared_distance.data(), w.dims, progress);
  progress.update(0.2);

  progress.begin_step("h-maxima markers");
  std::vector<float> distance_of(std::size_t{distance_cap} + 1);
  for (std::size_t s = 0; s < distance_of.size(); ++s)
    distance_of[s] = std::sqrt(static_cast<float>(s));
  w.reconstruction.resize(w.squared_distance.size());
  reconstruct(w, grid, distance_of, static_cast<float>(h_voxels), progress);
  progress.update(0.4);
  w.labels.resize(w.squared_distance.size());
  w.markers = label_maxima(w, grid, progress);
  progress.update(0.5);
  if (w.markers < min_markers) {
    w.labels.clear();
    return;
  }
  progress.begin_step("watershed");
  flood(w, grid, progress);
  progress.update(1.0);
}

}  // namespace burrow::segment::detail
