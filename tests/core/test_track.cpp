// Removal detection: registration of a frame with a known misalignment, grey-value
// normalisation, the residual estimate, the removal rule and frame discovery — on frames
// rendered here from spheres, so every answer is known.

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "burrow/error.h"
#include "burrow/track/moved_grains.h"
#include "burrow/track/track_stage.h"

namespace burrow::track {
namespace {

namespace fs = std::filesystem;

constexpr double voxel = 0.14e-3, sphere_radius = 1.1e-3;
constexpr double pore = 10000, solid = 30000, noise = 1500;

// A simple cubic arrangement of 4 × 4 × 3 spheres 2.4 mm apart (not touching).
GrainTable spheres() {
  GrainTable g;
  g.resize(48);
  std::size_t r = 0;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i, ++r) {
        g.id[r] = static_cast<std::uint32_t>(r + 1);
        g.centroid[r] = {1.6e-3 + 2.4e-3 * i, 1.6e-3 + 2.4e-3 * j, 1.6e-3 + 2.4e-3 * k};
        g.equivalent_radius[r] = g.radius[r] = sphere_radius;
        g.volume[r] = 4.0 / 3.0 * M_PI * std::pow(sphere_radius, 3);
      }
  return g;
}

RigidTransform misalignment() {
  const Eigen::Quaterniond q(
      Eigen::AngleAxisd(0.8 * M_PI / 180, Eigen::Vector3d(1, 2, 3).normalized()));
  return {{q.w(), q.x(), q.y(), q.z()}, {0.20e-3, -0.12e-3, 0.15e-3}};
}

// Renders the present spheres as a scanner would see them through `to_reference`:
// partial volume over one voxel, grey gain and offset, Gaussian noise.
FrameImage render(const GrainTable& g, const std::vector<std::uint8_t>& present,
                  const RigidTransform& to_reference, double gain, std::uint32_t seed,
                  const std::vector<Eigen::Vector3d>& shift = {}) {
  FrameImage f;
  f.spacing = voxel;
  f.dims = {80, 80, 60};
  f.grey.resize(80 * 80 * 60);
  const Eigen::Quaterniond q(to_reference.rotation[0], to_reference.rotation[1],
                             to_reference.rotation[2], to_reference.rotation[3]);
  const Eigen::Vector3d t(to_reference.translation[0], to_reference.translation[1],
                          to_reference.translation[2]);
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0, noise);
  for (std::int64_t k = 0; k < f.dims[2]; ++k)
    for (std::int64_t j = 0; j < f.dims[1]; ++j)
      for (std::int64_t i = 0; i < f.dims[0]; ++i) {
        const Eigen::Vector3d x = q * Eigen::Vector3d(double(i), double(j), double(k)) * voxel + t;
        double cover = 0;
        for (std::size_t r = 0; r < g.size(); ++r) {
          if (!present[r])
            continue;
          const Eigen::Vector3d c =
              Eigen::Vector3d(g.centroid[r][0], g.centroid[r][1], g.centroid[r][2]) +
              (shift.empty() ? Eigen::Vector3d::Zero() : shift[r]);
          const double d = (x - c).norm();
          cover = std::max(cover, std::clamp(0.5 - (d - g.equivalent_radius[r]) / voxel, 0.0, 1.0));
        }
        f.grey[static_cast<std::size_t>(i + 80 * (j + 80 * k))] =
            static_cast<float>(gain * (pore + (solid - pore) * cover) + gauss(rng));
      }
  return f;
}

double rms_error_voxels(const GrainTable& g, const RigidTransform& a, const RigidTransform& b) {
  const auto apply = [](const RigidTransform& t, const Eigen::Vector3d& x) -> Eigen::Vector3d {
    return Eigen::Quaterniond(t.rotation[0], t.rotation[1], t.rotation[2], t.rotation[3]) * x +
           Eigen::Vector3d(t.translation[0], t.translation[1], t.translation[2]);
  };
  double sum = 0;
  for (const Vec3& c : g.centroid) {
    const Eigen::Vector3d x(c[0], c[1], c[2]);
    sum += (apply(a, x) - apply(b, x)).squaredNorm();
  }
  return std::sqrt(sum / double(g.size())) / voxel;
}

ReferenceModel model_of(const GrainTable& g) {
  ReferenceOptions o;
  o.spacing = voxel;
  o.core_erosion = voxel;
  return build_reference_model(g, AvatarSet{}, o);
}

TEST(Track, ReferenceModelOfSpheresHasTheirCoresAndPores) {
  const GrainTable g = spheres();
  const ReferenceModel m = model_of(g);
  EXPECT_EQ(m.grains_as_spheres, 48u);
  ASSERT_EQ(m.core_offset.size(), 49u);
  // Core: lattice points deeper than one voxel, about (4/3)π(r − h)³ / h³ of them.
  const double expected = 4.0 / 3.0 * M_PI * std::pow((sphere_radius - voxel) / voxel, 3);
  for (std::size_t r = 0; r < 48; ++r) {
    const double n = double(m.core_offset[r + 1] - m.core_offset[r]);
    EXPECT_NEAR(n, expected, 0.05 * expected);
    for (std::size_t p = m.core_offset[r]; p < m.core_offset[r + 1]; ++p) {
      const auto x = m.point(m.core_points[p]);
      const double d =
          std::hypot(x[0] - g.centroid[r][0], x[1] - g.centroid[r][1], x[2] - g.centroid[r][2]);
      ASSERT_LT(d, sphere_radius - voxel + 1e-9);
    }
  }
  ASSERT_FALSE(m.pore_points.empty());
  for (const auto& x : m.pore_points)
    for (const Vec3& c : g.centroid)
      ASSERT_GT(std::hypot(x[0] - c[0], x[1] - c[1], x[2] - c[2]), sphere_radius + 1.4 * voxel);
}

TEST(Track, RegistrationRecoversAKnownMisalignment) {
  const GrainTable g = spheres();
  const ReferenceModel m = model_of(g);
  const std::vector<std::uint8_t> all(48, 1);
  const RigidTransform truth = misalignment();
  const FrameImage frame = render(g, all, truth, 1.1, 7);
  const RegistrationOptions options;
  const ReferencePyramid pyramid = make_reference_pyramid(m, options);
  FramePyramid scratch;
  const RegistrationResult r =
      register_frame(pyramid, frame, RigidTransform{}, options, "test", scratch);
  EXPECT_LT(rms_error_voxels(g, r.frame_to_reference, truth), 0.1);
  EXPECT_GT(rms_error_voxels(g, RigidTransform{}, truth), 1.0);  // there was something to find
  EXPECT_GT(r.correlation, 0.8);
  // Deterministic: the same inputs give the same transform, bit for bit.
  const RegistrationResult again =
      register_frame(pyramid, frame, RigidTransform{}, options, "test", scratch);
  EXPECT_EQ(again.frame_to_reference, r.frame_to_reference);
}

TEST(Track, LocalShiftsTakeAnOffRegistrationToTheTruth) {
  // Through a transform 0.6° and 0.4 voxel off the true one, the grains' local matches
  // call for the rigid motion that undoes it: fitted to them, the transform lands within
  // a tenth of a voxel of the truth at the grains, and the residual falls with it.
  const GrainTable g = spheres();
  const ReferenceModel m = model_of(g);
  const std::vector<std::uint8_t> all(48, 1);
  const RigidTransform truth = misalignment();
  const FrameImage frame = render(g, all, truth, 1.0, 5);
  const Eigen::Quaterniond q_truth(truth.rotation[0], truth.rotation[1], truth.rotation[2],
                                   truth.rotation[3]);
  const Eigen::Quaterniond q_off =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.6 * M_PI / 180, Eigen::Vector3d::UnitZ())) * q_truth;
  RigidTransform off{{q_off.w(), q_off.x(), q_off.y(), q_off.z()}, truth.translation};
  off.translation[1] += 0.4 * voxel;
  ASSERT_GT(rms_error_voxels(g, off, truth), 0.4);
  const std::vector<GrainShift> shifts = local_shifts(m, FrameSampler(frame, off), g, all);
  EXPECT_GT(shifts.size(), 40u);
  const RigidTransform fitted = fit_to_local_shifts(frame, off, g, shifts);
  EXPECT_LT(rms_error_voxels(g, fitted, truth), 0.1);
  EXPECT_LT(residual_misalignment_voxels(m, FrameSampler(frame, fitted), g, all),
            0.5 * rms_shift_voxels(shifts));
  // Too few matches to fix a motion: the registration is returned as it was.
  EXPECT_EQ(fit_to_local_shifts(frame, off, g, std::span(shifts).first(5)), off);
}

TEST(Track, NormalisationAndCoreMeansTellRemovedFromKept) {
  const GrainTable g = spheres();
  const ReferenceModel m = model_of(g);
  std::vector<std::uint8_t> present(48, 1);
  for (const std::size_t gone : {3u, 17u, 30u, 47u})
    present[gone] = 0;
  const RigidTransform truth = misalignment();
  const double gain = 0.9;
  const FrameImage frame = render(g, present, truth, gain, 11);
  const FrameSampler sampler(frame, truth);
  const std::vector<float> means = core_means(m, sampler);
  const GreyLevels levels = measure_grey_levels(m, sampler, means, "test");
  EXPECT_NEAR(levels.pore, gain * pore, 0.01 * gain * (solid - pore));
  EXPECT_NEAR(levels.solid, gain * solid, 0.01 * gain * (solid - pore));
  const NormalisationParameters targets;
  for (std::size_t r = 0; r < 48; ++r) {
    const double n = normalise_grey(means[r], levels, targets);
    // The core is a voxel inside the surface: pure phase but for the noise.
    EXPECT_NEAR(n, present[r] ? 191.0 : 64.0, 6.0) << r;
  }
  // The residual estimate: ≈ 0 through the true transform, ≈ the shift through a shifted one.
  EXPECT_LT(residual_misalignment_voxels(m, sampler, g, present), 0.1);
  RigidTransform shifted = truth;
  shifted.translation[0] += 0.5 * voxel;
  const FrameSampler off(frame, shifted);
  EXPECT_NEAR(residual_misalignment_voxels(m, off, g, present), 0.5, 0.1);
  // A blank frame has no contrast to normalise: a clear error, naming it.
  FrameImage blank = frame;
  std::fill(blank.grey.begin(), blank.grey.end(), 5.0f);
  const FrameSampler flat(blank, truth);
  try {
    (void)measure_grey_levels(m, flat, core_means(m, flat), "blank.tif");
    FAIL() << "no error";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("blank.tif"), std::string::npos) << e.what();
  }
}

TEST(Track, AGrainThatSlidIntoAVacatedPlaceIsFoundMovedOthersNot) {
  // Grain 17 slides 1.3 mm along x into the place of grain 18, which was dug out (18 is
  // smaller, so the two explanations "17 moved" and "18 moved" are not alike); grain 3 is
  // simply gone.
  GrainTable g = spheres();
  g.equivalent_radius[18] = g.radius[18] = 0.8e-3;
  const ReferenceModel m = model_of(g);
  std::vector<std::uint8_t> present(48, 1);
  present[18] = present[3] = 0;
  std::vector<Eigen::Vector3d> shift(48, Eigen::Vector3d::Zero());
  shift[17] = {1.3e-3, 0, 0};
  const RigidTransform truth = misalignment();
  const FrameImage frame = render(g, present, truth, 1.0, 5, shift);
  const FrameSampler sampler(frame, truth);
  const std::vector<float> raw = core_means(m, sampler);
  const GreyLevels levels = measure_grey_levels(m, sampler, raw, "test");
  const NormalisationParameters targets;
  std::vector<std::size_t> dark;
  std::vector<std::uint8_t> bright(48, 0);
  for (std::size_t r = 0; r < 48; ++r) {
    bright[r] = normalise_grey(raw[r], levels, targets) >= 128 ? 1 : 0;
    if (!bright[r])
      dark.push_back(r);
  }
  ASSERT_EQ(dark, (std::vector<std::size_t>{3, 17, 18}));  // 17's old core is mostly empty
  const std::vector<std::uint8_t> moved =
      moved_grains(g, AvatarSet{}, m, sampler, levels, targets, 128, dark, bright);
  EXPECT_EQ(moved, (std::vector<std::uint8_t>{0, 1, 0}));
  // The same slide into a place still held by a full-sized grain 18 is not a move: a
  // third of 17's core would land inside it.
  const GrainTable full = spheres();
  const ReferenceModel m2 = model_of(full);
  present[18] = 1;
  const FrameImage crowded = render(full, present, truth, 1.0, 5, shift);
  const FrameSampler crowded_sampler(crowded, truth);
  std::vector<std::uint8_t> held(48, 1);
  held[3] = held[17] = 0;
  const std::vector<std::size_t> only17{17};
  EXPECT_EQ(
      moved_grains(full, AvatarSet{}, m2, crowded_sampler, levels, targets, 128, only17, held),
      (std::vector<std::uint8_t>{0}));
}

TEST(Track, RemovalRuleFirstFrameBelowThresholdAndStaysRemoved) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Grains (columns): kept; removed at 3; dips at 2 only; not imaged at 2, gone at 4;
  // never imaged.
  const std::vector<std::vector<float>> n{{190, 185, 190, 188, nan},
                                          {191, 180, 100, nan, nan},
                                          {189, 60, 180, 187, nan},
                                          {190, 70, 185, 65, nan}};
  const std::vector<std::int32_t> frames{1, 2, 3, 4};
  RemovalParameters p;
  EXPECT_EQ(removal_frames(frames, n, p), (std::vector<std::int32_t>{-1, 3, 2, 4, -1}));
  p.confirm_next_frame = true;  // the dip at frame 2 is not confirmed by frame 3
  EXPECT_EQ(removal_frames(frames, n, p), (std::vector<std::int32_t>{-1, 3, -1, 4, -1}));
  p.grey_threshold = 50;
  p.confirm_next_frame = false;
  EXPECT_EQ(removal_frames(frames, n, p), (std::vector<std::int32_t>{-1, -1, -1, -1, -1}));
}

TEST(Track, FramesAreFoundWithTheirGaps) {
  const fs::path dir = fs::temp_directory_path() / ("burrow-frames-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const char* name :
       {"scan_t004.tif", "scan_t001.tif", "scan_t002.tif", "notes.txt", "scan_t007.tif"})
    std::ofstream(dir / name) << "x";
  const FrameSeries s = find_frames(dir);
  ASSERT_EQ(s.frames.size(), 4u);
  EXPECT_EQ(s.frames[0].index, 1);
  EXPECT_EQ(s.frames[3].index, 7);
  EXPECT_EQ(s.missing, (std::vector<std::int32_t>{3, 5, 6}));
  const FrameSeries some = find_frames(dir / "scan_t00?.tif");
  EXPECT_EQ(some.frames.size(), 4u);
  EXPECT_EQ(find_frames(dir / "*4.tif").frames.size(), 1u);
  EXPECT_THROW((void)find_frames(dir / "frame-*.tif"), FileError);
  std::ofstream(dir / "scan_t4.tiff") << "x";  // a second frame 4
  try {
    (void)find_frames(dir);
    FAIL() << "no error";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("both are frame 4"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace burrow::track
