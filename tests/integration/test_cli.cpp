#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "meshlod/core/generators.hpp"
#include "meshlod/io/mesh_io.hpp"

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

}  // namespace
}  // namespace meshlod
