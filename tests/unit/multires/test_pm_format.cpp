#include "meshlod/multires/pm_format.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "meshlod/core/error.hpp"
#include "meshlod/metrics/mesh_info.hpp"
#include "multires/corrupt_bytes.hpp"
#include "multires/face_sets.hpp"
#include "test_meshes.hpp"

namespace meshlod {
namespace {

using test::canonical;
using test::face_set;
using test::Tri;

// Encodes `pm` (built from input_mesh), decodes it and checks levels 0, n/3 and n against the original.
void expect_round_trip(const IndexedMesh& input_mesh, ProgressiveMesh pm) {
  const auto bytes = encode_progressive_mesh(pm, {.position_bits = 14});
  PmFileInfo info;
  ProgressiveMesh back = decode_progressive_mesh(bytes, "memory.pm", &info);
  ASSERT_EQ(back.split_count(), pm.split_count());
  EXPECT_FALSE(info.truncated);
  EXPECT_EQ(info.bytes, bytes.size());
  const std::size_t n = pm.split_count();
  for (std::size_t k : {std::size_t{0}, n / 3, n}) {
    const IndexedMesh a = pm.extract(k);
    const IndexedMesh b = back.extract(k);
    ASSERT_EQ(face_set(a), face_set(b)) << "level " << k;
    ASSERT_EQ(a.vertex_count(), b.vertex_count());
    for (std::size_t v = 0; v < a.vertex_count(); ++v) {
      for (int c = 0; c < 3; ++c) {
        ASSERT_LE(std::abs(a.positions[v][c] - b.positions[v][c]), 0.5 * info.quantization_step * 1.000001);
      }
    }
    EXPECT_NEAR(back.level_error(k), pm.level_error(k), 0.05 * pm.level_error(k));
  }
  // The full level is the input (through the birth indices).
  const IndexedMesh full = back.extract(n);
  std::multiset<Tri> input;
  for (std::size_t f = 0; f < input_mesh.face_count(); ++f) input.insert(canonical(input_mesh.triangle(f)));
  std::multiset<Tri> mapped;
  for (std::size_t f = 0; f < full.face_count(); ++f) {
    const Tri t = full.triangle(f);
    mapped.insert(canonical({pm.vertex_origin()[t[0]], pm.vertex_origin()[t[1]], pm.vertex_origin()[t[2]]}));
  }
  EXPECT_EQ(mapped, input);
}

class PmFormatSuite : public ::testing::TestWithParam<test::KnownMesh> {};

TEST_P(PmFormatSuite, RoundTripGivesEveryLevelBackWithinTheQuantizationBound) {
  expect_round_trip(GetParam().mesh, ProgressiveMesh::build(GetParam().mesh));
}

// qem moves the split vertex at every collapse: the only case where version 2's prediction reads the split vertex's
// coarse position before the split moves it back.
TEST_P(PmFormatSuite, QemBuildRoundTripsToo) {
  const ProgressiveMeshSettings qem{.simplify = {.method = SimplifyMethod::qem, .target_faces = 1}};
  expect_round_trip(GetParam().mesh, ProgressiveMesh::build(GetParam().mesh, qem));
}

TEST_P(PmFormatSuite, EveryPrefixDecodesToAValidCoarserMesh) {
  const auto& known = GetParam();
  ProgressiveMesh pm = ProgressiveMesh::build(known.mesh);
  const auto bytes = encode_progressive_mesh(pm);
  PmFileInfo full_info;
  (void)decode_progressive_mesh(bytes, "full.pm", &full_info);
  std::size_t previous = 0;
  for (std::size_t cut = full_info.base_bytes; cut <= bytes.size(); cut += std::max<std::size_t>(1, bytes.size() / 23)) {
    PmFileInfo info;
    ProgressiveMesh part = decode_progressive_mesh(std::span(bytes).first(cut), "prefix.pm", &info);
    EXPECT_GE(part.split_count(), previous);
    previous = part.split_count();
    part.set_level(part.split_count());
    const IndexedMesh m = part.mesh();
    const MeshInfo mi = mesh_info(m);
    EXPECT_TRUE(mi.manifold) << "cut " << cut;
    EXPECT_EQ(mi.euler_characteristic, known.euler_characteristic) << "cut " << cut;
    EXPECT_EQ(mi.degenerate_faces, 0u);
    EXPECT_EQ(face_set(m), face_set(pm.extract(part.split_count())));
  }
}

INSTANTIATE_TEST_SUITE_P(Meshes, PmFormatSuite, ::testing::ValuesIn(test::manifold_suite()),
                         [](const auto& p) { return p.param.name; });

TEST(PmFormat, MalformedFilesGiveIoErrorNeverACrash) {
  ProgressiveMesh pm = ProgressiveMesh::build(generate::torus(24, 12));
  const auto good = encode_progressive_mesh(pm);
  const auto expect_io_error = [](std::span<const std::byte> data) {
    try {
      const auto r = decode_progressive_mesh(data, "bad.pm");
      (void)r;
    } catch (const IoError& e) {
      EXPECT_EQ(e.path(), "bad.pm");
      EXPECT_TRUE(e.where().byte_offset.has_value());
    }
  };
  auto bad = good;
  bad[0] = std::byte{'X'};
  EXPECT_THROW({ const auto r = decode_progressive_mesh(bad, "bad.pm"); (void)r; }, IoError);
  expect_io_error(bad);
  EXPECT_THROW({ const auto r = decode_progressive_mesh(std::span(good).first(40), "bad.pm"); (void)r; }, IoError);
  // Random corruption anywhere: either a valid (different) mesh or IoError.
  std::uint32_t state = 12345;
  for (int trial = 0; trial < 300; ++trial) {
    bad = good;
    test::corrupt_bytes(bad, 1 + trial % 4, state);
    expect_io_error(bad);
  }
}

TEST(PmFormat, RefusesAVersionOneFileAndSaysToRebuildIt) {
  auto old = encode_progressive_mesh(ProgressiveMesh::build(generate::icosphere(1)));
  old[8] = std::byte{1};  // version 1 predicted and coded split positions differently
  try {
    const auto r = decode_progressive_mesh(old, "old.pm");
    (void)r;
    ADD_FAILURE() << "a version-1 file was decoded";
  } catch (const IoError& e) {
    EXPECT_EQ(e.where().byte_offset, std::optional<std::uint64_t>(8));
    EXPECT_NE(std::string(e.what()).find("unsupported .pm version 1"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("rebuild"), std::string::npos);
  }
}

TEST(PmFormat, RejectsBadSettings) {
  ProgressiveMesh pm = ProgressiveMesh::build(generate::icosphere(1));
  EXPECT_THROW({ const auto r = encode_progressive_mesh(pm, {.position_bits = 30}); (void)r; }, InvalidInput);
}

}  // namespace
}  // namespace meshlod
