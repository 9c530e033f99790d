#include "itk_marker_watershed.h"

#include <itkConnectedComponentImageFilter.h>
#include <itkHMaximaImageFilter.h>
#include <itkMorphologicalWatershedFromMarkersImageFilter.h>
#include <itkRegionalMaximaImageFilter.h>
#include <itkSignedMaurerDistanceMapImageFilter.h>

#include <algorithm>

namespace burrow::test {

namespace {

using FloatImage = itk::Image<float, 3>;
using MaskImage = itk::Image<std::uint8_t, 3>;
using LabelImage = itk::Image<std::uint32_t, 3>;

}  // namespace

ItkWatershed itk_marker_watershed(std::span<const std::uint8_t> solid_voxels, Index3 dims,
                                  double h_voxels) {
  auto solid = MaskImage::New();
  MaskImage::SizeType size;
  for (unsigned a = 0; a < 3; ++a)
    size[a] = static_cast<itk::SizeValueType>(dims[a]);
  solid->SetRegions(MaskImage::RegionType(size));
  solid->Allocate();
  std::copy(solid_voxels.begin(), solid_voxels.end(), solid->GetBufferPointer());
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
    distance->Update();
    depth = distance->GetOutput();
    depth->DisconnectPipeline();
  }
  // Outside the solid the distance is negative; clamp so that the watershed floods pores last.
  float* d = depth->GetBufferPointer();
  for (std::size_t i = 0; i < n; ++i)
    d[i] = mask[i] != 0 ? d[i] : 0.0f;

  ItkWatershed result;
  LabelImage::Pointer marker_labels;
  {
    MaskImage::Pointer peaks;
    {
      auto hmax = itk::HMaximaImageFilter<FloatImage, FloatImage>::New();
      hmax->SetInput(depth);
      hmax->SetHeight(static_cast<float>(h_voxels));
      hmax->Update();
      FloatImage::Pointer reconstruction = hmax->GetOutput();
      reconstruction->DisconnectPipeline();
      hmax = nullptr;
      auto regional = itk::RegionalMaximaImageFilter<FloatImage, MaskImage>::New();
      regional->SetInput(reconstruction);
      regional->SetFullyConnected(true);
      regional->SetForegroundValue(1);
      regional->SetBackgroundValue(0);
      regional->Update();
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
    components->Update();
    result.markers = components->GetObjectCount();
    marker_labels = components->GetOutput();
    marker_labels->DisconnectPipeline();
  }
  // Flood the inverted distance from the markers.
  for (std::size_t i = 0; i < n; ++i)
    d[i] = -d[i];
  auto watershed = itk::MorphologicalWatershedFromMarkersImageFilter<FloatImage, LabelImage>::New();
  watershed->SetInput(depth);
  watershed->SetMarkerImage(marker_labels);
  watershed->SetMarkWatershedLine(false);
  watershed->SetFullyConnected(true);
  watershed->Update();
  const std::uint32_t* flooded = watershed->GetOutput()->GetBufferPointer();
  result.labels.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    result.labels[i] = mask[i] != 0 ? flooded[i] : 0;
  return result;
}

}  // namespace burrow::test
