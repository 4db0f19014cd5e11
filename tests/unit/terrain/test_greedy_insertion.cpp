#include "meshlod/terrain/greedy_insertion.hpp"

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include <gtest/gtest.h>

#include "meshlod/terrain/terrain_error.hpp"
#include "terrain_test_support.hpp"

namespace meshlod {
namespace {

// Every sample is covered, the verified error never exceeds the tolerance, and agrees with what the builder
// reports; the mesh is a consistent triangle mesh oriented upwards.
void expect_verified(const GreedyResult& r, const HeightField& f, double tolerance) {
  ASSERT_NO_THROW(check_consistent(r.mesh));
  const TerrainErrorReport report = measure_terrain_error(r.mesh, f);
  EXPECT_EQ(report.uncovered_samples, 0u);
  EXPECT_LE(report.max_error, tolerance + 1e-9) << "at " << report.worst_column << ", " << report.worst_row;
  EXPECT_NEAR(report.max_error, r.max_error, 1e-6);
  EXPECT_LE(report.rms_error, report.max_error);
  double area = 0;
  for (std::size_t t = 0; t < r.mesh.face_count(); ++t) {
    const auto tri = r.mesh.triangle(t);
    const Vec3 &a = r.mesh.positions[tri[0]], &b = r.mesh.positions[tri[1]], &c = r.mesh.positions[tri[2]];
    const double z = (b - a).cross(c - a).z();
    EXPECT_GT(z, 0.0) << "face " << t << " is not counter-clockwise seen from above";
    area += 0.5 * z;
  }
  const double expected = static_cast<double>(f.width() - 1) * static_cast<double>(f.height() - 1) *
                          std::abs(f.geo.cell_x * f.geo.cell_y);
  EXPECT_NEAR(area, expected, 1e-6 * expected);
}

TEST(GreedyInsertion, VerifiedErrorWithinToleranceOnRandomFields) {
  unsigned seed = 1;
  for (const auto& [w, h] : {std::pair<std::size_t, std::size_t>{2, 2}, {3, 2}, {17, 17}, {37, 53}, {100, 64}, {129, 129}}) {
    for (double tol : {0.0, 0.5, 2.0, 10.0}) {
      const HeightField f = terrain_test::random_field(w, h, seed++, 2.0);
      const GreedyResult r = greedy_insertion(f, {.max_error = tol});
      SCOPED_TRACE(testing::Message() << w << "x" << h << " tol " << tol);
      expect_verified(r, f, tol);
      EXPECT_LE(r.max_error, tol);
      if (tol == 0.0) {
        EXPECT_EQ(r.stop_reason, TerrainStopReason::exact);
      }
    }
  }
}

TEST(GreedyInsertion, GeoreferencedOutputCoordinates) {
  HeightField f = terrain_test::random_field(30, 20, 5);
  f.geo = {.origin_x = 500000, .origin_y = 4100000, .cell_x = 10, .cell_y = -10};
  const GreedyResult r = greedy_insertion(f, {.max_error = 1.0});
  expect_verified(r, f, 1.0);
  BoundingBox box = r.mesh.bounding_box();
  EXPECT_DOUBLE_EQ(box.min.x(), 500000);
  EXPECT_DOUBLE_EQ(box.max.x(), 500290);
  EXPECT_DOUBLE_EQ(box.max.y(), 4100000);
  EXPECT_DOUBLE_EQ(box.min.y(), 4099810);
}

TEST(GreedyInsertion, FaceBudgetIsNeverExceeded) {
  const HeightField f = terrain_test::random_field(65, 65, 9, 5.0);
  for (std::size_t faces : {2u, 3u, 10u, 101u, 1000u}) {
    const GreedyResult r = greedy_insertion(f, {.max_faces = faces});
    EXPECT_LE(r.mesh.face_count(), faces);
    EXPECT_GE(r.mesh.face_count() + 2, std::min<std::size_t>(faces, r.mesh.face_count() + 2));
    EXPECT_EQ(r.stop_reason, TerrainStopReason::max_faces);
    const TerrainErrorReport report = measure_terrain_error(r.mesh, f);
    EXPECT_NEAR(report.max_error, r.max_error, 1e-6);
  }
}

TEST(GreedyInsertion, SequenceExtractsEveryLevelWithItsError) {
  const HeightField f = terrain_test::random_field(80, 60, 13, 3.0);
  const GreedyResult r = greedy_insertion(f, {.max_error = 0.25, .remove_redundant_vertices = false});
  const TerrainSequence& seq = r.sequence;
  ASSERT_EQ(seq.finest_level(), r.mesh.vertex_count());
  // The finest level is the result itself.
  const IndexedMesh finest = seq.extract(seq.finest_level());
  EXPECT_EQ(finest.face_count(), r.mesh.face_count());
  auto canonical = [](const IndexedMesh& m) {
    std::set<std::array<Index, 3>> tris;
    for (std::size_t t = 0; t < m.face_count(); ++t) {
      auto tri = m.triangle(t);
      std::rotate(tri.begin(), std::min_element(tri.begin(), tri.end()), tri.end());
      tris.insert(tri);
    }
    return tris;
  };
  EXPECT_EQ(canonical(finest), canonical(r.mesh));
  for (double e : {20.0, 8.0, 3.0, 1.0, 0.25}) {
    const std::size_t level = seq.level_for_error(e);
    const IndexedMesh mesh = seq.extract(level);
    const TerrainErrorReport report = measure_terrain_error(mesh, f);
    EXPECT_EQ(report.uncovered_samples, 0u);
    EXPECT_LE(report.max_error, e + 1e-9) << e;
    EXPECT_NEAR(report.max_error, seq.level_error[level], 1e-6);
    EXPECT_EQ(mesh.face_count(), seq.level_faces[level]);
    if (level > seq.base_level()) {
      EXPECT_GT(seq.level_error[level - 1], e);
    }
  }
  for (std::size_t faces : {2u, 50u, 333u}) {
    const std::size_t level = seq.level_for_faces(faces);
    EXPECT_LE(seq.extract(level).face_count(), faces);
  }
  EXPECT_THROW((void)seq.extract(3), InvalidInput);
  EXPECT_THROW((void)seq.extract(seq.finest_level() + 1), InvalidInput);
}

TEST(GreedyInsertion, SequenceSaveLoadRoundTripAndCorruptFiles) {
  HeightField f = terrain_test::random_field(40, 30, 21, 3.0);
  f.geo = {.origin_x = 1, .origin_y = 2, .cell_x = 3, .cell_y = -4};
  const GreedyResult r = greedy_insertion(f, {.max_error = 0.5});
  const auto path = std::filesystem::temp_directory_path() / "meshlod_terrain_seq.mlts";
  r.sequence.save(path);
  const TerrainSequence loaded = TerrainSequence::load(path);
  EXPECT_EQ(loaded.vertices.size(), r.sequence.vertices.size());
  EXPECT_EQ(loaded.triangles.size(), r.sequence.triangles.size());
  EXPECT_EQ(loaded.level_error, r.sequence.level_error);
  for (std::size_t level : {std::size_t{4}, std::size_t{20}, loaded.finest_level()}) {
    const IndexedMesh a = loaded.extract(level), b = r.sequence.extract(level);
    EXPECT_EQ(a.indices, b.indices);
    EXPECT_EQ(a.positions, b.positions);
  }
  // Truncated and corrupted copies are rejected.
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto write = [&](const std::string& content) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << content;
  };
  write(bytes.substr(0, bytes.size() - 7));
  EXPECT_THROW((void)TerrainSequence::load(path), IoError);
  std::string bad = bytes;
  bad[0] = 'X';
  write(bad);
  EXPECT_THROW((void)TerrainSequence::load(path), IoError);
  bad = bytes;
  bad[bad.size() - 9] = '\x7f';  // the high byte of a vertex index of the last triangle
  write(bad);
  EXPECT_THROW((void)TerrainSequence::load(path), IoError);
  std::filesystem::remove(path);
}

TEST(GreedyInsertion, NoDataIsExcludedNotZero) {
  HeightField f = terrain_test::random_field(50, 40, 17, 1.0);
  for (std::size_t y = 10; y < 20; ++y) {
    for (std::size_t x = 15; x < 30; ++x) f.set_valid(x, y, false);
  }
  const GreedyResult r = greedy_insertion(f, {.max_error = 1.0});
  const TerrainErrorReport report = measure_terrain_error(r.mesh, f);
  EXPECT_LE(report.max_error, 1.0 + 1e-9);
  EXPECT_EQ(report.nodata_samples, 150u);
  // Had the hole been treated as height 0, the builder would have inserted vertices in it to follow the pit.
  for (const Vec3& p : r.mesh.positions) {
    const bool in_hole = p.x() >= 15 && p.x() < 30 && -p.y() >= 10 && -p.y() < 20;
    EXPECT_FALSE(in_hole) << p.transpose();
  }
}

TEST(GreedyInsertion, NoDataHoleAndBorderFromAnAsciiGridAreHolesInTheMesh) {
  const HeightField f = terrain_test::holed_field(23);
  ASSERT_GT(f.invalid_count(), 700u);
  for (double tolerance : {0.5, 2.0}) {
    const GreedyResult r = greedy_insertion(f, {.max_error = tolerance});
    const TerrainErrorReport report = measure_terrain_error(r.mesh, f);
    EXPECT_LE(report.max_error, tolerance + 1e-9);
    EXPECT_LE(r.max_error, tolerance + 1e-9);
    EXPECT_EQ(report.nodata_samples, f.invalid_count());
    const std::size_t uncovered = terrain_test::expect_holes_respected(r.mesh, f);
    EXPECT_EQ(uncovered, report.uncovered_samples);
    // Only samples on the no-data border can be lost (vertices of cells the diagonal cut off).
    EXPECT_LT(uncovered, terrain_test::nodata_border_samples(f) / 4) << tolerance;
  }
  const GreedyResult budget = greedy_insertion(f, {.max_faces = 500});
  EXPECT_LE(budget.mesh.face_count(), 500u);
  (void)terrain_test::expect_holes_respected(budget.mesh, f);
  EXPECT_NEAR(measure_terrain_error(budget.mesh, f).max_error, budget.max_error, 1e-9);
}

TEST(GreedyInsertion, RealTileMatchesThePeersTriangleCounts) {
  const auto tile = terrain_test::real_tile();
  if (!tile) GTEST_SKIP() << "shared terrain tile not found";
  const HeightField f = tile->extended(513, 513);  // as the peers' figures were measured
  // delatin / hmm: 5,251 / 856 / 164 triangles at 1 / 5 / 20 m.
  for (const auto& [tol, delatin] : {std::pair{1.0, 5251u}, {5.0, 856u}, {20.0, 164u}}) {
    const GreedyResult r = greedy_insertion(f, {.max_error = tol});
    SCOPED_TRACE(testing::Message() << "tolerance " << tol);
    const TerrainErrorReport report = measure_terrain_error(r.mesh, f);
    EXPECT_LE(report.max_error, tol + 1e-9);
    EXPECT_EQ(report.uncovered_samples, 0u);
    EXPECT_LE(r.mesh.face_count(), delatin) << "no more triangles than delatin";
    RecordProperty("faces_" + std::to_string(static_cast<int>(tol)), static_cast<int>(r.mesh.face_count()));
  }
}

}  // namespace
}  // namespace meshlod
