// Non-local means and the noise estimate on volumes with known noise and a known clean image.

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <random>

#include "burrow/error.h"
#include "burrow/segment/denoise.h"

namespace burrow {
namespace {

// A ball of grey 200 (radius 9 voxels) in grey 50, plus Gaussian noise of `sigma`; the
// clean image in `clean`.
Volume noisy_ball(double sigma, std::vector<float>& clean, std::uint32_t seed = 7) {
  Volume v = Volume::allocate({40, 40, 40}, {1e-4, 1e-4, 1e-4}, VoxelType::float32);
  std::mt19937 random(seed);
  std::normal_distribution<float> noise(0.0f, static_cast<float>(sigma));
  auto values = v.as<float>();
  clean.resize(values.size());
  for (std::int64_t k = 0, q = 0; k < 40; ++k)
    for (std::int64_t j = 0; j < 40; ++j)
      for (std::int64_t i = 0; i < 40; ++i, ++q) {
        const float c = std::hypot(i - 19.5, j - 19.5, k - 19.5) < 9 ? 200.0f : 50.0f;
        clean[static_cast<std::size_t>(q)] = c;
        values[static_cast<std::size_t>(q)] = c + noise(random);
      }
  return v;
}

double rms_error(std::span<const float> got, const std::vector<float>& clean) {
  double sum = 0;
  for (std::size_t i = 0; i < clean.size(); ++i)
    sum += (double(got[i]) - clean[i]) * (double(got[i]) - clean[i]);
  return std::sqrt(sum / double(clean.size()));
}

TEST(NoiseEstimate, RecoversTheSigmaOfGaussianNoiseBesideEdges) {
  std::vector<float> clean;
  for (const double sigma : {2.0, 10.0, 25.0}) {
    const Volume v = noisy_ball(sigma, clean);
    EXPECT_NEAR(segment::estimate_noise_sigma(v), sigma, 0.07 * sigma) << sigma;
  }
}

TEST(NonLocalMeans, RemovesNoiseAndKeepsTheEdge) {
  std::vector<float> clean;
  const Volume v = noisy_ball(15, clean);
  const double before = rms_error(v.as<float>(), clean);
  EXPECT_NEAR(before, 15, 0.5);
  const segment::NonLocalMeansResult r = segment::non_local_means(v);
  EXPECT_NEAR(r.noise_sigma, 15, 1.0);
  const double after = rms_error(r.denoised.as<float>(), clean);
  EXPECT_LT(after, 0.35 * before) << after;
  // The edge stays where it was: thresholded halfway, the ball keeps its voxel count within
  // 1 % and fewer than 1 % of its voxels change side.
  const auto out = r.denoised.as<float>();
  std::size_t ball = 0, kept = 0, wrong = 0;
  for (std::size_t i = 0; i < clean.size(); ++i) {
    ball += clean[i] > 125 ? 1 : 0;
    kept += out[i] > 125 ? 1 : 0;
    wrong += (out[i] > 125) != (clean[i] > 125) ? 1 : 0;
  }
  EXPECT_NEAR(double(kept), double(ball), 0.01 * double(ball));
  EXPECT_LT(double(wrong), 0.01 * double(ball)) << wrong << " of " << ball;
}

TEST(NonLocalMeans, AConstantScanStaysConstant) {
  Volume v = Volume::allocate({12, 10, 9}, {1e-4, 1e-4, 1e-4}, VoxelType::uint16);
  for (auto& x : v.as<std::uint16_t>())
    x = 1234;
  // No noise to estimate: the scan comes back as it was.
  EXPECT_EQ(segment::non_local_means(v).denoised, v);
  segment::NonLocalMeansOptions o;
  o.noise_sigma = 5;
  const auto r = segment::non_local_means(v, o);
  EXPECT_EQ(r.denoised.type, VoxelType::uint16);
  for (const auto x : r.denoised.as<std::uint16_t>())
    ASSERT_EQ(x, 1234);
}

TEST(NonLocalMeans, TheSameForAnySlabSizeAndThreadCount) {
  std::vector<float> clean;
  const Volume v = noisy_ball(15, clean);
  segment::NonLocalMeansOptions whole;
  whole.slab_slices = 40;
  const Volume reference = segment::non_local_means(v, whole).denoised;
  segment::NonLocalMeansOptions thin;
  thin.slab_slices = 7;
  EXPECT_EQ(segment::non_local_means(v, thin).denoised, reference);
  const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  EXPECT_EQ(segment::non_local_means(v).denoised, reference);
}

TEST(NonLocalMeans, BadOptionsAreRefusedNamingThem) {
  std::vector<float> clean;
  const Volume v = noisy_ball(5, clean);
  segment::NonLocalMeansOptions o;
  o.strength = std::nan("");
  EXPECT_THROW((void)segment::non_local_means(v, o), ParameterError);
  o = {};
  o.search_radius = 0;
  try {
    (void)segment::non_local_means(v, o);
    ADD_FAILURE() << "a search radius of 0 was accepted";
  } catch (const ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("search radius"), std::string::npos) << e.what();
  }
  Volume header_only = v;
  header_only.voxels = {};
  header_only.source_path = "big.tif";
  EXPECT_THROW((void)segment::non_local_means(header_only), FileError);
}

}  // namespace
}  // namespace burrow
