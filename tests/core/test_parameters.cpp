#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "burrow/error.h"
#include "burrow/params/parameters_io.h"

namespace burrow {
namespace {

TEST(Parameters, DefaultsAreThePapers) {
  const Parameters p;
  EXPECT_DOUBLE_EQ(p.dem.density, 2650);
  EXPECT_DOUBLE_EQ(p.dem.normal_stiffness, 3e4);
  EXPECT_DOUBLE_EQ(p.dem.shear_to_normal_stiffness, 0.8);
  EXPECT_DOUBLE_EQ(p.dem.friction, 0.45);
  EXPECT_DOUBLE_EQ(p.dem.global_damping, 100);
  EXPECT_DOUBLE_EQ(p.dem.restitution, 0.4);
  EXPECT_DOUBLE_EQ(p.bonds.gap_mm, 0.28);
  EXPECT_DOUBLE_EQ(p.bonds.area_mm2, 1);
  EXPECT_EQ(p.bonds.creation_interval_steps, 10);
  EXPECT_DOUBLE_EQ(p.removal.grey_threshold, 128);
  EXPECT_EQ(p.tunnel.samples, 300);
  EXPECT_DOUBLE_EQ(p.tunnel.surface_distance_mm, 2.8);
  EXPECT_NO_THROW(validate(p));
}

TEST(Parameters, CapillaryBondStrengthFollowsTheFormula) {
  // C = (π/2) σ d [2 − ((8/9) ω Gs)^(1/4)], evaluated by hand for the defaults:
  // (π/2)(0.073)(0.0023) = 2.63737e-4 N; (8/9)(0.03)(2.65) = 0.0706667, ^0.25 = 0.515590.
  const double expected = 2.637373e-4 * (2.0 - 0.515590);
  EXPECT_NEAR(capillary_bond_strength(BondParameters{}), expected, 1e-9);
}

TEST(Parameters, TomlRoundTripKeepsEveryValue) {
  Parameters p;
  p.dem.friction = 0.61;
  p.dem.max_contact_nodes = 16;
  p.bonds.enabled = false;
  p.bonds.gap_mm = 0.1234567890123;
  p.seed = 987654321;
  p.tunnel.samples = 42;
  const Parameters back = parameters_from_toml(parameters_to_toml(p));
  EXPECT_EQ(back, p);
  EXPECT_EQ(parameters_from_toml(parameters_to_toml(Parameters{})), Parameters{});
}

TEST(Parameters, MissingKeysKeepDefaultsAndIntegersAreNumbers) {
  const Parameters p = parameters_from_toml("[dem]\nnormal_stiffness = 50000\n");
  EXPECT_DOUBLE_EQ(p.dem.normal_stiffness, 5e4);
  EXPECT_DOUBLE_EQ(p.dem.friction, 0.45);
}

std::string error_of(std::string_view text) {
  try {
    (void)parameters_from_toml(text, "test.toml");
  } catch (const ParameterError& e) {
    return e.what();
  }
  return "";
}

TEST(Parameters, NegativeStiffnessIsRefusedNamingTheKey) {
  const std::string message = error_of("[dem]\nnormal_stiffness = -3.0\n");
  EXPECT_NE(message.find("test.toml"), std::string::npos) << message;
  EXPECT_NE(message.find("dem.normal_stiffness"), std::string::npos) << message;
  EXPECT_NE(message.find("-3"), std::string::npos) << message;
}

TEST(Parameters, NanIsRefusedNamingTheKey) {
  const std::string message = error_of("[dem]\nfriction = nan\n");
  EXPECT_NE(message.find("dem.friction"), std::string::npos) << message;
  EXPECT_NE(message.find("finite"), std::string::npos) << message;
}

TEST(Parameters, UnknownKeysWrongTypesAndSyntaxErrorsAreRefused) {
  EXPECT_NE(error_of("[dem]\nfrction = 0.3\n").find("dem.frction"), std::string::npos);
  EXPECT_NE(error_of("[tunnel]\nsamples = 2.5\n").find("integer"), std::string::npos);
  EXPECT_NE(error_of("[bonds]\nenabled = 1\n").find("true or false"), std::string::npos);
  EXPECT_NE(error_of("[dem\nfriction = 0.3\n").find("test.toml:1"), std::string::npos);
}

TEST(Parameters, ValidateRefusesNanInMemory) {
  Parameters p;
  p.dem.normal_stiffness = std::nan("");
  EXPECT_THROW(validate(p), ParameterError);
  p = Parameters{};
  p.dem.restitution = 1.5;
  EXPECT_THROW(validate(p), ParameterError);
}

TEST(Parameters, SaveAndLoadFile) {
  const auto path = std::filesystem::temp_directory_path() / "burrow-test-params.toml";
  Parameters p;
  p.segmentation.h_maxima_voxels = 2.25;
  save_parameters(p, path);
  EXPECT_EQ(load_parameters(path), p);
  std::filesystem::remove(path);
  EXPECT_THROW((void)load_parameters(path), FileError);
}

}  // namespace
}  // namespace burrow

namespace burrow {
namespace {

// The parameter table of docs/algorithms.md and visit_parameters must name the same keys:
// a field left out of the visitor (so neither TOML nor the app would see it) or a key left
// out of the docs fails here.
TEST(Parameters, EveryParameterIsDocumentedAndEveryDocumentedKeyExists) {
  std::ifstream docs(BURROW_SOURCE_DIR "/docs/algorithms.md");
  ASSERT_TRUE(docs) << "docs/algorithms.md not found";
  std::set<std::string> documented;
  std::string line;
  while (std::getline(docs, line)) {
    if (line.rfind("| `", 0) != 0)
      continue;
    const auto end = line.find('`', 3);
    const std::string key = line.substr(3, end - 3);
    if (key.find('.') != std::string::npos || key == "seed")
      documented.insert(key);
  }
  std::set<std::string> visited;
  Parameters p;
  visit_parameters(
      p, [&](const ParameterSpec& spec, auto&) { visited.insert(std::string(spec.key)); });
  EXPECT_EQ(visited, documented);
}

}  // namespace
}  // namespace burrow
