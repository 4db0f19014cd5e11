#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <utility>

#include "meshlod/core/generators.hpp"
#include "meshlod/io/mesh_io.hpp"
#include "skip_under_sanitizers.hpp"

namespace meshlod {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int status = -1;
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};

/// Runs the CLI with `args` (already shell-quoted where needed) and captures stdout, stderr and the exit status.
CliRun run_cli(const std::string& args) {
  const fs::path err_file = fs::temp_directory_path() / ("meshlod_cli_err_" + std::to_string(::getpid()));
  const std::string command = std::string(MESHLOD_CLI_PATH) + " " + args + " 2>" + err_file.string();
  CliRun run;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return run;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) run.out.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  run.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream err(err_file);
  run.err.assign(std::istreambuf_iterator<char>(err), {});
  fs::remove(err_file);
  return run;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("meshlod_cli_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  [[nodiscard]] std::string path(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

TEST_F(Cli, InfoJsonHasTheDocumentedKeysAndTrueTopology) {
  write_mesh(generate::holed_plate(3), path("plate.ply"));
  const CliRun run = run_cli("info --json " + path("plate.ply"));
  ASSERT_EQ(run.status, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  for (const char* key : {"vertices", "faces", "components", "boundary_edges", "boundary_loops", "nonmanifold_edges",
                          "nonmanifold_vertices", "degenerate_faces", "duplicate_faces", "euler_characteristic",
                          "genus", "closed", "manifold", "area", "volume", "bbox_min", "bbox_max"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["genus"], 3);
  EXPECT_EQ(j["euler_characteristic"], -4);
  EXPECT_EQ(j["closed"], true);
  EXPECT_EQ(j["manifold"], true);
  EXPECT_NEAR(j["volume"].get<double>(), 7 * 3 - 3, 1e-9);
}

TEST_F(Cli, InfoReportsNullGenusAndVolumeForAnOpenMesh) {
  write_mesh(generate::grid(4, 4), path("grid.obj"));
  const auto j = nlohmann::json::parse(run_cli("info --json " + path("grid.obj")).out);
  EXPECT_TRUE(j["genus"].is_null());
  EXPECT_TRUE(j["volume"].is_null());
  EXPECT_EQ(j["boundary_loops"], 1);
  EXPECT_EQ(j["boundary_edges"], 16);
}

TEST_F(Cli, CompareOfAPlaneAndItsOffsetGivesTheOffset) {
  auto plane = generate::grid(10, 10);
  write_mesh(plane, path("a.ply"));
  for (Vec3& p : plane.positions) p.z() += 0.125;
  write_mesh(plane, path("b.ply"));
  const CliRun run = run_cli("compare --json --samples 20000 " + path("a.ply") + " " + path("b.ply"));
  ASSERT_EQ(run.status, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  for (const char* side : {"a_to_b", "b_to_a"}) {
    EXPECT_NEAR(j[side]["max"].get<double>(), 0.125, 1e-9);
    EXPECT_NEAR(j[side]["mean"].get<double>(), 0.125, 1e-9);
    EXPECT_NEAR(j[side]["rms"].get<double>(), 0.125, 1e-9);
  }
  EXPECT_NEAR(j["hausdorff"].get<double>(), 0.125, 1e-9);
  EXPECT_NEAR(j["diagonal"].get<double>(), std::sqrt(2.0), 1e-12);
  EXPECT_EQ(j["samples"], 20000);
  // --max-hausdorff turns the figure into a check.
  EXPECT_EQ(run_cli("compare -q --samples 2000 --max-hausdorff 0.05 " + path("a.ply") + " " + path("b.ply")).status,
            1);
}

TEST_F(Cli, CompareCertifyProvesTheOffsetWithAMarginAndFailsBelowIt) {
  write_mesh(generate::grid(10, 10), path("a.ply"));
  auto coarse = generate::grid(3, 7);  // another tessellation of the unit square, 0.125 above
  for (Vec3& p : coarse.positions) p.z() += 0.125;
  write_mesh(coarse, path("b.ply"));
  const double offset = 0.125 / std::sqrt(2.0);  // relative to A's diagonal
  const std::string pair = path("a.ply") + " " + path("b.ply");
  const CliRun run = run_cli("compare --json --samples 2000 --certify " + std::to_string(1.01 * offset) + " " + pair);
  ASSERT_EQ(run.status, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  EXPECT_NEAR(j["hausdorff"].get<double>(), 0.125, 1e-9);  // the old keys are unchanged
  const auto& c = j["certificate"];
  EXPECT_TRUE(c["within"].get<bool>());
  EXPECT_GE(c["upper_bound"].get<double>(), 0.125);
  EXPECT_LE(c["upper_bound"].get<double>(), c["threshold"].get<double>());
  EXPECT_NEAR(c["lower_bound"].get<double>(), 0.125, 1e-12);
  EXPECT_NEAR(c["threshold_relative"].get<double>(), 1.01 * offset, 1e-6);
  EXPECT_EQ(c["a_to_b"]["unproved"], 0);
  EXPECT_EQ(run_cli("compare -q --samples 2000 --certify " + std::to_string(0.999 * offset) + " " + pair).status, 1);
}

TEST_F(Cli, SimplifyJsonReportsTheContractKeys) {
  write_mesh(generate::icosphere(4), path("sphere.ply"));
  const CliRun run = run_cli("simplify --json --ratio 0.1 --measure " + path("sphere.ply") + " " + path("out.obj"));
  ASSERT_EQ(run.status, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  for (const char* key : {"input_faces", "output_faces", "stop_reason", "error", "time_ms", "threads"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["input_faces"], 5120);
  EXPECT_LE(j["output_faces"].get<int>(), 513);
  EXPECT_EQ(j["stop_reason"], "target_ratio");
  EXPECT_EQ(read_mesh(path("out.obj")).face_count(), j["output_faces"].get<std::size_t>());
  EXPECT_EQ(j["measured"]["genus"], 0);
  EXPECT_EQ(j["measured"]["flipped_faces"], 0);
  EXPECT_LT(j["measured"]["hausdorff"].get<double>(), 0.02);
}

TEST_F(Cli, SimplifyKeepsCornerUvsAndTheirSeam) {
  // A planar grid in two UV charts split at a vertex column: u = x left of it, u = x + 10 right of it.
  IndexedMesh mesh = generate::grid(24, 24);
  const BoundingBox box = mesh.bounding_box();
  const double mid = mesh.positions[12].x();  // a vertex of the first row
  ASSERT_GT(mid, box.min.x());
  ASSERT_LT(mid, box.max.x());
  const auto chart_uv = [&](const Vec3& p, bool right) { return Vec2(p.x() + (right ? 10 : 0), p.y()); };
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    const bool right = mesh.positions[t[0]].x() + mesh.positions[t[1]].x() + mesh.positions[t[2]].x() > 3 * mid;
    for (const Index v : t) {
      mesh.corner_uvs.indices.push_back(static_cast<Index>(mesh.corner_uvs.values.size()));
      mesh.corner_uvs.values.push_back(chart_uv(mesh.positions[v], right));
    }
  }
  write_mesh(mesh, path("charts.obj"));
  const CliRun run = run_cli("simplify --json --ratio 0.2 " + path("charts.obj") + " " + path("out.obj"));
  ASSERT_EQ(run.status, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  EXPECT_TRUE(j["rejected"].contains("seam"));
  const IndexedMesh out = read_mesh(path("out.obj"));
  EXPECT_LE(out.face_count(), mesh.face_count() / 4);
  ASSERT_EQ(out.corner_uvs.indices.size(), out.indices.size());
  for (std::size_t f = 0; f < out.face_count(); ++f) {
    const auto t = out.triangle(f);
    const bool right = out.positions[t[0]].x() + out.positions[t[1]].x() + out.positions[t[2]].x() > 3 * mid;
    for (int k = 0; k < 3; ++k) {
      // The grid is flat and each chart's map affine: interpolated UVs must match it (OBJ keeps ~7 digits).
      EXPECT_LT((out.corner_uvs.at_corner(3 * f + k) - chart_uv(out.positions[t[k]], right)).norm(), 1e-5)
          << "face " << f << " corner " << k;
    }
  }
}

TEST_F(Cli, SimplifyColorWeightKeepsAColourBorderAndReportsIt) {
  // A flat grid, red left of x = 0.51 and blue right of it: only the colours tell the halves apart.
  IndexedMesh mesh = generate::grid(40, 40);
  for (const Vec3& p : mesh.positions) mesh.colors.push_back(p.x() < 0.51 ? Color(1, 0, 0, 1) : Color(0, 0, 1, 1));
  write_mesh(mesh, path("two.ply"));
  const auto colour_mean = [&](const std::string& options) {
    const CliRun run = run_cli("simplify --json --measure --ratio 0.1 " + options + " " + path("two.ply") + " " +
                               path("out.ply"));
    EXPECT_EQ(run.status, 0) << run.err;
    const nlohmann::json j = nlohmann::json::parse(run.out);
    EXPECT_EQ(read_mesh(path("out.ply")).colors.size(), j["output_vertices"].get<std::size_t>());
    return j["measured"]["attributes"]["color"]["mean"].get<double>();
  };
  const double plain = colour_mean("");
  const double weighted = colour_mean("--color-weight 0.05");
  EXPECT_LT(weighted, 0.5 * plain) << weighted << " vs " << plain;
  EXPECT_EQ(run_cli("simplify --ratio 0.1 --color-weight=-1 " + path("two.ply") + " " + path("n.ply")).status, 2);
  const CliRun nan = run_cli("simplify --ratio 0.1 --normal-weight nan " + path("two.ply") + " " + path("n.ply"));
  EXPECT_EQ(nan.status, 4);  // through the parser's range check, refused by simplify() as invalid input
  EXPECT_NE(nan.err.find("normal_weight"), std::string::npos) << nan.err;
}

TEST_F(Cli, SimplifyByVertexRemovalAndTriangleCollapse) {
  MESHLOD_SKIP_UNDER_SANITIZERS();
  write_mesh(generate::icosphere(4), path("ball.ply"));
  for (const std::string method : {"vertex-removal", "triangle-collapse"}) {
    const CliRun run = run_cli("simplify --json --measure --ratio 0.1 --method " + method + " " + path("ball.ply") +
                               " " + path(method + ".ply"));
    ASSERT_EQ(run.status, 0) << method << ": " << run.err;
    const nlohmann::json j = nlohmann::json::parse(run.out);
    EXPECT_EQ(j["method"], method);
    EXPECT_EQ(j["stop_reason"], "target_ratio") << method;
    EXPECT_EQ(j["measured"]["genus"], 0) << method;
    EXPECT_EQ(j["measured"]["manifold"], true) << method;
    EXPECT_EQ(j["measured"]["degenerate_faces"], 0) << method;
    EXPECT_EQ(read_mesh(path(method + ".ply")).face_count(), j["output_faces"].get<std::size_t>());
  }
  EXPECT_EQ(run_cli("simplify --method vertex-removal --feature-angle 200 a.ply b.ply").status, 2);
}

// Only qem places vertices where the volume constraint applies; elsewhere the flag would be silently ignored.
TEST_F(Cli, SimplifyRefusesPreserveVolumeOutsideQem) {
  write_mesh(generate::icosphere(2), path("ball.ply"));
  for (const std::string method : {"halfedge", "vertex-removal", "triangle-collapse", "cluster", "pair"}) {
    const std::string out = path(method + ".ply");
    const CliRun run =
        run_cli("simplify --ratio 0.5 --preserve-volume --method " + method + " " + path("ball.ply") + " " + out);
    EXPECT_EQ(run.status, 2) << method;
    EXPECT_NE(run.err.find("--preserve-volume is for --method qem only (got --method " + method + ")"),
              std::string::npos)
        << run.err;
    EXPECT_FALSE(fs::exists(out)) << method;
  }
  const CliRun streamed =
      run_cli("simplify --faces 50 --preserve-volume --out-of-core " + path("ball.ply") + " " + path("s.ply"));
  EXPECT_EQ(streamed.status, 2);
  EXPECT_NE(streamed.err.find("(got --out-of-core)"), std::string::npos) << streamed.err;
  const CliRun qem = run_cli("simplify -q --ratio 0.5 --preserve-volume " + path("ball.ply") + " " + path("q.ply"));
  EXPECT_EQ(qem.status, 0) << qem.err;
  EXPECT_LT(read_mesh(path("q.ply")).face_count(), generate::icosphere(2).face_count());
}

// Each method-specific option is refused, naming the paths that read it, when given to one that would ignore it.
TEST_F(Cli, SimplifyRefusesOptionsTheMethodIgnores) {
  write_mesh(generate::icosphere(2), path("ball.ply"));
  const std::pair<std::string, std::string> refused[] = {
      {"--pair-distance 0.01", "--pair-distance is for --method pair or --out-of-core only (got --method qem)"},
      {"--method pair --cluster-representative graded",
       "--cluster-representative is for --method cluster only (got --method pair)"},
      {"--method halfedge --feature-angle 45",
       "--feature-angle is for --method vertex-removal only (got --method halfedge)"},
      {"--method vertex-removal --boundary-weight 1",
       "--boundary-weight is for --method qem, halfedge, triangle-collapse, pair or --out-of-core only (got --method "
       "vertex-removal)"},
      {"--method cluster --preserve-boundary", "--preserve-boundary is for --method qem, halfedge, vertex-removal, "
                                               "triangle-collapse, pair or --out-of-core only (got --method cluster)"},
      {"--method triangle-collapse --uv-weight 0", "--uv-weight is for --method qem or halfedge only"},
      {"--cluster-faces 100", "--cluster-faces is for --out-of-core only (got --method qem)"},
      {"--out-of-core --normal-weight 1", "--normal-weight is for --method qem or halfedge only (got --out-of-core)"},
      {"--absolute-error", "--absolute-error needs --max-error or --pair-distance"},
  };
  for (const auto& [options, message] : refused) {
    const CliRun run = run_cli("simplify --ratio 0.5 " + options + " " + path("ball.ply") + " " + path("out.ply"));
    EXPECT_EQ(run.status, 2) << options;
    EXPECT_NE(run.err.find("meshlod simplify: " + message), std::string::npos) << options << ": " << run.err;
    EXPECT_FALSE(fs::exists(path("out.ply"))) << options;
  }
  // The options each path does read, --threads everywhere (a resource limit, in issue 3's contract for every
  // method); and the defaults of all the others, which are never refused.
  for (const std::string options :
       {"--method pair --pair-distance 0.01 --preserve-boundary --boundary-weight 5",
        "--method vertex-removal --feature-angle 45 --preserve-boundary", "--method halfedge --threads 2 --uv-weight 0",
        "--method cluster --cluster-representative graded --threads 2", "--method triangle-collapse --threads 1",
        "--out-of-core --pair-distance 0.01 --preserve-boundary --cluster-faces 200"}) {
    fs::remove(path("accepted.ply"));
    const CliRun run =
        run_cli("simplify -q --ratio 0.5 " + options + " " + path("ball.ply") + " " + path("accepted.ply"));
    ASSERT_EQ(run.status, 0) << options << ": " << run.err;
    EXPECT_LT(read_mesh(path("accepted.ply")).face_count(), generate::icosphere(2).face_count()) << options;
  }
}

TEST_F(Cli, SimplifyByPairContractionFusesNearbySpheres) {
  MESHLOD_SKIP_UNDER_SANITIZERS();
  // Two unit spheres whose nearest vertices are 0.01 apart (the second is the first moved by 2.01 p: its vertex −p
  // lands opposite p).
  IndexedMesh two = generate::icosphere(3);
  const std::size_t n = two.positions.size(), corners = two.indices.size();
  const Vec3 p = two.positions[0];
  for (std::size_t v = 0; v < n; ++v) two.positions.push_back(two.positions[v] + 2.01 * p);
  for (std::size_t c = 0; c < corners; ++c) two.indices.push_back(two.indices[c] + static_cast<Index>(n));
  write_mesh(two, path("two.ply"));
  long long euler[2] = {0, 0};
  for (const bool fuse : {false, true}) {
    const std::string out = path(fuse ? "fused.ply" : "apart.ply");
    const CliRun run = run_cli(std::string("simplify --json --measure --ratio 0.2 --method pair") +
                               (fuse ? " --absolute-error --pair-distance 0.2 " : " ") + path("two.ply") + " " + out);
    ASSERT_EQ(run.status, 0) << run.err;
    const nlohmann::json j = nlohmann::json::parse(run.out);
    EXPECT_EQ(j["method"], "pair");
    EXPECT_EQ(j["stop_reason"], "target_ratio");
    EXPECT_EQ(j["measured"]["manifold"], true);
    EXPECT_EQ(j["measured"]["degenerate_faces"], 0);
    EXPECT_EQ(read_mesh(out).face_count(), j["output_faces"].get<std::size_t>());
    // A closed triangle mesh has E = 3F/2: χ = V − F/2.
    euler[fuse] = j["output_vertices"].get<long long>() - j["output_faces"].get<long long>() / 2;
  }
  EXPECT_EQ(euler[0], 4);  // two spheres
  EXPECT_EQ(euler[1], 2);  // one
  const CliRun negative = run_cli("simplify --method pair --pair-distance=-1 " + path("two.ply") + " " + path("n.ply"));
  EXPECT_EQ(negative.status, 2);
  EXPECT_NE(negative.err.find("pair-distance"), std::string::npos) << negative.err;
}

// Rossignac-Borrel's graded representative keeps input positions; Lindstrom's quadric point moves them.
TEST_F(Cli, ClusterRepresentativeSelectsGradedInputVerticesOrQuadricPoints) {
  const IndexedMesh sphere = generate::icosphere(4);
  write_mesh(sphere, path("sphere.ply"));
  const auto farthest_from_input = [&](const std::string& representative) {
    const CliRun run = run_cli("simplify -q --method cluster --ratio 0.1 --cluster-representative " + representative +
                               " " + path("sphere.ply") + " " + path(representative + ".ply"));
    EXPECT_EQ(run.status, 0) << run.err;
    double farthest = 0.0;
    for (const Vec3& p : read_mesh(path(representative + ".ply")).positions) {
      double nearest = std::numeric_limits<double>::infinity();
      for (const Vec3& q : sphere.positions) nearest = std::min(nearest, (p - q).norm());
      farthest = std::max(farthest, nearest);
    }
    return farthest;
  };
  EXPECT_LT(farthest_from_input("graded"), 1e-6);
  EXPECT_GT(farthest_from_input("quadric"), 1e-3);
  EXPECT_EQ(run_cli("simplify --method cluster --cluster-representative mean a.ply b.ply").status, 2);
}

TEST_F(Cli, SimplifyOutOfCoreStreamsABinaryPlyAndReportsThroughputAndMemory) {
  write_mesh(generate::trefoil(), path("knot.ply"));
  const CliRun run = run_cli("simplify --json --faces 500 --out-of-core " + path("knot.ply") + " " + path("out.ply"));
  ASSERT_EQ(run.status, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  for (const char* key : {"input_faces", "output_faces", "stop_reason", "error", "time_ms", "threads", "throughput",
                          "peak_rss_bytes", "clustered_faces", "stages_ms"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["input_faces"].get<std::size_t>(), generate::trefoil().face_count());
  EXPECT_GT(j["clustered_faces"].get<int>(), 500);
  EXPECT_LE(j["output_faces"].get<int>(), 501);
  EXPECT_EQ(read_mesh(path("out.ply")).face_count(), j["output_faces"].get<std::size_t>());
  EXPECT_GT(j["peak_rss_bytes"].get<double>(), 0.0);

  // Usage errors, and bad files named with their place.
  EXPECT_EQ(run_cli("simplify --faces 5 --out-of-core --method cluster a.ply b.ply").status, 2);
  EXPECT_EQ(run_cli("simplify --faces 5 --out-of-core --method qem a.ply b.ply").status, 2);  // even the default, named
  write_mesh(generate::trefoil(), path("ascii.ply"), {.binary = false});
  const CliRun ascii = run_cli("simplify --faces 5 --out-of-core " + path("ascii.ply") + " " + path("b.ply"));
  EXPECT_EQ(ascii.status, 3);
  EXPECT_NE(ascii.err.find("binary PLY only"), std::string::npos) << ascii.err;
  fs::resize_file(path("knot.ply"), fs::file_size(path("knot.ply")) - 7);
  const CliRun cut = run_cli("simplify --faces 5 --out-of-core " + path("knot.ply") + " " + path("b.ply"));
  EXPECT_EQ(cut.status, 3);
  EXPECT_NE(cut.err.find("truncated file"), std::string::npos) << cut.err;
}

TEST_F(Cli, ConvertRoundTripsThroughEveryFormat) {
  write_mesh(generate::torus(16, 8), path("torus.ply"));
  std::string previous = path("torus.ply");
  for (const char* ext : {"obj", "off", "stl", "glb", "gltf", "ply"}) {
    const std::string next = path(std::string("torus_conv.") + ext);
    const CliRun run = run_cli("convert -q " + previous + " " + next);
    ASSERT_EQ(run.status, 0) << ext << ": " << run.err;
    const auto j = nlohmann::json::parse(run_cli("info --json " + next).out);
    EXPECT_EQ(j["faces"], 256) << ext;
    EXPECT_EQ(j["genus"], 1) << ext;
    previous = next;
  }
}

TEST_F(Cli, RepairWeldsASoupIntoAClosedManifold) {
  const auto sphere = generate::icosphere(2);
  IndexedMesh soup;
  for (Index c : sphere.indices) {
    soup.positions.push_back(sphere.positions[c]);
    soup.indices.push_back(static_cast<Index>(soup.positions.size() - 1));
  }
  write_mesh(soup, path("soup.ply"));
  EXPECT_EQ(nlohmann::json::parse(run_cli("info --json " + path("soup.ply")).out)["closed"], false);
  const CliRun run = run_cli("repair --json " + path("soup.ply") + " " + path("fixed.ply"));
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(nlohmann::json::parse(run.out)["output_vertices"], sphere.vertex_count());
  const auto info = nlohmann::json::parse(run_cli("info --json " + path("fixed.ply")).out);
  EXPECT_EQ(info["genus"], 0);
}

TEST_F(Cli, MissingAndMalformedInputsGiveExitCode3AndNameTheFile) {
  CliRun run = run_cli("info " + path("missing.obj"));
  EXPECT_EQ(run.status, 3);
  EXPECT_NE(run.err.find("missing.obj"), std::string::npos) << run.err;

  std::ofstream(path("bad.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n";
  run = run_cli("info " + path("bad.obj"));
  EXPECT_EQ(run.status, 3);
  EXPECT_NE(run.err.find("bad.obj:4"), std::string::npos) << run.err;

  run = run_cli("info " + dir_.string());
  EXPECT_EQ(run.status, 3);
}

TEST_F(Cli, FailedRunLeavesAnExistingOutputUntouched) {
  std::ofstream(path("keep.ply")) << "precious";
  std::ofstream(path("bad.off")) << "OFF\n3 1 0\n0 0 0\n1 0 0\n";  // truncated
  EXPECT_EQ(run_cli("convert " + path("bad.off") + " " + path("keep.ply")).status, 3);
  std::ifstream in(path("keep.ply"));
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "precious");
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_TRUE(entry.path().filename() == "keep.ply" || entry.path().filename() == "bad.off") << entry.path();
  }
}

TEST_F(Cli, UsageErrorsGiveExitCode2AndHelpGivesZero) {
  EXPECT_EQ(run_cli("").status, 2);
  EXPECT_EQ(run_cli("frobnicate").status, 2);
  EXPECT_EQ(run_cli("simplify --ratio 2 a.ply b.ply").status, 2);
  const CliRun help = run_cli("simplify --help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("--max-error"), std::string::npos);
}

/// The upper part of an icosphere: a curved disk (with vertices the faces no longer use).
IndexedMesh spherical_cap() {
  const IndexedMesh sphere = generate::icosphere(3);
  IndexedMesh cap;
  cap.positions = sphere.positions;
  for (std::size_t f = 0; f < sphere.face_count(); ++f) {
    const auto [a, b, c] = sphere.triangle(f);
    if (sphere.positions[a].z() + sphere.positions[b].z() + sphere.positions[c].z() > 0.6) cap.add_triangle(a, b, c);
  }
  return cap;
}

TEST_F(Cli, ParamWritesUvsInTheUnitSquareAndReportsTheDistortion) {
  write_mesh(spherical_cap(), path("cap.ply"));
  double tutte_angle = 0;
  for (const std::string method : {"tutte", "lscm", "arap"}) {
    const std::string out = path(method + ".obj");
    const CliRun run = run_cli("param --json --method " + method + " " + path("cap.ply") + " " + out);
    ASSERT_EQ(run.status, 0) << method << ": " << run.err;
    const auto j = nlohmann::json::parse(run.out);
    for (const char* key : {"input", "output", "method", "vertices", "faces", "boundary_vertices", "iterations",
                            "flipped_triangles", "distortion", "seconds"}) {
      EXPECT_TRUE(j.contains(key)) << method << ": " << key;
    }
    for (const char* key : {"angle_mean", "angle_max", "area_mean", "area_max", "conformal", "mips", "arap"}) {
      EXPECT_TRUE(j["distortion"].contains(key)) << method << ": " << key;
    }
    EXPECT_EQ(j["method"], method);
    EXPECT_EQ(j["flipped_triangles"], 0) << method;
    const IndexedMesh result = read_mesh(out);
    ASSERT_EQ(result.corner_uvs.empty() ? result.uvs.size() : result.corner_uvs.indices.size(),
              result.corner_uvs.empty() ? result.vertex_count() : result.indices.size());
    EXPECT_EQ(result.face_count(), j["faces"].get<std::size_t>());
    const double angle = j["distortion"]["angle_mean"].get<double>();
    if (method == "tutte") tutte_angle = angle;
    if (method == "lscm") {
      EXPECT_LT(angle, 0.5 * tutte_angle);  // the conformal map keeps angles far better
    }
    if (method == "arap") {
      EXPECT_GT(j["iterations"].get<int>(), 0);
    }
  }
  // Tutte with explicit weights and a square boundary: every UV of the written file in [0, 1]².
  ASSERT_EQ(run_cli("param -q --method tutte --weights uniform --boundary square " + path("cap.ply") + " " +
                    path("square.ply"))
                .status,
            0);
  const IndexedMesh square = read_mesh(path("square.ply"));
  ASSERT_EQ(square.uvs.size(), square.vertex_count());
  for (const Vec2& uv : square.uvs) EXPECT_TRUE(uv.minCoeff() >= 0 && uv.maxCoeff() <= 1) << uv.transpose();
}

TEST_F(Cli, ParamRefusesANonDiskWithExitCode4AndAnOutputWithoutUvsWithExitCode2) {
  write_mesh(generate::icosphere(2), path("sphere.ply"));
  CliRun run = run_cli("param " + path("sphere.ply") + " " + path("uv.obj"));
  EXPECT_EQ(run.status, 4);
  EXPECT_NE(run.err.find("closed"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(path("uv.obj")));
  write_mesh(spherical_cap(), path("cap.ply"));
  run = run_cli("param " + path("cap.ply") + " " + path("uv.off"));
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.err.find("UVs"), std::string::npos) << run.err;
  EXPECT_EQ(run_cli("param --method conformal " + path("cap.ply") + " " + path("uv.obj")).status, 2);
}

TEST_F(Cli, RegisterRecoversAKnownRigidTransformAndPrintsIt) {
  IndexedMesh fixed = generate::grid(30, 30);
  for (Vec3& p : fixed.positions) p.z() = 0.15 * std::sin(5 * p.x() + 1) * std::cos(4 * p.y()) + 0.1 * p.x() * p.x();
  write_mesh(fixed, path("fixed.ply"));
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(0.1, Vec3(0.2, 0.6, -0.4).normalized()).toRotationMatrix();
  t.translation() = Vec3(0.05, 0.02, -0.04);
  IndexedMesh moving = fixed;
  for (Vec3& p : moving.positions) p = t.inverse() * p;
  write_mesh(moving, path("moving.ply"));

  const CliRun run = run_cli("register --json " + path("moving.ply") + " " + path("fixed.ply") + " " +
                             path("moved.ply"));
  ASSERT_EQ(run.status, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  for (const char* key : {"transform", "rotation_degrees", "translation", "iterations", "stop_reason", "converged",
                          "rms", "points", "inliers", "history", "seconds"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["converged"], true);
  EXPECT_LT(j["rms"].get<double>(), 1e-8);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(j["transform"][r][c].get<double>(), t.matrix()(r, c), 1e-8) << r << c;
  }
  EXPECT_NEAR(j["rotation_degrees"].get<double>(), 0.1 * 180 / 3.141592653589793, 1e-6);
  const IndexedMesh moved = read_mesh(path("moved.ply"));
  ASSERT_EQ(moved.vertex_count(), fixed.vertex_count());
  for (std::size_t v = 0; v < moved.vertex_count(); ++v) EXPECT_LT((moved.positions[v] - fixed.positions[v]).norm(), 1e-6);

  // The text form prints the 4×4 matrix and the residual.
  const CliRun text = run_cli("register --metric point-to-point " + path("moving.ply") + " " + path("fixed.ply") + " " +
                              path("moved2.ply"));
  ASSERT_EQ(text.status, 0) << text.err;
  EXPECT_NE(text.out.find("residual rms"), std::string::npos) << text.out;
  EXPECT_EQ(std::count(text.out.begin(), text.out.end(), '['), 4) << text.out;
}

TEST_F(Cli, CurvatureWritesAPlyPropertyAndTheGaussBonnetCheck) {
  write_mesh(generate::icosphere(3), path("sphere.ply"));
  CliRun run = run_cli("curvature --json --kind gaussian " + path("sphere.ply") + " " + path("k.ply"));
  ASSERT_EQ(run.status, 0) << run.err;
  auto j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["euler_characteristic"], 2);
  EXPECT_LT(std::abs(j["gauss_bonnet_error"].get<double>()), 1e-9);
  EXPECT_NEAR(j["total_angle_defect"].get<double>(), 4 * 3.141592653589793, 1e-9);
  const IndexedMesh k = read_mesh(path("k.ply"));
  ASSERT_EQ(k.channels.size(), 1u);
  EXPECT_EQ(k.channels[0].name, "gaussian");
  ASSERT_EQ(k.channels[0].values.size(), k.vertex_count());
  for (float value : k.channels[0].values) EXPECT_NEAR(value, 1.0, 0.02);  // K = 1/r² on the unit sphere

  run = run_cli("curvature --json --kind principal " + path("sphere.ply") + " " + path("k12.ply"));
  ASSERT_EQ(run.status, 0) << run.err;
  j = nlohmann::json::parse(run.out);
  ASSERT_EQ(j["channels"].size(), 2u);
  // κ1 = κ2 = 1; a quadric fitted over two rings (radius ≈ 0.16) misses the sphere's quartic term: ≈ 2 % high.
  for (const auto& channel : j["channels"]) EXPECT_NEAR(channel["mean"].get<double>(), 1.0, 0.04) << channel["name"];
  EXPECT_EQ(read_mesh(path("k12.ply")).channels.size(), 2u);
  EXPECT_EQ(run_cli("curvature --kind willmore " + path("sphere.ply") + " " + path("x.ply")).status, 2);
}

TEST_F(Cli, SmoothKeepsTheBoundaryAndTaubinKeepsTheVolume) {
  IndexedMesh grid = generate::grid(16, 16);
  for (std::size_t v = 0; v < grid.vertex_count(); ++v) grid.positions[v].z() = 0.02 * ((v * 7919) % 13) / 13.0;
  write_mesh(grid, path("grid.ply"));
  CliRun run = run_cli("smooth --json --method laplacian --iterations 5 " + path("grid.ply") + " " + path("s.ply"));
  ASSERT_EQ(run.status, 0) << run.err;
  auto j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["fixed_vertices"], 64);
  EXPECT_GT(j["max_displacement"].get<double>(), 0);
  const IndexedMesh smoothed = read_mesh(path("s.ply"));
  for (std::size_t v = 0; v < grid.vertex_count(); ++v) {
    const Vec3& p = grid.positions[v];
    if (p.x() == 0 || p.y() == 0 || p.x() == 1 || p.y() == 1) {
      EXPECT_EQ(smoothed.positions[v], p) << v;
    }
  }
  // Roughness: the summed height differences along the edges.
  double roughness_before = 0, roughness_after = 0;
  for (std::size_t c = 0; c < grid.indices.size(); ++c) {
    const Index a = grid.indices[c], b = grid.indices[c % 3 == 2 ? c - 2 : c + 1];
    roughness_before += std::abs(grid.positions[a].z() - grid.positions[b].z());
    roughness_after += std::abs(smoothed.positions[a].z() - smoothed.positions[b].z());
  }
  EXPECT_LT(roughness_after, 0.5 * roughness_before);

  write_mesh(generate::icosphere(3), path("sphere.ply"));
  run = run_cli("smooth --json --method taubin --iterations 10 " + path("sphere.ply") + " " + path("t.ply"));
  ASSERT_EQ(run.status, 0) << run.err;
  j = nlohmann::json::parse(run.out);
  EXPECT_NEAR(j["volume_after"].get<double>(), j["volume_before"].get<double>(),
              0.02 * j["volume_before"].get<double>());
  EXPECT_EQ(run_cli("smooth --method taubin --mu 0.1 " + path("sphere.ply") + " " + path("t.ply")).status, 4);
}

TEST_F(Cli, SubdivideMultipliesTheFacesAndKeepsTheTopology) {
  write_mesh(generate::icosphere(1), path("ico.ply"));
  CliRun run = run_cli("subdivide --json --scheme loop --iterations 2 " + path("ico.ply") + " " + path("loop.ply"));
  ASSERT_EQ(run.status, 0) << run.err;
  auto j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["input_faces"], 80);
  EXPECT_EQ(j["output_faces"], 80 * 16);
  const auto info = nlohmann::json::parse(run_cli("info --json " + path("loop.ply")).out);
  EXPECT_EQ(info["faces"], 1280);
  EXPECT_EQ(info["genus"], 0);
  EXPECT_EQ(info["manifold"], true);

  // Catmull-Clark writes quads: one per input triangle corner.
  write_mesh(generate::cube(1), path("cube.obj"));
  run = run_cli("subdivide --json --scheme catmull-clark " + path("cube.obj") + " " + path("cc.obj"));
  ASSERT_EQ(run.status, 0) << run.err;
  j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["output_faces"], 3 * j["input_faces"].get<int>());
  const IndexedMesh quads = read_mesh(path("cc.obj"), {.keep_polygons = true});
  EXPECT_EQ(quads.face_count(), j["output_faces"].get<std::size_t>());
  for (std::size_t f = 0; f < quads.face_count(); ++f) EXPECT_EQ(quads.face_size(f), 4u);
  EXPECT_EQ(run_cli("subdivide --scheme kobbelt " + path("ico.ply") + " " + path("x.ply")).status, 2);
}

TEST_F(Cli, LodWritesOneFilePerLevelWithShrinkingFacesAndGrowingErrors) {
  write_mesh(generate::torus(32, 16), path("torus.ply"));
  const CliRun run = run_cli("lod --json --samples 30000 --levels 0.5,f100,e0.05 " + path("torus.ply") + " " +
                             path("t.obj"));
  ASSERT_EQ(run.status, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  ASSERT_EQ(j["levels"].size(), 4u);
  EXPECT_EQ(j["format"], "files");
  for (std::size_t k = 0; k < 4; ++k) {
    const auto& level = j["levels"][k];
    for (const char* key : {"level", "faces", "vertices", "error", "error_absolute", "screen_coverage", "file"}) {
      EXPECT_TRUE(level.contains(key)) << key;
    }
    EXPECT_EQ(read_mesh(path("t_lod" + std::to_string(k) + ".obj")).face_count(), level["faces"].get<std::size_t>());
    if (k > 0) {
      EXPECT_LE(level["faces"].get<int>(), j["levels"][k - 1]["faces"].get<int>());
      EXPECT_GE(level["error"].get<double>(), j["levels"][k - 1]["error"].get<double>());
      EXPECT_LE(level["screen_coverage"].get<double>(), j["levels"][k - 1]["screen_coverage"].get<double>());
    }
  }
  EXPECT_EQ(j["levels"][0]["faces"], 32 * 16 * 2);
  EXPECT_LE(j["levels"][2]["faces"].get<int>(), 101);
  EXPECT_LE(j["levels"][3]["error"].get<double>(), 0.05);
}

TEST_F(Cli, LodWritesOneGltfWithMsftLodAndRejectsBadLevels) {
  write_mesh(generate::icosphere(3), path("ico.ply"));
  const CliRun run = run_cli("lod --json --samples 30000 --levels 0.25,0.05 " + path("ico.ply") + " " + path("l.gltf"));
  ASSERT_EQ(run.status, 0) << run.err;
  std::ifstream file(path("l.gltf"));
  const auto gltf = nlohmann::json::parse(file);
  EXPECT_EQ(gltf["extensionsUsed"][0], "MSFT_lod");
  const auto& root = gltf["nodes"][gltf["scenes"][0]["nodes"][0].get<int>()];
  ASSERT_EQ(root["extensions"]["MSFT_lod"]["ids"].size(), 2u);
  ASSERT_EQ(root["extras"]["MSFT_screencoverage"].size(), 3u);
  const auto& ids = root["extensions"]["MSFT_lod"]["ids"];
  const int mesh0 = root["mesh"].get<int>(), mesh1 = gltf["nodes"][ids[0].get<int>()]["mesh"].get<int>(),
            mesh2 = gltf["nodes"][ids[1].get<int>()]["mesh"].get<int>();
  EXPECT_TRUE(mesh0 != mesh1 && mesh1 != mesh2 && mesh0 != mesh2);  // each level its own mesh
  EXPECT_EQ(read_mesh(path("l.gltf")).face_count(), 1280u);  // a reader without MSFT_lod sees the finest level
  EXPECT_EQ(run_cli("lod --levels 0.5,abc " + path("ico.ply") + " " + path("x.obj")).status, 2);
  EXPECT_EQ(run_cli("lod --levels f0 " + path("ico.ply") + " " + path("x.obj")).status, 2);
  EXPECT_EQ(run_cli("lod " + path("ico.ply") + " " + path("x.obj")).status, 2);  // --levels is required
  EXPECT_FALSE(fs::exists(path("x_lod0.obj")));
}

TEST_F(Cli, MtBuildExtractInfoGiveConformingCutsWithinTheirBound) {
  write_mesh(generate::torus(32, 16), path("torus.ply"));
  CliRun run = run_cli("mt build --json " + path("torus.ply") + " " + path("t.mt"));
  ASSERT_EQ(run.status, 0) << run.err;
  const auto built = nlohmann::json::parse(run.out);
  EXPECT_EQ(built["faces"], 1024);
  // All cores (the default) and one thread write the same file.
  ASSERT_EQ(run_cli("mt build --threads 1 " + path("torus.ply") + " " + path("t1.mt")).status, 0);
  const auto bytes_of = [](const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(bytes_of(path("t1.mt")), bytes_of(path("t.mt")));
  EXPECT_EQ(run_cli("mt build --threads -1 " + path("torus.ply") + " " + path("t1.mt")).status, 2);
  run = run_cli("mt info --json " + path("t.mt"));
  ASSERT_EQ(run.status, 0) << run.err;
  const auto info = nlohmann::json::parse(run.out);
  for (const char* key : {"nodes", "arcs", "triangles", "vertices", "base_faces", "faces", "bytes"}) {
    EXPECT_TRUE(info.contains(key)) << key;
  }
  EXPECT_EQ(info["nodes"], built["nodes"]);
  EXPECT_EQ(info["bytes"].get<std::size_t>(), fs::file_size(path("t.mt")));
  for (const std::string& choice :
       {std::string("--error 0.01"), std::string("--eye 8,0,2 --target 0,0,0 --fov 50 --viewport 640x480 --pixel-error 4")}) {
    run = run_cli("mt extract --json " + choice + " " + path("t.mt") + " " + path("cut.ply"));
    ASSERT_EQ(run.status, 0) << run.err;
    const auto cut = nlohmann::json::parse(run.out);
    EXPECT_LT(cut["faces"].get<int>(), 1024) << choice;
    const auto cut_info = nlohmann::json::parse(run_cli("info --json " + path("cut.ply")).out);
    EXPECT_EQ(cut_info["manifold"], true) << choice;
    EXPECT_EQ(cut_info["genus"], 1) << choice;
    EXPECT_EQ(cut_info["faces"], cut["faces"]) << choice;
    const auto measured =
        nlohmann::json::parse(run_cli("compare --json --samples 50000 " + path("torus.ply") + " " + path("cut.ply")).out);
    EXPECT_LE(measured["hausdorff"].get<double>(),
              cut["error_bound_absolute"].get<double>() * (1 + 1e-9) + 1e-12 * measured["diagonal"].get<double>())
        << choice;
  }
  EXPECT_EQ(run_cli("mt extract " + path("t.mt") + " " + path("x.ply")).status, 2);
  EXPECT_EQ(run_cli("mt extract --eye 1,2 --target 0,0,0 " + path("t.mt") + " " + path("x.ply")).status, 2);
  EXPECT_EQ(run_cli("mt extract --error 0.1 --eye 1,2,3 --target 0,0,0 " + path("t.mt") + " " + path("x.ply")).status, 2);
  EXPECT_EQ(run_cli("mt extract --eye 1,1,1 --target 1,1,1 " + path("t.mt") + " " + path("x.ply")).status, 4);
  EXPECT_EQ(run_cli("mt info " + path("torus.ply")).status, 3);  // not an .mt file
  EXPECT_FALSE(fs::exists(path("x.ply")));
}

TEST_F(Cli, MapsAdaptiveJsonBaseAndParameterization) {
  write_mesh(generate::torus(32, 12), path("torus.ply"));
  const CliRun run = run_cli("maps " + path("torus.ply") + " " + path("remesh.obj") + " --tolerance 0.01 --base " +
                             path("base.obj") + " --param " + path("torus.param") + " --json");
  ASSERT_EQ(run.status, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  for (const char* key : {"levels", "base_faces", "output_faces", "tolerance", "max_error", "time_ms"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["tolerance"].get<double>(), 0.01);
  EXPECT_TRUE(j["bound_met"].get<bool>());
  EXPECT_EQ(j["max_normal_cone"].get<double>(), 75);  // the default cone met the bound: no retry
  EXPECT_GT(j["levels"].get<int>(), 2);
  EXPECT_EQ(read_mesh(path("remesh.obj")).face_count(), j["output_faces"].get<std::size_t>());
  EXPECT_EQ(read_mesh(path("base.obj")).face_count(), j["base_faces"].get<std::size_t>());
  // The guarantee holds for the original vertices, measured by the command itself with compare().
  EXPECT_LE(j["max_vertex_error"].get<double>(), 0.01 * (1 + 1e-6));
  // And for the whole surfaces, proved: the measured distance lies under the certified bound, under ε.
  EXPECT_TRUE(j["bound_certified"].get<bool>());
  EXPECT_LE(j["max_error"].get<double>(), j["max_error_bound"].get<double>());
  EXPECT_LE(j["max_error_bound"].get<double>(), 0.01);
  std::ifstream param(path("torus.param"));
  std::string line;
  std::size_t lines = 0;
  while (std::getline(param, line)) lines += !line.empty() && line[0] != '#';
  EXPECT_EQ(lines, 32u * 12u);
}

TEST_F(Cli, MapsUniformLevelsMultiplyTheBaseByFourPerLevel) {
  write_mesh(generate::icosphere(3), path("sphere.ply"));
  const CliRun run = run_cli("maps " + path("sphere.ply") + " " + path("remesh.ply") +
                             " --uniform-levels 2 --max-normal-cone 50 --json");
  ASSERT_EQ(run.status, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["max_normal_cone"].get<double>(), 50);
  EXPECT_EQ(j["output_faces"].get<std::size_t>(), 16 * j["base_faces"].get<std::size_t>());
  EXPECT_TRUE(j["tolerance"].is_null());
}

TEST_F(Cli, MapsParamUvWritesTheInputWithCornerUvsInTheUnitSquare) {
  const IndexedMesh torus = generate::torus(32, 12);
  write_mesh(torus, path("torus.ply"));
  const CliRun run = run_cli("maps " + path("torus.ply") + " " + path("remesh.ply") + " --uniform-levels 1 --param-uv " +
                             path("uv.obj") + " --json");
  ASSERT_EQ(run.status, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["uv_flipped_faces"].get<std::size_t>(), 0u);
  EXPECT_EQ(j["uv_unplaced_faces"].get<std::size_t>(), 0u);
  EXPECT_GE(j["uv_gutter"].get<double>(), 0);
  const IndexedMesh uv = read_mesh(path("uv.obj"));
  ASSERT_EQ(uv.indices, torus.indices);
  ASSERT_EQ(uv.corner_uvs.indices.size(), torus.indices.size());
  for (std::size_t f = 0; f < uv.face_count(); ++f) {
    const Vec2 a = uv.corner_uvs.at_corner(3 * f), b = uv.corner_uvs.at_corner(3 * f + 1),
               c = uv.corner_uvs.at_corner(3 * f + 2);
    for (const Vec2& q : {a, b, c}) EXPECT_TRUE(q.x() >= 0 && q.x() <= 1 && q.y() >= 0 && q.y() <= 1) << f;
    EXPECT_GT((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x(), 0) << "face " << f << " flipped";
  }
  // Only the formats that store corner UVs; refused before anything is computed or written.
  EXPECT_EQ(run_cli("maps " + path("torus.ply") + " " + path("x.ply") + " --uniform-levels 1 --param-uv " +
                    path("uv.ply")).status, 2);
  EXPECT_FALSE(fs::exists(path("x.ply")));
}

TEST_F(Cli, MapsReorientsShuffledWindingsAndRefusesNonManifoldInput) {
  IndexedMesh sphere = generate::icosphere(3);
  for (std::size_t f = 0; f < sphere.face_count(); f += 3) std::swap(sphere.indices[3 * f + 1], sphere.indices[3 * f + 2]);
  write_mesh(sphere, path("shuffled.ply"));
  const CliRun run = run_cli("maps " + path("shuffled.ply") + " " + path("remesh.ply") + " --tolerance 0.01 --json");
  ASSERT_EQ(run.status, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  EXPECT_GT(j["reoriented_faces"].get<std::size_t>(), 0u);
  EXPECT_TRUE(j["bound_met"].get<bool>());
  EXPECT_EQ(nlohmann::json::parse(run_cli("info --json " + path("remesh.ply")).out)["oriented"], true);
}

TEST_F(Cli, MapsRejectsNonManifoldInputAndMissingModes) {
  write_mesh(generate::edge_fan(3), path("fan.ply"));
  const CliRun bad = run_cli("maps " + path("fan.ply") + " " + path("x.ply") + " --tolerance 0.01");
  EXPECT_EQ(bad.status, 4);
  EXPECT_NE(bad.err.find("non-manifold"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(path("x.ply")));
  write_mesh(generate::icosphere(1), path("s.ply"));
  EXPECT_EQ(run_cli("maps " + path("s.ply") + " " + path("x.ply")).status, 2);
  {
    std::ofstream features(path("f.txt"));
    features << "v 3\ne 1 nope\n";
  }
  const CliRun malformed = run_cli("maps " + path("s.ply") + " " + path("x.ply") + " --tolerance 0.01 --features " +
                                   path("f.txt"));
  EXPECT_EQ(malformed.status, 3);
  EXPECT_NE(malformed.err.find(":2:"), std::string::npos) << malformed.err;
}

TEST_F(Cli, SolidWritesEveryLevelWithTheContractKeysAndABoxAsSixFaces) {
  write_mesh(generate::cube(2), path("box.off"));
  const CliRun run =
      run_cli("solid --json --depth 4 --levels 4,2 --method planar " + path("box.off") + " " + path("p.off"));
  ASSERT_EQ(run.status, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  ASSERT_EQ(j["levels"].size(), 2u);
  for (const auto& level : j["levels"]) {
    for (const char* key : {"level", "octree_nodes", "faces", "error_bound", "max_error", "genus", "components",
                            "manifold"}) {
      EXPECT_TRUE(level.contains(key)) << key;
    }
    EXPECT_EQ(level["faces"], 6);
    EXPECT_EQ(level["genus"], 0);
    EXPECT_EQ(level["components"], 1);
    EXPECT_EQ(level["manifold"], true);
    EXPECT_LE(level["max_error"].get<double>(), level["error_bound"].get<double>());
    const int k = level["level"].get<int>();
    const IndexedMesh written = read_mesh(path("p_" + std::to_string(k) + ".off"), {.keep_polygons = true});
    EXPECT_EQ(written.face_count(), 6u);
  }
  EXPECT_EQ(j["levels"][0]["level"], 2);
  EXPECT_DOUBLE_EQ(j["levels"][0]["error_bound"].get<double>(), 4 * j["levels"][1]["error_bound"].get<double>());
}

TEST_F(Cli, SolidWritesOneLevelToOutAndKeepsTheGenus) {
  write_mesh(generate::torus(48, 24, 1.0, 0.4), path("torus.ply"));
  const CliRun run = run_cli("solid --json --depth 5 --method mc " + path("torus.ply") + " " + path("mc.ply"));
  ASSERT_EQ(run.status, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  ASSERT_EQ(j["levels"].size(), 1u);
  EXPECT_EQ(j["levels"][0]["level"], 5);
  EXPECT_EQ(j["levels"][0]["genus"], 1);
  EXPECT_LE(j["levels"][0]["max_error"].get<double>(), j["levels"][0]["error_bound"].get<double>());
  EXPECT_EQ(read_mesh(path("mc.ply")).face_count(), j["levels"][0]["faces"].get<std::size_t>());
}

TEST_F(Cli, SolidRefusesAnOpenMeshWithExitCode4AndBadLevelsWithExitCode2) {
  write_mesh(generate::grid(4, 4), path("grid.obj"));
  const CliRun open = run_cli("solid --depth 3 " + path("grid.obj") + " " + path("x.off"));
  EXPECT_EQ(open.status, 4);
  EXPECT_NE(open.err.find("not a closed solid"), std::string::npos) << open.err;
  EXPECT_FALSE(fs::exists(path("x.off")));
  write_mesh(generate::cube(1), path("box.off"));
  EXPECT_EQ(run_cli("solid --depth 3 --levels 4 " + path("box.off") + " " + path("x.off")).status, 2);
  EXPECT_EQ(run_cli("solid --depth 3 --method voxels " + path("box.off") + " " + path("x.off")).status, 2);
  EXPECT_EQ(run_cli("solid " + path("box.off") + " " + path("x.off")).status, 2);  // --depth is required
}

TEST_F(Cli, TerrainWritesAQuantizedMeshTileThatCheckVerifiesAndKeepsNoDataHoles) {
  // A 33 x 33 ASCII grid in degrees with a no-data block.
  std::ofstream asc(path("dem.asc"));
  asc << "ncols 33\nnrows 33\nxllcenter 10\nyllcenter 45\ncellsize 0.01\nNODATA_value -9999\n";
  for (int y = 0; y < 33; ++y) {
    for (int x = 0; x < 33; ++x) {
      const bool hole = x >= 10 && x < 16 && y >= 12 && y < 20;
      asc << (hole ? -9999.0 : 50.0 + 10.0 * std::sin(x / 5.0) * std::cos(y / 7.0)) << (x < 32 ? " " : "\n");
    }
  }
  asc.close();
  const CliRun build = run_cli("terrain " + path("dem.asc") + " " + path("tile.terrain") +
                               " --max-error 0.5 --lon-lat --normals --json");
  ASSERT_EQ(build.status, 0) << build.err;
  const auto j = nlohmann::json::parse(build.out);
  for (const char* key : {"faces", "vertices", "max_error", "rms_error", "time_ms", "rectangle"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["format"], "quantized-mesh");
  EXPECT_DOUBLE_EQ(j["rectangle"]["west"].get<double>(), 10.0);
  EXPECT_NEAR(j["rectangle"]["north"].get<double>(), 45.32, 1e-9);
  EXPECT_TRUE(j["rectangle"]["geographic"].get<bool>());
  // Verified on the tile as written, quantization included.
  EXPECT_LE(j["max_error"].get<double>(), 0.5);
  const CliRun check = run_cli("terrain --check " + path("tile.terrain") + " " + path("dem.asc") + " --json");
  ASSERT_EQ(check.status, 0) << check.err;
  const auto c = nlohmann::json::parse(check.out);
  EXPECT_DOUBLE_EQ(c["max_error"].get<double>(), j["max_error"].get<double>());
  EXPECT_EQ(c["faces"], j["faces"]);
  EXPECT_EQ(c["nodata_samples"], 48);
  EXPECT_EQ(run_cli("terrain " + path("dem.asc") + " " + path("x.obj") + " --max-error 1 --normals").status, 2);
  EXPECT_EQ(run_cli("terrain " + path("dem.asc") + " " + path("x.obj")).status, 2);  // neither --max-error nor --faces
  std::ofstream(path("bad.terrain")) << "short";
  const CliRun bad = run_cli("terrain --check " + path("bad.terrain") + " " + path("dem.asc"));
  EXPECT_EQ(bad.status, 3);
  EXPECT_NE(bad.err.find("bad.terrain"), std::string::npos) << bad.err;
}

// A mesh built at a tolerance meets it. Its error, measured in world coordinates, can exceed the tolerance by a few
// ulps of the heights (random integer heights, errors landing exactly on the tolerance): neither the build nor
// --check may fail on that rounding.
TEST_F(Cli, TerrainMeshMeetsItsToleranceDespiteRounding) {
  std::ofstream asc(path("ints.asc"));
  asc << "ncols 40\nnrows 40\nxllcorner 0\nyllcorner 0\ncellsize 0.5\n";
  std::mt19937 random(1);
  for (int i = 0; i < 40 * 40; ++i) asc << random() % 21 << (i % 40 < 39 ? " " : "\n");
  asc.close();
  for (const char* tolerance : {"3", "5"}) {
    const CliRun build = run_cli("terrain " + path("ints.asc") + " " + path("ints.obj") + " --max-error " + tolerance);
    EXPECT_EQ(build.status, 0) << tolerance << ": " << build.err;
    const CliRun check = run_cli("terrain --check " + path("ints.obj") + " " + path("ints.asc") + " --max-error " +
                                 tolerance);
    EXPECT_EQ(check.status, 0) << tolerance << ": " << check.err;
  }
  // In degrees of longitude, 9 significant digits (the text default) move a vertex by ~1 cm, which on these 40 m
  // steps is 5 cm of height (the check below fails at the default); --precision 0 writes the exact coordinates, so
  // the mesh read back meets the tolerance it was built to.
  std::ofstream lonlat(path("lonlat.asc"));
  lonlat << "ncols 40\nnrows 40\nxllcorner -84.4133333333\nyllcorner 36.4\ncellsize 0.000833333333333\n";
  for (int i = 0; i < 40 * 40; ++i) lonlat << 300 + 40 * (random() % 21) << (i % 40 < 39 ? " " : "\n");
  lonlat.close();
  ASSERT_EQ(run_cli("terrain -q --precision 0 " + path("lonlat.asc") + " " + path("lonlat.obj") + " --max-error 0.01")
                .status,
            0);
  const CliRun exact =
      run_cli("terrain --check " + path("lonlat.obj") + " " + path("lonlat.asc") + " --max-error 0.01");
  EXPECT_EQ(exact.status, 0) << exact.err;
}

TEST_F(Cli, TerrainQuantizedMeshTileStaysWithinTheToleranceOnSteepSlopes) {
  // Slopes up to 100 m per sample: moving a vertex by half a quantization step of x, y changes the surface by a
  // few centimetres, enough to push a tile built at exactly the tolerance over it.
  std::ofstream asc(path("steep.asc"));
  asc << "ncols 33\nnrows 33\nxllcenter 10\nyllcenter 45\ncellsize 0.01\nNODATA_value -9999\n";
  for (int y = 0; y < 33; ++y) {
    for (int x = 0; x < 33; ++x) asc << 50.0 + 300.0 * std::sin(x / 3.0) * std::cos(y / 4.0) << (x < 32 ? " " : "\n");
  }
  asc.close();
  for (const double tolerance : {1.0, 2.0}) {
    const CliRun build = run_cli("terrain " + path("steep.asc") + " " + path("steep.terrain") + " --max-error " +
                                 std::to_string(tolerance) + " --lon-lat --json");
    ASSERT_EQ(build.status, 0) << build.err;
    const auto j = nlohmann::json::parse(build.out);
    EXPECT_LE(j["max_error"].get<double>(), tolerance);
    EXPECT_LE(j["build_tolerance"].get<double>(), tolerance);
    const CliRun check = run_cli("terrain --check " + path("steep.terrain") + " " + path("steep.asc") + " --json");
    ASSERT_EQ(check.status, 0) << check.err;
    EXPECT_LE(nlohmann::json::parse(check.out)["max_error"].get<double>(), tolerance);
  }
  // Below what quantization alone adds, no rebuild can meet the tolerance: the tile is written, the exit code says
  // the promise failed.
  const CliRun over = run_cli("terrain " + path("steep.asc") + " " + path("tight.terrain") +
                              " --max-error 0.001 --lon-lat --json");
  EXPECT_EQ(over.status, 1) << over.err;
  EXPECT_GT(nlohmann::json::parse(over.out)["max_error"].get<double>(), 0.001);
  EXPECT_NE(over.err.find("over the tolerance"), std::string::npos) << over.err;
  EXPECT_TRUE(std::filesystem::exists(path("tight.terrain")));
}

TEST_F(Cli, TerrainTileSizeWritesOneSeamlessMeshThatCheckVerifies) {
  std::ofstream asc(path("tiles.asc"));
  asc << "ncols 65\nnrows 65\nxllcenter 500\nyllcenter 4000\ncellsize 30\n";
  for (int y = 0; y < 65; ++y) {
    for (int x = 0; x < 65; ++x) asc << 100.0 + 40.0 * std::sin(x / 4.0) * std::cos(y / 6.0) << (x < 64 ? " " : "\n");
  }
  asc.close();
  for (const std::string method : {"delaunay", "quadtree"}) {
    const CliRun build = run_cli("terrain " + path("tiles.asc") + " " + path("tiles.ply") + " --max-error 0.5 " +
                                 "--tile-size 16 --threads 2 --method " + method + " --json");
    ASSERT_EQ(build.status, 0) << method << ": " << build.err;
    const auto j = nlohmann::json::parse(build.out);
    EXPECT_EQ(j["tiles"], 16);
    EXPECT_EQ(j["tiles_x"], 4);
    EXPECT_EQ(j["tile_size"], 16);
    EXPECT_GT(j["peak_memory_mib"].get<double>(), 0.0);
    EXPECT_EQ(j.contains("border_rounds"), method == "quadtree");
    EXPECT_LE(j["max_error"].get<double>(), 0.5 + 1e-9);
    const CliRun info = run_cli("info --json " + path("tiles.ply"));
    ASSERT_EQ(info.status, 0) << info.err;
    const auto i = nlohmann::json::parse(info.out);
    EXPECT_EQ(i["boundary_loops"], 1) << method;
    EXPECT_EQ(i["components"], 1) << method;
    EXPECT_TRUE(i["manifold"].get<bool>()) << method;
    EXPECT_TRUE(i["oriented"].get<bool>()) << method;
    const CliRun check = run_cli("terrain --check " + path("tiles.ply") + " " + path("tiles.asc") + " --max-error 0.5");
    EXPECT_EQ(check.status, 0) << method << ": " << check.err;
  }
  // Tiling needs a tolerance; the quadtree's tiles must be powers of two dividing the grid.
  EXPECT_EQ(run_cli("terrain " + path("tiles.asc") + " " + path("x.ply") + " --faces 100 --tile-size 16").status, 2);
  const CliRun odd = run_cli("terrain " + path("tiles.asc") + " " + path("x.ply") +
                             " --max-error 1 --tile-size 24 --method quadtree");
  EXPECT_EQ(odd.status, 4);
  EXPECT_NE(odd.err.find("tile size"), std::string::npos) << odd.err;
}

}  // namespace
}  // namespace meshlod
