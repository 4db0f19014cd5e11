#include "meshlod/multires/lod_chain.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <span>
#include <string>

#include "meshlod/core/error.hpp"
#include "meshlod/core/generators.hpp"
#include "meshlod/io/gltf.hpp"
#include "meshlod/metrics/compare.hpp"
#include "meshlod/metrics/mesh_info.hpp"
#include "test_meshes.hpp"

namespace meshlod {
namespace {

constexpr std::size_t kSamples = 60000;

class LodChainSuite : public ::testing::TestWithParam<test::KnownMesh> {};

TEST_P(LodChainSuite, FacesShrinkErrorsGrowAndEachBoundHoldsAgainstTheInput) {
  const auto& known = GetParam();
  LodChainSettings settings{.targets = parse_lod_targets("0.5,0.25,0.1"), .measure_samples = kSamples};
  const LodChain chain = build_lod_chain(known.mesh, settings);
  ASSERT_EQ(chain.levels.size(), 4u);
  EXPECT_EQ(chain.levels[0].mesh.face_count(), known.mesh.face_count());
  EXPECT_EQ(chain.levels[0].error, 0.0);
  for (std::size_t k = 1; k < chain.levels.size(); ++k) {
    const LodLevel& level = chain.levels[k];
    const LodLevel& previous = chain.levels[k - 1];
    // Fewer faces, unless the topology allows no further collapse (the three-holed plate stops at 46 faces).
    EXPECT_TRUE(level.mesh.face_count() < previous.mesh.face_count() ||
                (level.mesh.face_count() == previous.mesh.face_count() &&
                 level.stop_reason == StopReason::no_legal_collapse))
        << "level " << k << ": " << level.mesh.face_count() << " faces after " << previous.mesh.face_count();
    EXPECT_GE(level.error_absolute, previous.error_absolute) << "level " << k;
    EXPECT_LE(level.screen_coverage, previous.screen_coverage) << "level " << k;
    const MeshInfo info = mesh_info(level.mesh);
    EXPECT_TRUE(info.manifold) << "level " << k;
    EXPECT_EQ(info.euler_characteristic, known.euler_characteristic) << "level " << k;
    // The accumulated bound is honest: the distance to the input measured directly (as each step was measured)
    // does not exceed it.
    const CompareResult direct = compare(known.mesh, level.mesh, {.samples = kSamples});
    EXPECT_GE(level.error_absolute, direct.hausdorff) << "level " << k;
    EXPECT_NEAR(level.error, level.error_absolute / chain.diagonal, 1e-15);
    const double side = 2.0 * 0.5 * chain.diagonal * settings.pixel_error / (level.error_absolute * settings.viewport_height);
    EXPECT_DOUBLE_EQ(level.screen_coverage, std::min(1.0, side * side)) << "level " << k;
  }
}

INSTANTIATE_TEST_SUITE_P(Meshes, LodChainSuite, ::testing::ValuesIn(test::manifold_suite()),
                         [](const auto& p) { return p.param.name; });

TEST(LodChain, FaceCountTargetsAreMetAndATargetAboveThePreviousLevelRepeatsIt) {
  const IndexedMesh sphere = generate::icosphere(3);  // 1280 faces
  const LodChain chain = build_lod_chain(sphere, {.targets = parse_lod_targets("f600,f800,f100"), .measure_samples = kSamples});
  ASSERT_EQ(chain.levels.size(), 4u);
  EXPECT_LE(chain.levels[1].mesh.face_count(), 601u);
  EXPECT_GE(chain.levels[1].mesh.face_count(), 600u);
  EXPECT_EQ(chain.levels[2].mesh.indices, chain.levels[1].mesh.indices);
  EXPECT_EQ(chain.levels[2].error_absolute, chain.levels[1].error_absolute);
  EXPECT_LE(chain.levels[3].mesh.face_count(), 101u);
}

TEST(LodChain, ErrorTargetsKeepTheMeasuredBoundBelowTheTarget) {
  const IndexedMesh torus = generate::torus(48, 24);
  const LodChain chain = build_lod_chain(torus, {.targets = parse_lod_targets("e0.002,e0.01"), .measure_samples = kSamples});
  ASSERT_EQ(chain.levels.size(), 3u);
  EXPECT_LE(chain.levels[1].error, 0.002);
  EXPECT_LE(chain.levels[2].error, 0.01);
  EXPECT_LT(chain.levels[1].mesh.face_count(), torus.face_count());
  EXPECT_LT(chain.levels[2].mesh.face_count(), chain.levels[1].mesh.face_count());
}

TEST(LodChain, ParsesTheThreeKindsAndRejectsBadEntries) {
  const auto t = parse_lod_targets("0.5,2000,r0.1,f30,e0.01,1");
  ASSERT_EQ(t.size(), 6u);
  EXPECT_EQ(t[0].kind, LodTarget::Kind::ratio);
  EXPECT_EQ(t[1].kind, LodTarget::Kind::faces);
  EXPECT_EQ(t[1].value, 2000.0);
  EXPECT_EQ(t[2].kind, LodTarget::Kind::ratio);
  EXPECT_EQ(t[3].kind, LodTarget::Kind::faces);
  EXPECT_EQ(t[4].kind, LodTarget::Kind::error);
  EXPECT_EQ(t[5].kind, LodTarget::Kind::ratio);
  for (const char* bad : {"", "0.5,", "abc", "f0", "f2.5", "r1.5", "e-1", "e0", "-0.5", "0.5x", "nan"}) {
    EXPECT_THROW((void)parse_lod_targets(bad), InvalidInput) << bad;
  }
  EXPECT_THROW((void)build_lod_chain(generate::icosphere(1), {}), InvalidInput);
  EXPECT_THROW((void)build_lod_chain(IndexedMesh{}, {.targets = parse_lod_targets("0.5")}), InvalidInput);
  EXPECT_THROW((void)build_lod_chain(generate::icosphere(1), {.targets = parse_lod_targets("0.5"), .pixel_error = 0}),
               InvalidInput);
}

TEST(LodChain, GltfWithMsftLodRoundTripsLevelsAndCoverage) {
  const LodChain chain =
      build_lod_chain(generate::torus(32, 16), {.targets = parse_lod_targets("0.5,0.2,0.05"), .measure_samples = kSamples});
  std::vector<IndexedMesh> meshes;
  std::vector<double> coverage;
  for (const LodLevel& level : chain.levels) {
    meshes.push_back(level.mesh);
    coverage.push_back(level.screen_coverage);
  }
  for (const bool binary : {false, true}) {
    const std::string bytes = write_gltf_lod(meshes, coverage, binary);
    const auto data = std::as_bytes(std::span(bytes));
    const GltfLod lod = read_gltf_lod(data, binary, "lod.gltf", {});
    ASSERT_EQ(lod.levels.size(), meshes.size());
    ASSERT_EQ(lod.screen_coverage, coverage);
    for (std::size_t k = 1; k < coverage.size(); ++k) EXPECT_LE(lod.screen_coverage[k], lod.screen_coverage[k - 1]);
    EXPECT_LT(lod.screen_coverage.back(), lod.screen_coverage.front());
    for (std::size_t k = 0; k < meshes.size(); ++k) {
      EXPECT_EQ(lod.levels[k].indices, meshes[k].indices) << "level " << k;
      ASSERT_EQ(lod.levels[k].positions.size(), meshes[k].positions.size());
      for (std::size_t v = 0; v < meshes[k].positions.size(); ++v) {
        EXPECT_LT((lod.levels[k].positions[v] - meshes[k].positions[v]).norm(), 1e-6);
      }
    }
    for (std::size_t k = 1; k < lod.nodes.size(); ++k) EXPECT_NE(lod.nodes[k], lod.nodes[0]);
    // A plain glTF reader sees only the scene's root, the finest level.
    EXPECT_EQ(read_gltf(data, binary, "lod.gltf", {}).indices, meshes[0].indices);
  }
  EXPECT_THROW((void)write_gltf_lod(meshes, std::span(coverage).first(2), false), InvalidInput);
}

TEST(LodChain, GltfLodReaderRejectsIdsThatNameNoNode) {
  std::vector<IndexedMesh> meshes{generate::icosphere(1), generate::icosphere(0)};
  std::string text = write_gltf_lod(meshes, std::vector<double>{1.0, 0.5}, false);
  const std::string good_ids = "\"ids\":[1]";
  const auto at = text.find(good_ids);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, good_ids.size(), "\"ids\":[9]");
  EXPECT_THROW((void)read_gltf_lod(std::as_bytes(std::span(text)), false, "bad.gltf", {}), IoError);
}

}  // namespace
}  // namespace meshlod
