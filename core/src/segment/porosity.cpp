#include "burrow/segment/porosity.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "burrow/error.h"

namespace burrow::segment {

PorosityField measure_porosity(const Volume& scan, const GreyPeaks& peaks,
                               const Container& container, double window_m, Progress progress) {
  if (!(window_m > 0) || !std::isfinite(window_m))
    throw ParameterError("porosity: window of " + std::to_string(window_m * 1e3) +
                         " mm; expected a positive size (segmentation.porosity_window_mm)");
  if (!(peaks.solid > peaks.pore))
    throw ParameterError("porosity: solid peak " + std::to_string(peaks.solid) +
                         " not above the pore peak " + std::to_string(peaks.pore));
  progress.begin_step("porosity");
  const Index3& n = scan.dims;
  const auto plane = static_cast<std::size_t>(n[0] * n[1]);
  std::vector<std::uint8_t> inside;
  if (container.defined())
    inside = container_mask(scan, container, scan.spacing[0]);
  const double range = peaks.solid - peaks.pore;
  // Not clamped voxel by voxel: noise beyond the peaks would then bias every mean; the
  // windows are clamped instead.
  const auto pore_of = [&](std::size_t i) { return (peaks.solid - scan.value(i)) / range; };
  const auto counted = [&](std::size_t i) { return inside.empty() || inside[i] != 0; };

  // The sand's surface: per slice, the solid fraction of the counted voxels; the highest
  // slice that holds at least half the median fraction of the slices below it.
  std::vector<double> solid_fraction(static_cast<std::size_t>(n[2]), 0);
  tbb::parallel_for(std::int64_t{0}, n[2], [&](std::int64_t k) {
    double solid = 0;
    std::size_t voxels = 0;
    for (std::size_t i = static_cast<std::size_t>(k) * plane;
         i < static_cast<std::size_t>(k + 1) * plane; ++i)
      if (counted(i)) {
        solid += 1 - pore_of(i);
        ++voxels;
      }
    solid_fraction[static_cast<std::size_t>(k)] = voxels > 0 ? solid / double(voxels) : 0;
  });
  progress.update(0.4);
  std::vector<double> sorted(solid_fraction);
  std::sort(sorted.begin(), sorted.end());
  // The median over the slices that hold sand at all (a scan may have air above and below).
  const auto first = std::find_if(sorted.begin(), sorted.end(), [](double f) { return f > 0.05; });
  if (first == sorted.end())
    throw FileError("'" + scan.source_path +
                    "': no slice is more than 5 % solid; no sand to measure");
  const double median = *(first + (sorted.end() - first) / 2);
  std::int64_t top = -1;
  for (std::int64_t k = 0; k < n[2]; ++k)
    if (solid_fraction[static_cast<std::size_t>(k)] >= 0.5 * median)
      top = k;

  PorosityField f;
  f.window = window_m;
  f.sand_top_z = scan.origin[2] + (double(top) + 0.5) * scan.spacing[2];
  // Windows of whole voxels (at least one), tiling the scan from voxel 0.
  Index3 w{};
  for (int a = 0; a < 3; ++a) {
    w[a] = std::max<std::int64_t>(1, std::llround(window_m / scan.spacing[a]));
    f.step[a] = double(w[a]) * scan.spacing[a];
    f.dims[a] = (n[a] + w[a] - 1) / w[a];
    f.origin[a] = scan.origin[a] + 0.5 * double(w[a] - 1) * scan.spacing[a];
  }
  f.porosity.assign(static_cast<std::size_t>(f.dims[0] * f.dims[1] * f.dims[2]),
                    std::numeric_limits<float>::quiet_NaN());
  std::vector<double> slab_pore(static_cast<std::size_t>(f.dims[2]), 0);
  std::vector<std::size_t> slab_voxels(static_cast<std::size_t>(f.dims[2]), 0);
  tbb::parallel_for(std::int64_t{0}, f.dims[2], [&](std::int64_t wk) {
    for (std::int64_t wj = 0; wj < f.dims[1]; ++wj)
      for (std::int64_t wi = 0; wi < f.dims[0]; ++wi) {
        double pore = 0;
        std::size_t voxels = 0, all = 0;
        for (std::int64_t k = wk * w[2]; k < std::min(n[2], (wk + 1) * w[2]); ++k)
          for (std::int64_t j = wj * w[1]; j < std::min(n[1], (wj + 1) * w[1]); ++j)
            for (std::int64_t i = wi * w[0]; i < std::min(n[0], (wi + 1) * w[0]); ++i) {
              ++all;
              const auto v = static_cast<std::size_t>(i) + static_cast<std::size_t>(j * n[0]) +
                             static_cast<std::size_t>(k) * plane;
              if (k > top || !counted(v))
                continue;
              pore += pore_of(v);
              ++voxels;
            }
        slab_pore[static_cast<std::size_t>(wk)] += pore;
        slab_voxels[static_cast<std::size_t>(wk)] += voxels;
        if (2 * voxels >= all && voxels > 0)
          f.porosity[static_cast<std::size_t>(wi + f.dims[0] * (wj + f.dims[1] * wk))] =
              static_cast<float>(std::clamp(pore / double(voxels), 0.0, 1.0));
      }
  });
  double pore = 0;
  std::size_t voxels = 0;
  for (std::size_t k = 0; k < slab_pore.size(); ++k) {  // in slab order: deterministic
    pore += slab_pore[k];
    voxels += slab_voxels[k];
  }
  f.bulk = voxels > 0 ? std::clamp(pore / double(voxels), 0.0, 1.0)
                      : std::numeric_limits<double>::quiet_NaN();
  progress.update(1);
  return f;
}

}  // namespace burrow::segment
