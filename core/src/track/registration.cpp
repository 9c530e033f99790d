#include "burrow/track/registration.h"

#include <itkCorrelationImageToImageMetricv4.h>
#include <itkImage.h>
#include <itkRegistrationParameterScalesFromPhysicalShift.h>
#include <itkRegularStepGradientDescentOptimizerv4.h>
#include <itkVersorRigid3DTransform.h>
#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "burrow/error.h"

namespace burrow::track {

namespace {

using Image = itk::Image<float, 3>;
using Transform = itk::VersorRigid3DTransform<double>;
using Metric = itk::CorrelationImageToImageMetricv4<Image, Image>;
using Optimizer = itk::RegularStepGradientDescentOptimizerv4<double>;
using Scales = itk::RegistrationParameterScalesFromPhysicalShift<Metric>;

// Averages 2 × 2 × 2 blocks (partial blocks at the far edges average what they have).
// The new point (i, j, k) sits at the centre of its block.
Lattice half_lattice(const Lattice& l) {
  Lattice h;
  h.spacing = 2 * l.spacing;
  for (int a = 0; a < 3; ++a) {
    h.dims[a] = (l.dims[a] + 1) / 2;
    h.origin[a] = l.origin[a] + 0.5 * l.spacing;
  }
  return h;
}

std::vector<float> half_image(const std::vector<float>& v, const Index3& n) {
  const Index3 m{(n[0] + 1) / 2, (n[1] + 1) / 2, (n[2] + 1) / 2};
  std::vector<float> out(static_cast<std::size_t>(m[0] * m[1] * m[2]));
  tbb::parallel_for(std::int64_t{0}, m[2], [&](std::int64_t k) {
    for (std::int64_t j = 0; j < m[1]; ++j)
      for (std::int64_t i = 0; i < m[0]; ++i) {
        double sum = 0;
        int count = 0;
        for (std::int64_t dz = 0; dz < 2; ++dz)
          for (std::int64_t dy = 0; dy < 2; ++dy)
            for (std::int64_t dx = 0; dx < 2; ++dx) {
              const std::int64_t x = 2 * i + dx, y = 2 * j + dy, z = 2 * k + dz;
              if (x < n[0] && y < n[1] && z < n[2]) {
                sum += v[static_cast<std::size_t>(x + n[0] * (y + n[1] * z))];
                ++count;
              }
            }
        out[static_cast<std::size_t>(i + m[0] * (j + m[1] * k))] = static_cast<float>(sum / count);
      }
  });
  return out;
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
  const int levels = std::max(1, options.levels);
  std::vector<ReferencePyramid::Level> fine_first(static_cast<std::size_t>(levels));
  std::vector<float> near(model.nearest_phi.size());
  fine_first[0].lattice = model.lattice;
  fine_first[0].solid.resize(model.nearest_phi.size());
  for (std::size_t p = 0; p < near.size(); ++p) {
    fine_first[0].solid[p] = model.solid(p);
    near[p] = model.nearest_phi[p] < static_cast<float>(model.near_distance) ? 1.0f : 0.0f;
  }
  std::vector<std::vector<float>> near_levels{near};
  for (int l = 1; l < levels; ++l) {
    const auto& finer = fine_first[static_cast<std::size_t>(l - 1)];
    fine_first[static_cast<std::size_t>(l)].lattice = half_lattice(finer.lattice);
    fine_first[static_cast<std::size_t>(l)].solid = half_image(finer.solid, finer.lattice.dims);
    near_levels.push_back(half_image(near_levels.back(), finer.lattice.dims));
  }
  // Sample points: the lattice points in the sample, thinned with an even stride.
  for (int l = 0; l < levels; ++l) {
    auto& level = fine_first[static_cast<std::size_t>(l)];
    const std::vector<float>& mask = near_levels[static_cast<std::size_t>(l)];
    const std::size_t inside = static_cast<std::size_t>(
        std::count_if(mask.begin(), mask.end(), [](float m) { return m > 0.5f; }));
    const std::size_t stride =
        std::max<std::size_t>(1, inside / std::max<std::size_t>(1, options.points_per_level));
    std::size_t seen = 0;
    const Lattice& t = level.lattice;
    for (std::int64_t k = 0; k < t.dims[2]; ++k)
      for (std::int64_t j = 0; j < t.dims[1]; ++j)
        for (std::int64_t i = 0; i < t.dims[0]; ++i)
          if (mask[static_cast<std::size_t>(i + t.dims[0] * (j + t.dims[1] * k))] > 0.5f &&
              seen++ % stride == 0)
            level.sample_points.push_back({t.origin[0] + double(i) * t.spacing,
                                           t.origin[1] + double(j) * t.spacing,
                                           t.origin[2] + double(k) * t.spacing});
  }
  ReferencePyramid pyramid;
  pyramid.levels.assign(std::make_move_iterator(fine_first.rbegin()),
                        std::make_move_iterator(fine_first.rend()));
  return pyramid;
}

RegistrationResult register_frame(const ReferencePyramid& reference, const FrameImage& frame,
                                  const RigidTransform& initial, const RegistrationOptions& options,
                                  const std::string& frame_name, Progress progress) {
  progress.begin_step("registering " + frame_name);
  const std::size_t levels = reference.levels.size();
  // The frame's pyramid, finest first.
  std::vector<std::vector<float>> frame_levels;
  std::vector<Index3> frame_dims{frame.dims};
  std::vector<double> frame_spacing{frame.spacing};
  std::vector<Vec3> frame_origin{frame.origin};
  for (std::size_t l = 1; l < levels; ++l) {
    const std::vector<float>& finer = l == 1 ? frame.grey : frame_levels.back();
    frame_levels.push_back(half_image(finer, frame_dims.back()));
    const Index3& n = frame_dims.back();
    frame_dims.push_back({(n[0] + 1) / 2, (n[1] + 1) / 2, (n[2] + 1) / 2});
    Vec3 o = frame_origin.back();
    for (double& c : o)
      c += 0.5 * frame_spacing.back();
    frame_origin.push_back(o);
    frame_spacing.push_back(2 * frame_spacing.back());
  }

  // ITK's transform maps reference (fixed) points to frame (moving) points: the inverse
  // of frame_to_reference. It rotates about the sample's centre, which keeps rotation and
  // translation nearly independent for the optimiser.
  const Eigen::Quaterniond q0(initial.rotation[0], initial.rotation[1], initial.rotation[2],
                              initial.rotation[3]);
  const Eigen::Matrix3d r0 = q0.normalized().toRotationMatrix();
  const Eigen::Vector3d t0(initial.translation[0], initial.translation[1], initial.translation[2]);
  const Eigen::Matrix3d m0 = r0.transpose();
  const Eigen::Vector3d o0 = -r0.transpose() * t0;
  const Lattice& finest = reference.levels.back().lattice;
  Eigen::Vector3d centre;
  for (int a = 0; a < 3; ++a)
    centre[a] = finest.origin[a] + 0.5 * double(finest.dims[a] - 1) * finest.spacing;
  auto transform = Transform::New();
  {
    Transform::MatrixType m;
    for (unsigned r = 0; r < 3; ++r)
      for (unsigned c = 0; c < 3; ++c)
        m(r, c) = m0(r, c);
    Transform::InputPointType c;
    for (unsigned a = 0; a < 3; ++a)
      c[a] = centre[a];
    transform->SetCenter(c);
    transform->SetMatrix(m, 1e-6);
    // x_frame = M (x − c) + c + T  ⇔  T = M c + o − c
    const Eigen::Vector3d shift = m0 * centre + o0 - centre;
    Transform::OutputVectorType tv;
    for (unsigned a = 0; a < 3; ++a)
      tv[a] = shift[a];
    transform->SetTranslation(tv);
  }

  RegistrationResult result;
  try {
    for (std::size_t l = 0; l < levels; ++l) {
      progress.check_cancelled();
      const auto& ref = reference.levels[l];
      const std::size_t frame_level = levels - 1 - l;  // frame_levels are finest first
      const std::vector<float>& moving_values =
          frame_level == 0 ? frame.grey : frame_levels[frame_level - 1];
      auto fixed = view_image(ref.solid, ref.lattice.dims, ref.lattice.spacing, ref.lattice.origin);
      auto moving = view_image(moving_values, frame_dims[frame_level], frame_spacing[frame_level],
                               frame_origin[frame_level]);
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
  Eigen::Matrix3d me;
  for (unsigned r = 0; r < 3; ++r)
    for (unsigned c = 0; c < 3; ++c)
      me(r, c) = m(r, c);
  const Eigen::Vector3d oe(off[0], off[1], off[2]);
  // x_frame = M x_ref + o  ⇒  x_ref = Mᵀ x_frame − Mᵀ o
  const Eigen::Quaterniond q(me.transpose());
  const Eigen::Vector3d t = -me.transpose() * oe;
  result.frame_to_reference = {{q.w(), q.x(), q.y(), q.z()}, {t.x(), t.y(), t.z()}};
  return result;
}

}  // namespace burrow::track
