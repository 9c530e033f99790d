#include "burrow/track/registration.h"

#include <itkCorrelationImageToImageMetricv4.h>
#include <itkImage.h>
#include <itkRegistrationParameterScalesFromPhysicalShift.h>
#include <itkRegularStepGradientDescentOptimizerv4.h>
#include <itkVersorRigid3DTransform.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "burrow/error.h"
#include "parallel.h"
#include "track/rigid_math.h"

namespace burrow::track {

namespace {

using Image = itk::Image<float, 3>;
using Transform = itk::VersorRigid3DTransform<double>;
using Metric = itk::CorrelationImageToImageMetricv4<Image, Image>;
using Optimizer = itk::RegularStepGradientDescentOptimizerv4<double>;
using Scales = itk::RegistrationParameterScalesFromPhysicalShift<Metric>;

// The lattice of `factor` × `factor` × `factor` block averages of `l`: each point at the
// centre of its block.
Lattice block_lattice(const Lattice& l, int factor) {
  Lattice b;
  b.spacing = factor * l.spacing;
  for (int a = 0; a < 3; ++a) {
    b.dims[a] = (l.dims[a] + factor - 1) / factor;
    b.origin[a] = l.origin[a] + 0.5 * (factor - 1) * l.spacing;
  }
  return b;
}

// Block averages of value(p) over the points of `n` (partial blocks at the far edges
// average what they have), into `out`, whose buffer is reused.
template <typename Value>
void block_average(const Index3& n, int factor, Value value, std::vector<float>& out) {
  const Index3 m{(n[0] + factor - 1) / factor, (n[1] + factor - 1) / factor,
                 (n[2] + factor - 1) / factor};
  out.resize(static_cast<std::size_t>(m[0] * m[1] * m[2]));
  parallel::for_each(std::int64_t{0}, m[2], [&](std::int64_t k) {
    for (std::int64_t j = 0; j < m[1]; ++j)
      for (std::int64_t i = 0; i < m[0]; ++i) {
        double sum = 0;
        int count = 0;
        for (std::int64_t z = factor * k; z < std::min(n[2], factor * (k + 1)); ++z)
          for (std::int64_t y = factor * j; y < std::min(n[1], factor * (j + 1)); ++y)
            for (std::int64_t x = factor * i; x < std::min(n[0], factor * (i + 1)); ++x) {
              sum += value(static_cast<std::size_t>(x + n[0] * (y + n[1] * z)));
              ++count;
            }
        out[static_cast<std::size_t>(i + m[0] * (j + m[1] * k))] = static_cast<float>(sum / count);
      }
  });
}

std::vector<int> block_factors(const RegistrationOptions& options) {
  std::vector<int> factors;  // coarsest first
  const int finest = std::max(1, options.finest_block);
  for (int l = std::max(1, options.levels) - 1; l >= 0; --l)
    factors.push_back(finest << l);
  return factors;
}

// An ITK image that views `values` without copying them (ITK only reads it).
Image::Pointer view_image(const std::vector<float>& values, const Index3& dims, double spacing,
                          const Vec3& origin) {
  auto image = Image::New();
  Image::SizeType size;
  for (unsigned a = 0; a < 3; ++a)
    size[a] = static_cast<itk::SizeValueType>(dims[a]);
  image->SetRegions(Image::RegionType(size));
  image->SetSpacing(spacing);
  Image::PointType o;
  for (unsigned a = 0; a < 3; ++a)
    o[a] = origin[a];
  image->SetOrigin(o);
  image->GetPixelContainer()->SetImportPointer(const_cast<float*>(values.data()), values.size(),
                                               false);
  return image;
}

}  // namespace

ReferencePyramid make_reference_pyramid(const ReferenceModel& model,
                                        const RegistrationOptions& options) {
  ReferencePyramid pyramid;
  const Lattice& fine = model.lattice;
  const auto near = static_cast<float>(model.near_distance);
  for (const int factor : block_factors(options)) {
    ReferencePyramid::Level level;
    level.lattice = block_lattice(fine, factor);
    block_average(
        fine.dims, factor, [&](std::size_t p) { return model.solid(p); }, level.solid);
    // Sample points: the level's points whose block centre lies in the sample, thinned with
    // an even stride.
    const Lattice& t = level.lattice;
    const auto in_sample = [&](std::int64_t i, std::int64_t j, std::int64_t k) {
      const std::int64_t x = std::min(fine.dims[0] - 1, factor * i + factor / 2);
      const std::int64_t y = std::min(fine.dims[1] - 1, factor * j + factor / 2);
      const std::int64_t z = std::min(fine.dims[2] - 1, factor * k + factor / 2);
      return model
                 .nearest_phi[static_cast<std::size_t>(x + fine.dims[0] * (y + fine.dims[1] * z))] <
             near;
    };
    std::size_t inside = 0;
    for (std::int64_t k = 0; k < t.dims[2]; ++k)
      for (std::int64_t j = 0; j < t.dims[1]; ++j)
        for (std::int64_t i = 0; i < t.dims[0]; ++i)
          inside += in_sample(i, j, k) ? 1 : 0;
    const std::size_t stride =
        std::max<std::size_t>(1, inside / std::max<std::size_t>(1, options.points_per_level));
    std::size_t seen = 0;
    for (std::int64_t k = 0; k < t.dims[2]; ++k)
      for (std::int64_t j = 0; j < t.dims[1]; ++j)
        for (std::int64_t i = 0; i < t.dims[0]; ++i)
          if (in_sample(i, j, k) && seen++ % stride == 0)
            level.sample_points.push_back({t.origin[0] + double(i) * t.spacing,
                                           t.origin[1] + double(j) * t.spacing,
                                           t.origin[2] + double(k) * t.spacing});
    pyramid.levels.push_back(std::move(level));
  }
  return pyramid;
}

RegistrationResult register_frame(const ReferencePyramid& reference, const FrameImage& frame,
                                  const RigidTransform& initial, const RegistrationOptions& options,
                                  const std::string& frame_name, FramePyramid& scratch,
                                  Progress progress) {
  progress.begin_step("registering " + frame_name);
  const std::vector<int> factors = block_factors(options);
  const std::size_t levels = factors.size();
  if (reference.levels.size() != levels)
    throw ParameterError("registration: the reference pyramid has " +
                         std::to_string(reference.levels.size()) + " levels; the options ask for " +
                         std::to_string(levels));
  // The frame's pyramid, in the reused scratch (level 1 of a 1-block level is the frame).
  scratch.levels.resize(levels);
  std::vector<Index3> frame_dims(levels);
  std::vector<double> frame_spacing(levels);
  std::vector<Vec3> frame_origin(levels);
  for (std::size_t l = 0; l < levels; ++l) {
    const int factor = factors[l];
    Lattice source;
    source.dims = frame.dims;
    source.spacing = frame.spacing;
    source.origin = frame.origin;
    const Lattice b = block_lattice(source, factor);
    frame_dims[l] = b.dims;
    frame_spacing[l] = b.spacing;
    frame_origin[l] = b.origin;
    if (factor > 1)
      block_average(
          frame.dims, factor, [&](std::size_t p) { return frame.grey[p]; }, scratch.levels[l]);
  }

  // ITK's transform maps reference (fixed) points to frame (moving) points: the inverse
  // of frame_to_reference. It rotates about the sample's centre, which keeps rotation and
  // translation nearly independent for the optimiser.
  const Affine start = reference_to_frame(initial);
  const Lattice& finest = reference.levels.back().lattice;
  double centre[3];
  for (int a = 0; a < 3; ++a)
    centre[a] = finest.origin[a] + 0.5 * double(finest.dims[a] - 1) * finest.spacing;
  auto transform = Transform::New();
  {
    Transform::MatrixType m;
    for (unsigned r = 0; r < 3; ++r)
      for (unsigned c = 0; c < 3; ++c)
        m(r, c) = start.m[r][c];
    Transform::InputPointType c;
    for (unsigned a = 0; a < 3; ++a)
      c[a] = centre[a];
    transform->SetCenter(c);
    transform->SetMatrix(m, 1e-6);
    // x_frame = M (x − c) + c + T  ⇔  T = M c + o − c
    Transform::OutputVectorType tv;
    for (unsigned a = 0; a < 3; ++a)
      tv[a] = start.m[a][0] * centre[0] + start.m[a][1] * centre[1] + start.m[a][2] * centre[2] +
              start.o[a] - centre[a];
    transform->SetTranslation(tv);
  }

  RegistrationResult result;
  try {
    for (std::size_t l = 0; l < levels; ++l) {
      progress.check_cancelled();
      const auto& ref = reference.levels[l];
      const std::vector<float>& moving_values = factors[l] > 1 ? scratch.levels[l] : frame.grey;
      auto fixed = view_image(ref.solid, ref.lattice.dims, ref.lattice.spacing, ref.lattice.origin);
      auto moving = view_image(moving_values, frame_dims[l], frame_spacing[l], frame_origin[l]);
      auto points = Metric::FixedSampledPointSetType::New();
      points->Initialize();
      for (std::size_t p = 0; p < ref.sample_points.size(); ++p) {
        Metric::FixedSampledPointSetType::PointType point;
        for (unsigned a = 0; a < 3; ++a)
          point[a] = ref.sample_points[p][a];
        points->SetPoint(static_cast<itk::IdentifierType>(p), point);
      }
      auto metric = Metric::New();
      metric->SetFixedImage(fixed);
      metric->SetMovingImage(moving);
      metric->SetMovingTransform(transform);
      metric->SetUseFixedImageGradientFilter(false);
      metric->SetUseMovingImageGradientFilter(false);
      metric->SetFixedSampledPointSet(points);
      metric->SetUseSampledPointSet(true);
      metric->SetVirtualDomainFromImage(fixed);
      metric->Initialize();

      auto scales = Scales::New();
      scales->SetMetric(metric);
      scales->SetTransformForward(true);
      auto optimizer = Optimizer::New();
      optimizer->SetMetric(metric);
      optimizer->SetScalesEstimator(scales);
      optimizer->SetDoEstimateLearningRateOnce(true);
      optimizer->SetDoEstimateLearningRateAtEachIteration(false);
      // The first step moves the sample by at most one voxel of this level.
      optimizer->SetMaximumStepSizeInPhysicalUnits(ref.lattice.spacing);
      optimizer->SetRelaxationFactor(0.5);
      optimizer->SetMinimumStepLength(1e-12);
      optimizer->SetGradientMagnitudeTolerance(1e-12);
      optimizer->SetNumberOfIterations(
          static_cast<itk::SizeValueType>(options.iterations_per_level));
      optimizer->SetReturnBestParametersAndValue(true);
      optimizer->StartOptimization();
      transform->SetParameters(optimizer->GetCurrentPosition());
      result.iterations += static_cast<int>(optimizer->GetCurrentIteration());
      result.correlation = std::sqrt(std::max(0.0, -metric->GetValue()));
      progress.update(double(l + 1) / double(levels));
    }
  } catch (const itk::ExceptionObject& e) {
    throw FileError("'" + frame_name + "': registration to the reference failed (" +
                    std::string(e.GetDescription()) +
                    "); expected a frame of the same sample that overlaps the reference scan");
  }

  const auto m = transform->GetMatrix();
  const auto off = transform->GetOffset();
  Affine found{};
  for (unsigned r = 0; r < 3; ++r) {
    for (unsigned c = 0; c < 3; ++c)
      found.m[r][c] = m(r, c);
    found.o[r] = off[r];
  }
  result.frame_to_reference = frame_to_reference_of(found);
  return result;
}

}  // namespace burrow::track
