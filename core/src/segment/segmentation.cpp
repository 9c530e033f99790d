// Segmentation: grey peaks, the container mask, and the block-wise watershed of a scan.

#include "burrow/segment/segmentation.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "burrow/error.h"
#include "burrow/io/scan_slabs.h"
#include "burrow/segment/label_statistics.h"
#include "container_test.h"
#include "marker_watershed.h"
#include "parallel.h"

namespace burrow::segment {

namespace {

// The grey-value range of the scan; refuses NaN, infinities and a single value.
std::pair<double, double> grey_range(const Volume& scan) {
  const io::ValueRange range = io::value_range(scan);
  if (range.first_non_finite < static_cast<std::size_t>(scan.voxel_count())) {
    throw FileError("'" + scan.source_path + "': the scan contains NaN or infinite values (voxel " +
                    std::to_string(range.first_non_finite) + "); expected finite grey values");
  }
  if (!(range.hi > range.lo)) {
    throw FileError("'" + scan.source_path + "': the scan has a single grey value (" +
                    std::to_string(range.lo) + "); expected pores and grains");
  }
  return {range.lo, range.hi};
}

// The two peaks of a histogram of `bins` bins over [lo, hi] (see find_grey_peaks).
GreyPeaks peaks_of_histogram(std::vector<double> histogram, double lo, double hi,
                             const std::string& source) {
  const int bins = static_cast<int>(histogram.size());
  double counted = 0;
  for (double h : histogram)
    counted += h;
  // Ignore the darkest 2 % of voxels (air, outside a container), then smooth.
  double cumulative = 0;
  for (auto& h : histogram) {
    cumulative += h;
    if (cumulative > 0.02 * counted)
      break;
    h = 0;
  }
  std::vector<double> smooth(static_cast<std::size_t>(bins), 0);
  for (int b = 0; b < bins; ++b)
    for (int k = -6; k <= 6; ++k)
      smooth[static_cast<std::size_t>(b)] +=
          histogram[static_cast<std::size_t>(std::clamp(b + k, 0, bins - 1))];
  const auto first =
      static_cast<int>(std::max_element(smooth.begin(), smooth.end()) - smooth.begin());
  int second = -1;
  for (int b = 0; b < bins; ++b) {
    if (std::abs(b - first) < bins / 5)
      continue;
    const bool local_max = (b == 0 || smooth[static_cast<std::size_t>(b)] >=
                                          smooth[static_cast<std::size_t>(b - 1)]) &&
                           (b == bins - 1 || smooth[static_cast<std::size_t>(b)] >=
                                                 smooth[static_cast<std::size_t>(b + 1)]);
    if (local_max && (second < 0 || smooth[static_cast<std::size_t>(b)] >
                                        smooth[static_cast<std::size_t>(second)]))
      second = b;
  }
  // The two must be separated by a clear valley, or the "second peak" is just noise.
  bool separated = second >= 0 && smooth[static_cast<std::size_t>(second)] > 0;
  if (separated) {
    const auto [a, b] = std::minmax(first, second);
    const double valley = *std::min_element(smooth.begin() + a, smooth.begin() + b + 1);
    separated = valley < 0.7 * std::min(smooth[static_cast<std::size_t>(first)],
                                        smooth[static_cast<std::size_t>(second)]);
  }
  if (!separated) {
    throw FileError("'" + source +
                    "': the grey-value histogram has one peak; expected a pore and a solid peak "
                    "(a scan with no grains, or all solid?)");
  }
  const auto grey = [&](int b) { return lo + (double(b) + 0.5) / bins * (hi - lo); };
  return {grey(std::min(first, second)), grey(std::max(first, second))};
}

constexpr int histogram_bins = 512;

int histogram_bin(double value, double lo, double hi) {
  return std::min(histogram_bins - 1, static_cast<int>((value - lo) / (hi - lo) * histogram_bins));
}

// The slices of one block: it owns [own_begin, own_end) and reads [read_begin, read_end).
struct Block {
  std::int64_t own_begin = 0, own_end = 0;
  std::int64_t read_begin = 0, read_end = 0;
};

// How many slices of `dims` the watershed's working set of `memory_gb` holds: the squared
// distance, the h-maxima reconstruction and the labels (detail::Watershed; measured in
// docs/performance.md).
double block_memory_slices(Index3 dims, double memory_gb) {
  return memory_gb * 1e9 / (detail::Watershed::bytes_per_voxel * double(dims[0] * dims[1]));
}

struct BlockPlan {
  std::vector<Block> blocks;
  std::size_t parallel = 1;  ///< blocks whose watersheds run at once
};

// Blocks as `block_slices` says, or else as tall as the memory allows for `parallel_blocks`
// of them at once (fewer at once when that leaves no room for the overlaps). A scan that fits
// is still split for the cores when every part owns at least four overlaps of slices, so that
// the slices read twice cost less than the second core gives.
BlockPlan plan_blocks(const Volume& scan, const SegmentationParameters& s) {
  const std::int64_t nx = scan.dims[0], ny = scan.dims[1], nz = scan.dims[2];
  const std::int64_t overlap = s.block_overlap_voxels;
  BlockPlan plan;
  plan.parallel = static_cast<std::size_t>(std::max<std::int64_t>(1, s.parallel_blocks));
  std::int64_t own = s.block_slices;
  if (own == 0) {
    const double slices = block_memory_slices(scan.dims, s.block_memory_gb);
    const auto parallel = static_cast<std::int64_t>(plan.parallel);
    const std::int64_t part = (nz + parallel - 1) / parallel;
    if (slices >= double(nz) && (parallel == 1 || part < 4 * overlap)) {
      own = nz;
    } else if (slices >= double(parallel * (part + 2 * overlap))) {
      own = part;
    } else {
      const std::int64_t least = std::max<std::int64_t>(1, overlap / 2);
      for (; plan.parallel >= 1; --plan.parallel) {
        own = static_cast<std::int64_t>(slices / double(plan.parallel)) - 2 * overlap;
        if (own >= least)
          break;
      }
      if (plan.parallel == 0) {
        throw ParameterError(
            "segmentation.block_memory_gb = " + std::to_string(s.block_memory_gb) + " GB holds " +
            std::to_string(static_cast<std::int64_t>(slices)) + " slices of " + std::to_string(nx) +
            "x" + std::to_string(ny) + " voxels, too few for blocks with an overlap of " +
            std::to_string(overlap) + " slices on each side; expected room for at least " +
            std::to_string(2 * overlap + least) + " slices");
      }
    }
  }
  for (std::int64_t k = 0; k < nz; k += own) {
    Block b;
    b.own_begin = k;
    b.own_end = std::min(nz, k + own);
    b.read_begin = std::max<std::int64_t>(0, k - overlap);
    b.read_end = std::min(nz, b.own_end + overlap);
    plan.blocks.push_back(b);
  }
  plan.parallel = std::min(plan.parallel, plan.blocks.size());
  return plan;
}

struct Claim {
  std::uint32_t grains = 0;     ///< grains the block owns, copied into the labels
  std::int64_t grow_below = 0;  ///< slices more to read below before the grains can be kept
  std::int64_t grow_above = 0;  ///< … and above
  std::int64_t tallest_lowest = 0, tallest_highest = -1;  ///< slices of the tallest owned grain
};

// Copies into `labels` the grains a block owns: those whose mean voxel slice lies in the
// slices it owns, numbered next_label, next_label + 1, … in the order of their markers.
//
// The labels of a grain depend on its neighbours: their voxels, and their markers, which a
// neighbour cut by the edge of what the block read may lose. So the owned grains must stay
// half the tallest owned grain's height (plus two slices) away from both edges, and a
// neighbour on the far side then keeps its middle, where its marker is. When they do not,
// nothing is copied and the claim says how many slices more to read on each side.
// Counts voxels another block had already claimed in `conflicts`.
Claim claim_owned_grains(const std::uint32_t* local, std::size_t markers, const Block& block,
                         Index3 dims, std::uint32_t next_label, std::uint32_t* labels,
                         std::size_t& conflicts) {
  const auto slice = static_cast<std::size_t>(dims[0] * dims[1]);
  const std::int64_t slices = block.read_end - block.read_begin;
  constexpr std::int64_t unseen = std::numeric_limits<std::int64_t>::max();
  std::vector<std::int64_t> lowest(markers + 1, unseen), highest(markers + 1, -1);
  std::vector<std::int64_t> count(markers + 1, 0), sum_z(markers + 1, 0);
  for (std::int64_t k = 0; k < slices; ++k) {
    const std::uint32_t* row = local + static_cast<std::size_t>(k) * slice;
    const std::int64_t z = block.read_begin + k;
    for (std::size_t i = 0; i < slice; ++i) {
      const std::uint32_t label = row[i];
      if (label == 0)
        continue;
      lowest[label] = std::min(lowest[label], z);
      highest[label] = z;
      count[label] += 1;
      sum_z[label] += z;
    }
  }
  Claim claim;
  std::vector<std::uint32_t> global(markers + 1, 0);
  std::int64_t owned_lowest = unseen, owned_highest = -1, tallest = 0;
  for (std::size_t label = 1; label <= markers; ++label) {
    if (count[label] == 0)
      continue;
    const std::int64_t middle = sum_z[label] / count[label];
    if (middle < block.own_begin || middle >= block.own_end)
      continue;
    owned_lowest = std::min(owned_lowest, lowest[label]);
    owned_highest = std::max(owned_highest, highest[label]);
    if (highest[label] - lowest[label] + 1 > tallest) {
      tallest = highest[label] - lowest[label] + 1;
      claim.tallest_lowest = lowest[label], claim.tallest_highest = highest[label];
    }
    global[label] = next_label + claim.grains++;
  }
  if (claim.grains == 0)
    return claim;
  const std::int64_t margin = tallest / 2 + 2;
  if (block.read_begin > 0)
    claim.grow_below = std::max<std::int64_t>(0, margin - (owned_lowest - block.read_begin));
  if (block.read_end < dims[2])
    claim.grow_above = std::max<std::int64_t>(0, margin - (block.read_end - 1 - owned_highest));
  if (claim.grow_below > 0 || claim.grow_above > 0)
    return claim;
  const std::size_t offset = static_cast<std::size_t>(block.read_begin) * slice;
  const std::size_t n = static_cast<std::size_t>(slices) * slice;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t label = global[local[i]];
    if (label == 0)
      continue;
    std::uint32_t& out = labels[offset + i];
    if (out == 0)
      out = label;
    else
      ++conflicts;
  }
  return claim;
}

// Removes labels under `min_voxels` and renumbers the rest 1..n by decreasing size, ties by
// their first voxel in memory order, so the numbering depends only on the label image.
std::size_t relabel_by_size(std::uint32_t* labels, std::size_t n, std::size_t count,
                            std::int64_t min_voxels, std::size_t& kept) {
  std::vector<std::uint64_t> size(count + 1, 0);
  std::vector<std::size_t> first(count + 1, n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t label = labels[i];
    if (label == 0)
      continue;
    if (size[label]++ == 0)
      first[label] = i;
  }
  std::vector<std::uint32_t> order;
  std::size_t specks = 0;
  for (std::uint32_t label = 1; label <= count; ++label) {
    if (size[label] >= static_cast<std::uint64_t>(min_voxels))
      order.push_back(label);
    else if (size[label] > 0)
      ++specks;
  }
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return size[a] != size[b] ? size[a] > size[b] : first[a] < first[b];
  });
  std::vector<std::uint32_t> renumber(count + 1, 0);
  for (std::size_t r = 0; r < order.size(); ++r)
    renumber[order[r]] = static_cast<std::uint32_t>(r + 1);
  for (std::size_t i = 0; i < n; ++i)
    labels[i] = renumber[labels[i]];
  kept = order.size();
  return specks;
}

}  // namespace

std::vector<std::uint8_t> container_mask(const Volume& scan, const Container& c, double margin) {
  std::vector<std::uint8_t> inside(static_cast<std::size_t>(scan.voxel_count()), 0);
  const ContainerTest test(scan, c, margin);
  const std::int64_t nx = scan.dims[0], ny = scan.dims[1], nz = scan.dims[2];
  std::size_t index = 0;
  for (std::int64_t k = 0; k < nz; ++k)
    for (std::int64_t j = 0; j < ny; ++j)
      for (std::int64_t i = 0; i < nx; ++i)
        inside[index++] = test.inside(i, j, k) ? 1 : 0;
  return inside;
}

GreyPeaks find_grey_peaks(const Volume& scan, const Container& container) {
  const auto grey = grey_range(scan);
  const double lo = grey.first, hi = grey.second;
  const ContainerTest inside(scan, container, scan.spacing[0]);
  const std::int64_t nx = scan.dims[0], ny = scan.dims[1];
  std::vector<double> histogram(histogram_bins, 0);
  io::for_each_slab(
      scan, io::pass_slab_slices(scan),
      [&](const io::SlabView& slab, std::int64_t z_begin, std::int64_t z_end) {
        std::size_t index = slab.first;
        for (std::int64_t k = z_begin; k < z_end; ++k)
          for (std::int64_t j = 0; j < ny; ++j)
            for (std::int64_t i = 0; i < nx; ++i, ++index)
              if (inside.inside(i, j, k))
                histogram[static_cast<std::size_t>(histogram_bin(slab.value(index), lo, hi))] += 1;
      });
  return peaks_of_histogram(std::move(histogram), lo, hi, scan.source_path);
}

SegmentationResult segment_scan(const Volume& scan, const Parameters& p, const Container& container,
                                Progress progress) {
  for (double s : scan.spacing) {
    if (!(s > 0) || !std::isfinite(s)) {
      throw FileError("'" + scan.source_path + "': voxel size " + std::to_string(s * 1e3) +
                      " mm; expected a positive size");
    }
  }
  SegmentationResult result;
  progress.begin_step("normalising grey values");
  result.peaks = find_grey_peaks(scan, container);
  const ContainerTest inside(scan, container, scan.spacing[0]);
  const std::int64_t nx = scan.dims[0], ny = scan.dims[1], nz = scan.dims[2];
  const double scale = (p.normalisation.solid_grey - p.normalisation.pore_grey) /
                       (result.peaks.solid - result.peaks.pore);
  const double threshold = 0.5 * (p.normalisation.pore_grey + p.normalisation.solid_grey);
  const double half_pore = p.normalisation.pore_grey / 2;
  const auto normalised = [&](double grey) {
    return p.normalisation.pore_grey + (grey - result.peaks.pore) * scale;
  };
  progress.check_cancelled();

  const BlockPlan plan = plan_blocks(scan, p.segmentation);
  const std::vector<Block>& blocks = plan.blocks;
  result.blocks = blocks.size();
  result.labels = Volume::allocate(scan.dims, scan.spacing, VoxelType::uint32);
  result.labels.origin = scan.origin;
  std::uint32_t* labels = result.labels.as<std::uint32_t>().data();
  const auto slice = static_cast<std::size_t>(nx * ny);
  std::size_t solid_voxels = 0, bright_voxels = 0, claimed = 0;
  const double watershed_share = 0.88;
  // The solid mask of a block into its watershed's buffers; the solid and bright voxels of the
  // slices it owns (for the solid fraction).
  struct Counts {
    std::size_t solid = 0, bright = 0;
  };
  const auto fill_mask = [&](detail::Watershed& w, const Block& block) {
    const std::span<std::uint16_t> mask = w.solid_mask({nx, ny, block.read_end - block.read_begin});
    w.first_voxel = static_cast<std::uint64_t>(block.read_begin) * slice;
    Counts counts;
    // A streamed scan is read a few slices at a time, not a whole block's worth.
    io::ScanSlabs slabs(scan);
    const std::int64_t chunk = io::pass_slab_slices(scan);
    std::size_t local = 0;
    for (std::int64_t z = block.read_begin; z < block.read_end; z += chunk) {
      const std::int64_t z_end = std::min(block.read_end, z + chunk);
      const io::SlabView voxels = slabs.slices(z, z_end);
      std::size_t index = voxels.first;
      for (std::int64_t k = z; k < z_end; ++k) {
        const bool owned = k >= block.own_begin && k < block.own_end;
        for (std::int64_t j = 0; j < ny; ++j) {
          for (std::int64_t i = 0; i < nx; ++i, ++index, ++local) {
            const double grey = normalised(voxels.value(index));
            mask[local] = grey > threshold && inside.inside(i, j, k) ? 1 : 0;
            if (owned) {
              counts.solid += mask[local];
              counts.bright += grey > half_pore ? 1 : 0;
            }
          }
        }
      }
    }
    return counts;
  };
  // One watershed's buffers for each block that runs at once, kept for the blocks after.
  std::vector<detail::Watershed> watersheds(plan.parallel);
  std::vector<Counts> counts(plan.parallel);
  for (std::size_t first = 0; first < blocks.size(); first += plan.parallel) {
    const std::size_t batch = std::min(plan.parallel, blocks.size() - first);
    Progress batch_progress =
        progress.sub_range(watershed_share * double(first) / double(blocks.size()),
                           watershed_share * double(first + batch) / double(blocks.size()));
    if (blocks.size() > 1) {
      batch_progress.begin_step(
          batch == 1 ? "block " + std::to_string(first + 1) + " of " + std::to_string(blocks.size())
                     : "blocks " + std::to_string(first + 1) + "-" + std::to_string(first + batch) +
                           " of " + std::to_string(blocks.size()));
    }
    parallel::for_each(std::size_t{0}, batch, [&](std::size_t t) {
      counts[t] = fill_mask(watersheds[t], blocks[first + t]);
    });
    batch_progress.check_cancelled();
    // The first block reports; the others only listen for a cancel (the sink is not called
    // from two threads).
    parallel::for_each(std::size_t{0}, batch, [&](std::size_t t) {
      detail::marker_watershed(watersheds[t], p.segmentation.h_maxima_voxels,
                               t == 0 ? batch_progress : Progress(nullptr, progress.token()));
    });
    // Claimed in block order, so that the numbering is that of blocks run one by one.
    for (std::size_t t = 0; t < batch; ++t) {
      const std::size_t b = first + t;
      Block block = blocks[b];
      detail::Watershed& watershed = watersheds[t];
      for (;;) {
        if (claimed + watershed.markers >= std::numeric_limits<std::uint32_t>::max())
          throw FileError("'" + scan.source_path + "': more than 2^32 grains");
        const Claim claim = claim_owned_grains(watershed.labels.data(), watershed.markers, block,
                                               scan.dims, static_cast<std::uint32_t>(claimed + 1),
                                               labels, result.block_conflict_voxels);
        if (claim.grow_below == 0 && claim.grow_above == 0) {
          claimed += claim.grains;
          solid_voxels += counts[t].solid, bright_voxels += counts[t].bright;
          break;
        }
        // A grain taller than the overlap allows (or a long label, such as grains cut by the
        // scan's sides): read further and run the block again, so that the labels stay those
        // of the whole volume.
        ++result.block_reruns;
        block.read_begin = std::max<std::int64_t>(0, block.read_begin - claim.grow_below);
        block.read_end = std::min(nz, block.read_end + claim.grow_above);
        // With the memory to bound (block_slices = 0), a label so tall that its block would
        // need more than twice that memory is not a grain: refuse it rather than exhaust the
        // machine.
        if (p.segmentation.block_slices == 0 &&
            double(block.read_end - block.read_begin) >
                2 * block_memory_slices(scan.dims, p.segmentation.block_memory_gb)) {
          throw ParameterError(
              "'" + scan.source_path + "': a label spanning slices " +
              std::to_string(claim.tallest_lowest) + "-" + std::to_string(claim.tallest_highest) +
              " needs blocks of " + std::to_string(block.read_end - block.read_begin) +
              " slices, more than twice what segmentation.block_memory_gb = " +
              std::to_string(p.segmentation.block_memory_gb) +
              " GB holds; expected grains shorter than segmentation.block_overlap_voxels (is "
              "the container wall in the scan? give --container or --detect-container), or "
              "raise segmentation.block_memory_gb");
        }
        batch_progress.begin_step("block " + std::to_string(b + 1) + " again, taller");
        counts[t] = fill_mask(watershed, block);
        detail::marker_watershed(watershed, p.segmentation.h_maxima_voxels, batch_progress);
      }
    }
  }
  if (solid_voxels == 0) {
    throw FileError("'" + scan.source_path +
                    "': no solid voxels after normalisation; no grains to segment");
  }
  result.markers = claimed;
  result.solid_fraction = bright_voxels > 0 ? double(solid_voxels) / double(bright_voxels) : 0;

  progress.sub_range(watershed_share, 0.9).begin_step("removing specks");
  std::size_t kept = 0;
  result.specks_removed = relabel_by_size(labels, static_cast<std::size_t>(scan.voxel_count()),
                                          claimed, p.segmentation.min_grain_voxels, kept);
  progress.check_cancelled();
  result.grains = measure_labels(result.labels, p.dem.density, progress.sub_range(0.9, 1.0));
  return result;
}

}  // namespace burrow::segment
