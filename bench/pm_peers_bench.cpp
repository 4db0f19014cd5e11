// Progressive meshes beside their peers, in one process on the same inputs: bits per vertex at 14-bit position
// quantization, refinement rate (vertex splits per second of CPU time over the whole base → full range) and decode
// time of
//   - meshlod's .pm (ProgressiveMesh::build, encode/decode_progressive_mesh);
//   - OpenMesh's .pm written by OpenMesh-mkbalancedpm (libopenmesh-apps), refined the way OpenMesh's ProgViewer
//     does it: add_vertex(p) + TriMesh::vertex_split(v0, v1, vl, vr) per record (normal updates excluded);
//   - Draco (single rate, no progressive mode): positions + connectivity at 14 bits, speeds 0, 5 (default), 10.
// Times are the best of a few runs (the machine is shared), as CPU time of this process.
//
//   meshlod_bench_pm_peers [mesh.off ...]   (default: armadillo and bunny00 from scripts/fetch-data.sh's cache)
#include <time.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>
#include <fmt/format.h>

#include "meshlod/io/mesh_io.hpp"
#include "meshlod/multires/pm_format.hpp"
#include "meshlod/multires/progressive_mesh.hpp"

namespace {

using meshlod::IndexedMesh;

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The best CPU time of `reps` calls of f() (setup() before each, untimed).
template <typename Setup, typename F>
double best_of(int reps, Setup setup, F f) {
  double best = 1e30;
  for (int r = 0; r < reps; ++r) {
    setup();
    const double a = cpu_seconds();
    f();
    best = std::min(best, cpu_seconds() - a);
  }
  return best;
}

double bits_per_vertex(std::size_t bytes, std::size_t vertices) {
  return 8.0 * static_cast<double>(bytes) / static_cast<double>(vertices);
}

struct Figures {
  std::size_t bytes = 0;
  double refine_rate = 0;  // vertex splits / s (0: not measured)
};

Figures run_meshlod(const IndexedMesh& mesh) {
  using namespace meshlod;
  const double b0 = cpu_seconds();
  ProgressiveMesh pm = ProgressiveMesh::build(mesh);
  const double build = cpu_seconds() - b0;
  const auto bytes = encode_progressive_mesh(pm, {.position_bits = 14});
  const std::size_t n = pm.split_count();
  const double refine = best_of(5, [&] { pm.set_level(0); }, [&] { pm.refine(n); });
  const double decode = best_of(3, [] {}, [&] { (void)decode_progressive_mesh(bytes, "memory"); });
  const double extract = best_of(3, [&] { pm.set_level(0); }, [&] { (void)pm.extract(n); });
  fmt::print("  meshlod .pm  : {:8} bytes = {:6.2f} bits/vertex, base {} faces, {} splits; build {:.0f} ms\n",
             bytes.size(), bits_per_vertex(bytes.size(), mesh.vertex_count()), pm.base_faces(), n, 1e3 * build);
  fmt::print("                 refine {:.1f} M splits/s ({:.3f} ms), decode {:.2f} ms, "
             "extract full level from the base {:.2f} ms\n",
             1e-6 * static_cast<double>(n) / refine, 1e3 * refine, 1e3 * decode, 1e3 * extract);
  return {bytes.size(), static_cast<double>(n) / refine};
}

// OpenMesh's .pm as written by OpenMesh-mkbalancedpm and read by ProgViewer (native byte order):
//   "ProgMesh" | u32 base vertices, base faces, splits | base points (3 f32) | base faces (3 u32) |
//   per split: point (3 f32), v1, vl, vr (u32, ~0 for none)
struct OmPm {
  std::vector<OpenMesh::Vec3f> base_points;
  std::vector<std::uint32_t> base_faces;
  struct Split {
    OpenMesh::Vec3f p;
    std::uint32_t v1, vl, vr;
  };
  std::vector<Split> splits;
};

template <typename T>
T take(const std::vector<char>& buf, std::size_t& at) {
  if (at + sizeof(T) > buf.size()) throw std::runtime_error("OpenMesh .pm truncated");
  T v;
  std::memcpy(&v, buf.data() + at, sizeof(T));
  at += sizeof(T);
  return v;
}

OmPm parse_om_pm(const std::vector<char>& buf) {
  if (buf.size() < 20 || std::memcmp(buf.data(), "ProgMesh", 8) != 0) throw std::runtime_error("not a ProgMesh");
  std::size_t at = 8;
  const auto nv = take<std::uint32_t>(buf, at), nf = take<std::uint32_t>(buf, at), ns = take<std::uint32_t>(buf, at);
  OmPm pm;
  for (std::uint32_t i = 0; i < nv; ++i) pm.base_points.push_back(take<OpenMesh::Vec3f>(buf, at));
  for (std::uint32_t i = 0; i < 3 * nf; ++i) pm.base_faces.push_back(take<std::uint32_t>(buf, at));
  pm.splits.reserve(ns);
  for (std::uint32_t i = 0; i < ns; ++i) {
    OmPm::Split s{take<OpenMesh::Vec3f>(buf, at), 0, 0, 0};
    s.v1 = take<std::uint32_t>(buf, at);
    s.vl = take<std::uint32_t>(buf, at);
    s.vr = take<std::uint32_t>(buf, at);
    pm.splits.push_back(s);
  }
  return pm;
}

using OmMesh = OpenMesh::TriMesh_ArrayKernelT<>;

void load_om_base(const OmPm& pm, OmMesh& mesh) {
  mesh.clear();
  for (const auto& p : pm.base_points) mesh.add_vertex(p);
  for (std::size_t f = 0; f < pm.base_faces.size(); f += 3)
    mesh.add_face(OmMesh::VertexHandle(static_cast<int>(pm.base_faces[f])),
                  OmMesh::VertexHandle(static_cast<int>(pm.base_faces[f + 1])),
                  OmMesh::VertexHandle(static_cast<int>(pm.base_faces[f + 2])));
}

void refine_om(const OmPm& pm, OmMesh& mesh) {
  for (const auto& s : pm.splits) {
    const auto v0 = mesh.add_vertex(s.p);
    mesh.vertex_split(v0, OmMesh::VertexHandle(static_cast<int>(s.v1)), OmMesh::VertexHandle(static_cast<int>(s.vl)),
                      OmMesh::VertexHandle(static_cast<int>(s.vr)));
  }
}

Figures run_openmesh(const std::string& path, const std::string& name, std::size_t vertices) {
  const std::string file = "/tmp/meshlod_bench_pm_peers_" + name + ".pm";
  const std::string cmd = "OpenMesh-mkbalancedpm -o " + file + " " + path + " > /dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0 || !std::filesystem::exists(file)) {
    fmt::print("  OpenMesh .pm : OpenMesh-mkbalancedpm not available (apt-get install libopenmesh-apps)\n");
    return {};
  }
  std::ifstream in(file, std::ios::binary);
  const std::vector<char> buf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::filesystem::remove(file);
  OmPm pm;
  const double parse = best_of(3, [] {}, [&] { pm = parse_om_pm(buf); });
  OmMesh mesh;
  const double base = best_of(3, [] {}, [&] { load_om_base(pm, mesh); });
  const double refine = best_of(5, [&] { load_om_base(pm, mesh); }, [&] { refine_om(pm, mesh); });
  fmt::print("  OpenMesh .pm : {:8} bytes = {:6.2f} bits/vertex (float32, uncompressed), base {} faces, {} splits\n",
             buf.size(), bits_per_vertex(buf.size(), vertices), pm.base_faces.size() / 3, pm.splits.size());
  fmt::print("                 refine {:.2f} M splits/s ({:.2f} ms; full level {} vertices, {} faces), "
             "parse {:.2f} ms + base mesh {:.3f} ms\n",
             1e-6 * static_cast<double>(pm.splits.size()) / refine, 1e3 * refine, mesh.n_vertices(), mesh.n_faces(),
             1e3 * parse, 1e3 * base);
  return {buf.size(), static_cast<double>(pm.splits.size()) / refine};
}

std::unique_ptr<draco::Mesh> to_draco(const IndexedMesh& mesh) {
  auto out = std::make_unique<draco::Mesh>();
  out->set_num_points(static_cast<std::uint32_t>(mesh.vertex_count()));
  draco::GeometryAttribute ga;
  ga.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, 3 * sizeof(float), 0);
  const int id = out->AddAttribute(ga, true, static_cast<std::uint32_t>(mesh.vertex_count()));
  for (std::size_t i = 0; i < mesh.vertex_count(); ++i) {
    const auto& p = mesh.positions[i];
    const float xyz[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
    out->attribute(id)->SetAttributeValue(draco::AttributeValueIndex(static_cast<std::uint32_t>(i)), xyz);
  }
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    out->AddFace({draco::PointIndex(t[0]), draco::PointIndex(t[1]), draco::PointIndex(t[2])});
  }
  return out;
}

Figures run_draco(const IndexedMesh& mesh, int speed) {
  const auto dm = to_draco(mesh);
  draco::Encoder enc;
  enc.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 14);
  enc.SetSpeedOptions(speed, speed);
  draco::EncoderBuffer buf;
  const double encode = best_of(3, [&] { buf.Clear(); }, [&] {
    if (!enc.EncodeMeshToBuffer(*dm, &buf).ok()) throw std::runtime_error("draco encode failed");
  });
  std::size_t faces = 0;
  const double decode = best_of(5, [] {}, [&] {
    draco::DecoderBuffer in;
    in.Init(buf.data(), buf.size());
    draco::Decoder dec;
    auto result = dec.DecodeMeshFromBuffer(&in);
    if (!result.ok()) throw std::runtime_error("draco decode failed");
    faces = result.value()->num_faces();
  });
  fmt::print("  Draco speed {:2}: {:7} bytes = {:6.2f} bits/vertex, encode {:.2f} ms, decode {:.2f} ms = "
             "{:.1f} M triangles/s ({} faces)\n",
             speed, buf.size(), bits_per_vertex(buf.size(), mesh.vertex_count()), 1e3 * encode, 1e3 * decode,
             1e-6 * static_cast<double>(faces) / decode, faces);
  return {buf.size(), 0};
}

void run(const std::string& path) {
  const IndexedMesh mesh = meshlod::read_mesh(path);
  const std::string name = std::filesystem::path(path).stem().string();
  fmt::print("{}: {} vertices, {} faces\n", name, mesh.vertex_count(), mesh.face_count());
  const Figures ml = run_meshlod(mesh);
  const Figures om = run_openmesh(path, name, mesh.vertex_count());
  Figures draco_default;
  for (const int speed : {0, 5, 10}) {
    const Figures d = run_draco(mesh, speed);
    if (speed == 5) draco_default = d;
  }
  if (om.bytes > 0)
    fmt::print("  ratios: OpenMesh .pm / meshlod .pm = {:.2f}x bytes; meshlod refine / OpenMesh refine = {:.1f}x\n",
               static_cast<double>(om.bytes) / static_cast<double>(ml.bytes), ml.refine_rate / om.refine_rate);
  fmt::print("  ratios: meshlod .pm / Draco speed 5 = {:.2f}x bytes\n",
             static_cast<double>(ml.bytes) / static_cast<double>(draco_default.bytes));
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> inputs(argv + 1, argv + argc);
  if (inputs.empty()) {
    const char* home = std::getenv("HOME");
    const std::string cache = std::string(home ? home : "/root") + "/.cache/meshlod/cgal/";
    inputs = {cache + "armadillo.off", cache + "bunny00.off"};
  }
  for (const auto& path : inputs) run(path);
  return 0;
}
