// The ITK part of segmentation, kept in this one translation unit (ITK headers are heavy).

#include "burrow/segment/segmentation.h"

#include <itkConnectedComponentImageFilter.h>
#include <itkHMaximaImageFilter.h>
#include <itkImage.h>
#include <itkMorphologicalWatershedFromMarkersImageFilter.h>
#include <itkRegionalMaximaImageFilter.h>
#include <itkRelabelComponentImageFilter.h>
#include <itkSignedMaurerDistanceMapImageFilter.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "burrow/error.h"
#include "burrow/segment/label_statistics.h"

namespace burrow::segment {

namespace {

using FloatImage = itk::Image<float, 3>;
using MaskImage = itk::Image<std::uint8_t, 3>;
using LabelImage = itk::Image<std::uint32_t, 3>;

template <typename Image>
typename Image::Pointer make_image(const Volume& like) {
  auto image = Image::New();
  typename Image::RegionType region;
  typename Image::SizeType size;
  for (int d = 0; d < 3; ++d)
    size[static_cast<unsigned>(d)] = static_cast<itk::SizeValueType>(like.dims[d]);
  region.SetSize(size);
  image->SetRegions(region);
  // Voxel units throughout: h-maxima depth and distances are in voxels.
  image->Allocate();
  return image;
}

// Reports an ITK filter's progress into ours and stops it when cancelled.
class ProgressBridge : public itk::Command {
 public:
  using Self = ProgressBridge;
  using Pointer = itk::SmartPointer<Self>;
  itkNewMacro(Self) void bind(Progress* progress) { progress_ = progress; }
  void Execute(itk::Object* caller, const itk::EventObject& event) override {
    Execute(static_cast<const itk::Object*>(caller), event);
  }
  void Execute(const itk::Object* caller, const itk::EventObject&) override {
    const auto* process = dynamic_cast<const itk::ProcessObject*>(caller);
    if (process == nullptr || progress_ == nullptr)
      return;
    progress_->update(process->GetProgress());
    if (progress_->cancelled())
      const_cast<itk::ProcessObject*>(process)->AbortGenerateDataOn();
  }

 private:
  Progress* progress_ = nullptr;
};

template <typename Filter>
void run(Filter* filter, Progress progress, const char* step) {
  progress.begin_step(step);
  auto bridge = ProgressBridge::New();
  bridge->bind(&progress);
  filter->AddObserver(itk::ProgressEvent(), bridge);
  try {
    filter->Update();
  } catch (const itk::ProcessAborted&) {
    throw Cancelled();
  }
  progress.check_cancelled();
}

}  // namespace

std::vector<std::uint8_t> container_mask(const Volume& scan, const Container& c, double margin) {
  std::vector<std::uint8_t> inside(static_cast<std::size_t>(scan.voxel_count()), 0);
  const auto [nx, ny, nz] = scan.dims;
  for (std::int64_t k = 0; k < nz; ++k) {
    const double z = scan.origin[2] + double(k) * scan.spacing[2] - c.axis_center[2];
    if (z < margin || z > c.height - margin)
      continue;
    const double R = c.bottom_radius + (c.top_radius - c.bottom_radius) * z / c.height - margin;
    for (std::int64_t j = 0; j < ny; ++j) {
      const double y = scan.origin[1] + double(j) * scan.spacing[1] - c.axis_center[1];
      for (std::int64_t i = 0; i < nx; ++i) {
        const double x = scan.origin[0] + double(i) * scan.spacing[0] - c.axis_center[0];
        inside[static_cast<std::size_t>((k * ny + j) * nx + i)] = x * x + y * y < R * R ? 1 : 0;
      }
    }
  }
  return inside;
}

GreyPeaks find_grey_peaks(const Volume& scan, const std::vector<std::uint8_t>* inside) {
  if (!scan.in_memory())
    throw FileError("'" + scan.source_path + "': the scan is not in memory");
  const auto n = static_cast<std::size_t>(scan.voxel_count());
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t i = 0; i < n; ++i) {
    const double v = scan.value(i);
    if (!std::isfinite(v)) {
      throw FileError("'" + scan.source_path +
                      "': the scan contains NaN or infinite values (voxel " + std::to_string(i) +
                      "); expected finite grey values");
    }
    lo = std::min(lo, v), hi = std::max(hi, v);
  }
  if (!(hi > lo)) {
    throw FileError("'" + scan.source_path + "': the scan has a single grey value (" +
                    std::to_string(lo) + "); expected pores and grains");
  }
  constexpr int bins = 512;
  std::vector<double> histogram(bins, 0);
  double counted = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (inside != nullptr && (*inside)[i] == 0)
      continue;
    const int b = std::min(bins - 1, static_cast<int>((scan.value(i) - lo) / (hi - lo) * bins));
    histogram[static_cast<std::size_t>(b)] += 1;
    counted += 1;
  }
  // Ignore the darkest 2 % of voxels (air, outside a container), then smooth.
  double cumulative = 0;
  for (auto& h : histogram) {
    cumulative += h;
    if (cumulative > 0.02 * counted)
      break;
    h = 0;
  }
  std::vector<double> smooth(bins, 0);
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
    throw FileError("'" + scan.source_path +
                    "': the grey-value histogram has one peak; expected a pore and a solid peak "
                    "(a scan with no grains, or all solid?)");
  }
  const auto grey = [&](int b) { return lo + (double(b) + 0.5) / bins * (hi - lo); };
  return {grey(std::min(first, second)), grey(std::max(first, second))};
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
  std::vector<std::uint8_t> inside;
  if (container.defined())
    inside = container_mask(scan, container, scan.spacing[0]);
  result.peaks = find_grey_peaks(scan, container.defined() ? &inside : nullptr);
  const double scale = (p.normalisation.solid_grey - p.normalisation.pore_grey) /
                       (result.peaks.solid - result.peaks.pore);
  const double threshold = 0.5 * (p.normalisation.pore_grey + p.normalisation.solid_grey);
  const auto n = static_cast<std::size_t>(scan.voxel_count());

  auto solid = make_image<MaskImage>(scan);
  std::uint8_t* mask = solid->GetBufferPointer();
  std::size_t solid_voxels = 0, bright_voxels = 0;
  const double half_pore = p.normalisation.pore_grey / 2;
  for (std::size_t i = 0; i < n; ++i) {
    const double normalised =
        p.normalisation.pore_grey + (scan.value(i) - result.peaks.pore) * scale;
    mask[i] = normalised > threshold && (inside.empty() || inside[i] != 0) ? 1 : 0;
    solid_voxels += mask[i];
    bright_voxels += normalised > half_pore ? 1 : 0;
  }
  result.solid_fraction = bright_voxels > 0 ? double(solid_voxels) / double(bright_voxels) : 0;
  if (solid_voxels == 0)
    throw FileError("'" + scan.source_path +
                    "': no solid voxels after normalisation; no grains to segment");
  progress.check_cancelled();

  using Distance = itk::SignedMaurerDistanceMapImageFilter<MaskImage, FloatImage>;
  auto distance = Distance::New();
  distance->SetInput(solid);
  distance->SetBackgroundValue(0);
  distance->SetInsideIsPositive(true);
  distance->SetUseImageSpacing(false);
  distance->SetSquaredDistance(false);
  run(distance.GetPointer(), progress.sub_range(0.05, 0.3), "distance map");
  // Outside the solid the distance is negative; clamp so that the watershed floods pores last.
  FloatImage::Pointer depth = distance->GetOutput();
  for (std::size_t i = 0; i < n; ++i) {
    float& v = depth->GetBufferPointer()[i];
    v = mask[i] != 0 ? v : 0.0f;
  }

  using HMaxima = itk::HMaximaImageFilter<FloatImage, FloatImage>;
  auto hmax = HMaxima::New();
  hmax->SetInput(depth);
  hmax->SetHeight(static_cast<float>(p.segmentation.h_maxima_voxels));
  run(hmax.GetPointer(), progress.sub_range(0.3, 0.5), "h-maxima markers");
  using Regional = itk::RegionalMaximaImageFilter<FloatImage, MaskImage>;
  auto regional = Regional::New();
  regional->SetInput(hmax->GetOutput());
  regional->SetFullyConnected(true);
  regional->SetForegroundValue(1);
  regional->SetBackgroundValue(0);
  run(regional.GetPointer(), progress.sub_range(0.5, 0.6), "h-maxima markers");
  // Plateaus of the pore (distance 0) are regional maxima too when no grain is near.
  MaskImage::Pointer peaks = regional->GetOutput();
  for (std::size_t i = 0; i < n; ++i) {
    if (mask[i] == 0)
      peaks->GetBufferPointer()[i] = 0;
  }
  using Components = itk::ConnectedComponentImageFilter<MaskImage, LabelImage>;
  auto components = Components::New();
  components->SetInput(peaks);
  components->SetFullyConnected(true);
  run(components.GetPointer(), progress.sub_range(0.6, 0.65), "h-maxima markers");
  result.markers = components->GetObjectCount();

  // Flood the inverted distance from the markers.
  for (std::size_t i = 0; i < n; ++i)
    depth->GetBufferPointer()[i] = -depth->GetBufferPointer()[i];
  using Watershed = itk::MorphologicalWatershedFromMarkersImageFilter<FloatImage, LabelImage>;
  auto watershed = Watershed::New();
  watershed->SetInput(depth);
  watershed->SetMarkerImage(components->GetOutput());
  watershed->SetMarkWatershedLine(false);
  watershed->SetFullyConnected(true);
  run(watershed.GetPointer(), progress.sub_range(0.65, 0.85), "watershed");
  LabelImage::Pointer flooded = watershed->GetOutput();
  for (std::size_t i = 0; i < n; ++i) {
    if (mask[i] == 0)
      flooded->GetBufferPointer()[i] = 0;
  }

  using Relabel = itk::RelabelComponentImageFilter<LabelImage, LabelImage>;
  auto relabel = Relabel::New();
  relabel->SetInput(flooded);
  relabel->SetMinimumObjectSize(static_cast<itk::SizeValueType>(p.segmentation.min_grain_voxels));
  run(relabel.GetPointer(), progress.sub_range(0.85, 0.9), "removing specks");
  result.specks_removed = relabel->GetOriginalNumberOfObjects() - relabel->GetNumberOfObjects();

  result.labels = Volume::allocate(scan.dims, scan.spacing, VoxelType::uint32);
  result.labels.origin = scan.origin;
  std::memcpy(result.labels.voxels.data(), relabel->GetOutput()->GetBufferPointer(),
              n * sizeof(std::uint32_t));
  result.grains = measure_labels(result.labels, p.dem.density, progress.sub_range(0.9, 1.0));
  return result;
}

}  // namespace burrow::segment
