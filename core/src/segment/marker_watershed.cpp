#include "marker_watershed.h"

#include <itkCommand.h>
#include <itkConnectedComponentImageFilter.h>
#include <itkHMaximaImageFilter.h>
#include <itkMorphologicalWatershedFromMarkersImageFilter.h>
#include <itkRegionalMaximaImageFilter.h>
#include <itkSignedMaurerDistanceMapImageFilter.h>

#include "burrow/error.h"

namespace burrow::segment::detail {

namespace {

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

MaskImage::Pointer make_mask_image(Index3 dims) {
  auto image = MaskImage::New();
  MaskImage::SizeType size;
  for (unsigned a = 0; a < 3; ++a)
    size[a] = static_cast<itk::SizeValueType>(dims[a]);
  image->SetRegions(MaskImage::RegionType(size));
  image->Allocate();
  return image;
}

MarkerWatershed marker_watershed(const MaskImage::Pointer& solid, double h_voxels,
                                 Progress progress, std::size_t min_markers) {
  const std::uint8_t* mask = solid->GetBufferPointer();
  const std::size_t n = solid->GetLargestPossibleRegion().GetNumberOfPixels();
  FloatImage::Pointer depth;
  {
    using Distance = itk::SignedMaurerDistanceMapImageFilter<MaskImage, FloatImage>;
    auto distance = Distance::New();
    distance->SetInput(solid);
    distance->SetBackgroundValue(0);
    distance->SetInsideIsPositive(true);
    distance->SetUseImageSpacing(false);
    distance->SetSquaredDistance(false);
    run(distance.GetPointer(), progress.sub_range(0, 0.3), "distance map");
    depth = distance->GetOutput();
    depth->DisconnectPipeline();
  }
  // Outside the solid the distance is negative; clamp so that the watershed floods pores last.
  float* d = depth->GetBufferPointer();
  for (std::size_t i = 0; i < n; ++i)
    d[i] = mask[i] != 0 ? d[i] : 0.0f;

  MarkerWatershed result;
  LabelImage::Pointer marker_labels;
  {
    MaskImage::Pointer peaks;
    {
      auto hmax = itk::HMaximaImageFilter<FloatImage, FloatImage>::New();
      hmax->SetInput(depth);
      hmax->SetHeight(static_cast<float>(h_voxels));
      run(hmax.GetPointer(), progress.sub_range(0.3, 0.55), "h-maxima markers");
      FloatImage::Pointer reconstruction = hmax->GetOutput();
      reconstruction->DisconnectPipeline();
      hmax = nullptr;
      auto regional = itk::RegionalMaximaImageFilter<FloatImage, MaskImage>::New();
      regional->SetInput(reconstruction);
      regional->SetFullyConnected(true);
      regional->SetForegroundValue(1);
      regional->SetBackgroundValue(0);
      run(regional.GetPointer(), progress.sub_range(0.55, 0.65), "h-maxima markers");
      peaks = regional->GetOutput();
      peaks->DisconnectPipeline();
    }
    // Plateaus of the pore (distance 0) are regional maxima too when no grain is near.
    std::uint8_t* peak = peaks->GetBufferPointer();
    for (std::size_t i = 0; i < n; ++i)
      peak[i] = mask[i] != 0 ? peak[i] : 0;
    auto components = itk::ConnectedComponentImageFilter<MaskImage, LabelImage>::New();
    components->SetInput(peaks);
    components->SetFullyConnected(true);
    run(components.GetPointer(), progress.sub_range(0.65, 0.7), "h-maxima markers");
    result.markers = components->GetObjectCount();
    marker_labels = components->GetOutput();
    marker_labels->DisconnectPipeline();
  }
  if (result.markers < min_markers)
    return result;

  // Flood the inverted distance from the markers.
  for (std::size_t i = 0; i < n; ++i)
    d[i] = -d[i];
  auto watershed = itk::MorphologicalWatershedFromMarkersImageFilter<FloatImage, LabelImage>::New();
  watershed->SetInput(depth);
  watershed->SetMarkerImage(marker_labels);
  watershed->SetMarkWatershedLine(false);
  watershed->SetFullyConnected(true);
  run(watershed.GetPointer(), progress.sub_range(0.7, 1.0), "watershed");
  result.labels = watershed->GetOutput();
  result.labels->DisconnectPipeline();
  std::uint32_t* flooded = result.labels->GetBufferPointer();
  for (std::size_t i = 0; i < n; ++i)
    flooded[i] = mask[i] != 0 ? flooded[i] : 0;
  return result;
}

}  // namespace burrow::segment::detail
