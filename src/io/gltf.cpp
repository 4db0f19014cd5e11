// glTF 2.0 reader and writer on top of tinygltf (JSON parsing, GLB chunks, data: URIs). tinygltf checks the JSON
// structure but not that accessors stay inside their buffers, so every accessor is bounds-checked here before a
// byte of it is read, and the node graph is walked with a visited set (a cyclic file would otherwise recurse
// forever).
#include "meshlod/io/gltf.hpp"

#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <map>
#include <set>
#include <sstream>
#include <type_traits>
#include <unordered_map>

#include "io/detail/common.hpp"
#include "io/detail/file_buffer.hpp"

namespace meshlod {
namespace {

struct FsContext {
  std::filesystem::path base_dir;
};

bool fs_file_exists(const std::string& path, void* user) {
  const auto* ctx = static_cast<const FsContext*>(user);
  std::error_code ec;
  return !ctx->base_dir.empty() && std::filesystem::is_regular_file(path, ec);
}

std::string fs_expand(const std::string& path, void*) { return path; }

bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  const auto* ctx = static_cast<const FsContext*>(user);
  if (ctx->base_dir.empty()) {
    if (err) *err += "external file '" + path + "' cannot be read from memory\n";
    return false;
  }
  try {
    const auto buffer = io_detail::FileBuffer::read(path);
    const auto bytes = buffer.bytes();
    out->assign(reinterpret_cast<const unsigned char*>(bytes.data()),
                reinterpret_cast<const unsigned char*>(bytes.data()) + bytes.size());
    return true;
  } catch (const IoError& e) {
    if (err) *err += std::string(e.what()) + "\n";
    return false;
  }
}

bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "meshlod does not let tinygltf write files\n";
  return false;
}

bool ignore_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int,
                  void*) {
  return true;  // images are not part of the mesh
}

std::size_t component_size(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: return 8;
    default: return 0;
  }
}

/// A bounds-checked view of an accessor's elements.
struct View {
  const unsigned char* data = nullptr;
  std::size_t count = 0;
  std::size_t stride = 0;
  int component_type = 0;
  int components = 0;
  bool normalized = false;

  [[nodiscard]] double get(std::size_t element, int component) const {
    const unsigned char* p = data + element * stride + static_cast<std::size_t>(component) * component_size(component_type);
    switch (component_type) {
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const auto v = static_cast<std::int8_t>(*p);
        return normalized ? std::max(v / 127.0, -1.0) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? *p / 255.0 : *p;
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        std::int16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? std::max(v / 32767.0, -1.0) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        std::uint16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? v / 65535.0 : v;
      }
      case TINYGLTF_COMPONENT_TYPE_INT: {
        std::int32_t v;
        std::memcpy(&v, p, 4);
        return v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        std::uint32_t v;
        std::memcpy(&v, p, 4);
        return normalized ? v / 4294967295.0 : v;
      }
      case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float v;
        std::memcpy(&v, p, 4);
        return v;
      }
      default: {
        double v;
        std::memcpy(&v, p, 8);
        return v;
      }
    }
  }
};

class GltfReader {
 public:
  GltfReader(const tinygltf::Model& model, const std::string& name, const ReadOptions& options)
      : model_(model), name_(name), options_(options) {
    // Meshes and accessors can be referenced many times, so a small file could expand into gigabytes: the output
    // may hold at most a fixed multiple of the input's bytes (instanced scenes stay far below it).
    std::uint64_t bytes = 0;
    for (const auto& buffer : model_.buffers) bytes += buffer.data.size();
    element_budget_ = std::min<std::uint64_t>(options_.max_elements, std::max<std::uint64_t>(8 * bytes, 1 << 20));
  }

  IndexedMesh read() {
    const auto& scenes = model_.scenes;
    if (scenes.empty()) {
      for (std::size_t m = 0; m < model_.meshes.size(); ++m) add_mesh(static_cast<int>(m), Eigen::Matrix4d::Identity());
    } else {
      std::vector<std::size_t> chosen;
      if (model_.defaultScene >= 0 && static_cast<std::size_t>(model_.defaultScene) < scenes.size()) {
        chosen.push_back(static_cast<std::size_t>(model_.defaultScene));
      } else {
        for (std::size_t s = 0; s < scenes.size(); ++s) chosen.push_back(s);
      }
      visited_.assign(model_.nodes.size(), false);
      for (std::size_t s : chosen) {
        for (int node : scenes[s].nodes) visit_tree(node);
      }
    }
    finish();
    return std::move(mesh_);
  }

  /// One mesh of the model alone, without a transform (a level of an MSFT_lod chain).
  IndexedMesh read_mesh(int mesh_index) {
    add_mesh(mesh_index, Eigen::Matrix4d::Identity());
    finish();
    return std::move(mesh_);
  }

 private:
  [[noreturn]] void fail(const std::string& reason) const { throw IoError(name_, {}, reason); }

  /// Depth-first, pre-order, with an explicit stack: a deep node chain must not overflow the call stack.
  void visit_tree(int root) {
    std::vector<std::pair<int, Eigen::Matrix4d>> stack{{root, Eigen::Matrix4d::Identity()}};
    while (!stack.empty()) {
      const auto [node_index, parent] = stack.back();
      stack.pop_back();
      if (node_index < 0 || static_cast<std::size_t>(node_index) >= model_.nodes.size()) {
        fail(fmt::format("node {} does not exist", node_index));
      }
      if (visited_[static_cast<std::size_t>(node_index)]) {
        warn_once(fmt::format("node {} is reached twice (a cycle or a shared node); visited once", node_index));
        continue;
      }
      visited_[static_cast<std::size_t>(node_index)] = true;
      const tinygltf::Node& node = model_.nodes[static_cast<std::size_t>(node_index)];
      const Eigen::Matrix4d world = parent * local_transform(node);
      if (node.mesh >= 0) add_mesh(node.mesh, world);
      for (auto child = node.children.rbegin(); child != node.children.rend(); ++child) stack.emplace_back(*child, world);
    }
  }

  Eigen::Matrix4d local_transform(const tinygltf::Node& node) const {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    if (node.matrix.size() == 16) {
      for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 4; ++r) m(r, c) = node.matrix[static_cast<std::size_t>(4 * c + r)];
      }
      return m;
    }
    if (node.translation.size() == 3) m.block<3, 1>(0, 3) = Vec3(node.translation[0], node.translation[1], node.translation[2]);
    Eigen::Matrix3d rs = Eigen::Matrix3d::Identity();
    if (node.rotation.size() == 4) {
      Eigen::Quaterniond q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
      if (q.norm() > 0) rs = q.normalized().toRotationMatrix();
    }
    if (node.scale.size() == 3) rs = rs * Vec3(node.scale[0], node.scale[1], node.scale[2]).asDiagonal();
    m.block<3, 3>(0, 0) = rs;
    return m;
  }

  View view(int accessor_index, const char* what) const {
    if (accessor_index < 0 || static_cast<std::size_t>(accessor_index) >= model_.accessors.size()) {
      fail(fmt::format("{} accessor {} does not exist", what, accessor_index));
    }
    const tinygltf::Accessor& a = model_.accessors[static_cast<std::size_t>(accessor_index)];
    if (a.sparse.isSparse) fail(fmt::format("{} accessor {} is sparse, which is not supported", what, accessor_index));
    View v;
    v.count = a.count;
    v.component_type = a.componentType;
    v.normalized = a.normalized;
    const int components = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
    const std::size_t csize = component_size(a.componentType);
    if (components <= 0 || csize == 0) fail(fmt::format("{} accessor {} has an invalid type", what, accessor_index));
    v.components = components;
    if (a.count > options_.max_elements) fail(fmt::format("{} accessor {} has too many elements", what, accessor_index));
    if (a.count == 0) return v;
    if (a.bufferView < 0 || static_cast<std::size_t>(a.bufferView) >= model_.bufferViews.size()) {
      fail(fmt::format("{} accessor {} has no valid bufferView", what, accessor_index));
    }
    const tinygltf::BufferView& bv = model_.bufferViews[static_cast<std::size_t>(a.bufferView)];
    if (bv.buffer < 0 || static_cast<std::size_t>(bv.buffer) >= model_.buffers.size()) {
      fail(fmt::format("bufferView {} refers to a missing buffer", a.bufferView));
    }
    const auto& buffer = model_.buffers[static_cast<std::size_t>(bv.buffer)].data;
    const std::uint64_t element = csize * static_cast<std::size_t>(components);
    const std::uint64_t stride = bv.byteStride != 0 ? bv.byteStride : element;
    if (stride < element) fail(fmt::format("bufferView {} has a stride smaller than its elements", a.bufferView));
    const std::uint64_t view_end = std::uint64_t{bv.byteOffset} + bv.byteLength;
    if (bv.byteOffset > buffer.size() || bv.byteLength > buffer.size() || view_end > buffer.size()) {
      fail(fmt::format("bufferView {} (bytes {}..{}) exceeds its buffer of {} bytes", a.bufferView, bv.byteOffset,
                       view_end, buffer.size()));
    }
    const std::uint64_t needed = std::uint64_t{a.byteOffset} + stride * (a.count - 1) + element;
    if (a.byteOffset > bv.byteLength || stride > (1ull << 32) || needed > bv.byteLength) {
      fail(fmt::format("{} accessor {} ({} elements) exceeds its bufferView of {} bytes", what, accessor_index,
                       a.count, bv.byteLength));
    }
    v.data = buffer.data() + bv.byteOffset + a.byteOffset;
    v.stride = static_cast<std::size_t>(stride);
    return v;
  }

  void add_mesh(int mesh_index, const Eigen::Matrix4d& transform) {
    if (mesh_index < 0 || static_cast<std::size_t>(mesh_index) >= model_.meshes.size()) {
      fail(fmt::format("mesh {} does not exist", mesh_index));
    }
    const Eigen::Matrix3d linear = transform.block<3, 3>(0, 0);
    const Eigen::Matrix3d normal_matrix = linear.inverse().transpose();
    const bool flips = linear.determinant() < 0;
    std::map<std::array<int, 4>, std::size_t> vertex_bases;  // vertex accessors -> their first vertex in mesh_
    for (const tinygltf::Primitive& prim : model_.meshes[static_cast<std::size_t>(mesh_index)].primitives) {
      const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
      if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
        warn_once(fmt::format("skipped a primitive of mode {} (points or lines)", mode));
        continue;
      }
      const auto pos_it = prim.attributes.find("POSITION");
      if (pos_it == prim.attributes.end()) {
        warn_once("skipped a primitive without POSITION");
        continue;
      }
      const View pos = view(pos_it->second, "POSITION");
      if (pos.components != 3) fail("POSITION is not a VEC3");
      // Primitives of one mesh that name the same vertex accessors (write_gltf() writes one primitive per
      // material that way) share their vertices, so faces of different materials stay connected.
      const auto [shared, first_use] = vertex_bases.try_emplace(vertex_key(prim), mesh_.positions.size());
      const std::size_t base = shared->second;
      if (first_use) add_vertices(prim, pos, transform, normal_matrix);

      // Corners of this primitive, local to it.
      std::vector<std::uint64_t> local;
      if (prim.indices >= 0) {
        const View idx = view(prim.indices, "indices");
        if (idx.components != 1 || idx.component_type == TINYGLTF_COMPONENT_TYPE_FLOAT ||
            idx.component_type == TINYGLTF_COMPONENT_TYPE_DOUBLE) {
          fail("indices accessor is not a scalar integer");
        }
        local.resize(idx.count);
        for (std::size_t i = 0; i < idx.count; ++i) {
          const double value = idx.get(i, 0);
          if (value < 0 || value >= static_cast<double>(pos.count)) {
            fail(fmt::format("index {} at position {} is out of range: the primitive has {} vertices", value, i,
                             pos.count));
          }
          local[i] = static_cast<std::uint64_t>(value);
        }
      } else {
        local.resize(pos.count);
        for (std::size_t i = 0; i < pos.count; ++i) local[i] = i;
      }
      const std::size_t corners_before = mesh_.indices.size();
      const auto emit = [&](std::uint64_t a, std::uint64_t b, std::uint64_t c) {
        if (flips) std::swap(b, c);
        mesh_.indices.push_back(static_cast<Index>(base + a));
        mesh_.indices.push_back(static_cast<Index>(base + b));
        mesh_.indices.push_back(static_cast<Index>(base + c));
      };
      if (mesh_.indices.size() + 3 * local.size() > element_budget_) {
        fail(fmt::format("the scene expands to more than {} corners (ReadOptions::max_elements, or 8 per input byte)",
                         element_budget_));
      }
      if (mode == TINYGLTF_MODE_TRIANGLES) {
        if (local.size() % 3 != 0) warn_once("a triangle primitive's corner count is not a multiple of 3");
        for (std::size_t i = 0; i + 2 < local.size(); i += 3) emit(local[i], local[i + 1], local[i + 2]);
      } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        for (std::size_t i = 0; i + 2 < local.size(); ++i) {
          if (i % 2 == 0) {
            emit(local[i], local[i + 1], local[i + 2]);
          } else {
            emit(local[i + 1], local[i], local[i + 2]);
          }
        }
      } else {
        for (std::size_t i = 1; i + 1 < local.size(); ++i) emit(local[0], local[i], local[i + 1]);
      }
      const std::size_t new_faces = (mesh_.indices.size() - corners_before) / 3;
      face_material_.insert(face_material_.end(), new_faces, prim.material);
    }
  }

  /// The accessors of the vertex attributes read: POSITION, NORMAL, TEXCOORD_0, COLOR_0 (-1 when absent).
  static std::array<int, 4> vertex_key(const tinygltf::Primitive& prim) {
    std::array<int, 4> key{};
    const std::array<const char*, 4> names{"POSITION", "NORMAL", "TEXCOORD_0", "COLOR_0"};
    for (std::size_t k = 0; k < names.size(); ++k) {
      const auto it = prim.attributes.find(names[k]);
      key[k] = it == prim.attributes.end() ? -1 : it->second;
    }
    return key;
  }

  /// Appends the primitive's vertices with their attributes, transformed.
  void add_vertices(const tinygltf::Primitive& prim, const View& pos, const Eigen::Matrix4d& transform,
                    const Eigen::Matrix3d& normal_matrix) {
    const std::size_t base = mesh_.positions.size();
    if (base + pos.count > element_budget_) {
      fail(fmt::format("the scene expands to more than {} vertices (ReadOptions::max_elements, or 8 per input byte)",
                       element_budget_));
    }
    for (std::size_t i = 0; i < pos.count; ++i) {
      const Eigen::Vector4d p(pos.get(i, 0), pos.get(i, 1), pos.get(i, 2), 1.0);
      const Vec3 q = (transform * p).head<3>();
      if (!q.allFinite()) fail(fmt::format("POSITION {} is not finite", i));
      mesh_.positions.push_back(q);
    }
    add_attribute(prim, "NORMAL", 3, has_normals_, mesh_.normals, base, pos.count, Vec3::Zero(),
                  [&](const View& v, std::size_t i) {
                    Vec3 n = normal_matrix * Vec3(v.get(i, 0), v.get(i, 1), v.get(i, 2));
                    const double len = n.norm();
                    return len > 0 && std::isfinite(len) ? Vec3(n / len) : Vec3::Zero();
                  });
    add_attribute(prim, "TEXCOORD_0", 2, has_uvs_, mesh_.uvs, base, pos.count, Vec2::Zero(),
                  [](const View& v, std::size_t i) { return Vec2(v.get(i, 0), v.get(i, 1)); });
    add_attribute(prim, "COLOR_0", 0, has_colors_, mesh_.colors, base, pos.count, Color::Ones(),
                  [](const View& v, std::size_t i) {
                    Color c = Color::Ones();
                    for (int k = 0; k < std::min(v.components, 4); ++k) c[k] = static_cast<float>(v.get(i, k));
                    return c;
                  });
  }

  template <typename T, typename Convert>
  void add_attribute(const tinygltf::Primitive& prim, const char* key, int components, bool& present,
                     std::vector<T>& out, std::size_t base, std::size_t count, const std::type_identity_t<T>& fallback,
                     Convert convert) {
    const auto it = prim.attributes.find(key);
    if (it == prim.attributes.end()) {
      if (present) out.resize(base + count, fallback);
      return;
    }
    const View v = view(it->second, key);
    if (v.count != count) fail(fmt::format("{} has {} elements but POSITION has {}", key, v.count, count));
    if (components != 0 ? v.components != components : (v.components != 3 && v.components != 4)) {
      fail(fmt::format("{} has {} components", key, v.components));
    }
    if (!present) {
      present = true;
      out.assign(base, fallback);
    }
    out.resize(base);
    for (std::size_t i = 0; i < count; ++i) out.push_back(convert(v, i));
  }

  void finish() {
    const std::size_t nv = mesh_.positions.size();
    if (has_normals_) mesh_.normals.resize(nv, Vec3::Zero());
    if (has_uvs_) mesh_.uvs.resize(nv, Vec2::Zero());
    if (has_colors_) mesh_.colors.resize(nv, Color::Ones());
    const bool any_material = std::any_of(face_material_.begin(), face_material_.end(), [](int m) { return m >= 0; });
    if (!any_material) return;
    // A face's material id is its primitive's material index in the file, and every material of the file is named:
    // a written mesh comes back with its ids, and the levels of one file agree on them. Primitives without a
    // (valid) material share a "default" appended after the file's materials.
    const std::size_t file_materials = model_.materials.size();
    for (std::size_t m = 0; m < file_materials; ++m) {
      const std::string& name = model_.materials[m].name;
      mesh_.material_names.push_back(name.empty() ? fmt::format("material_{}", m) : name);
    }
    mesh_.face_materials.reserve(face_material_.size());
    for (const int m : face_material_) {
      if (m >= 0 && static_cast<std::size_t>(m) < file_materials) {
        mesh_.face_materials.push_back(m);
        continue;
      }
      if (mesh_.material_names.size() == file_materials) mesh_.material_names.emplace_back("default");
      mesh_.face_materials.push_back(static_cast<std::int32_t>(file_materials));
    }
  }

  void warn_once(const std::string& message) {
    if (warned_.insert(message).second) io_detail::warn(options_, name_, message);
  }

  const tinygltf::Model& model_;
  const std::string& name_;
  const ReadOptions& options_;
  IndexedMesh mesh_;
  std::vector<bool> visited_;
  std::vector<int> face_material_;
  std::uint64_t element_budget_ = 0;  ///< bound on output vertices and on output corners
  bool has_normals_ = false, has_uvs_ = false, has_colors_ = false;
  std::set<std::string> warned_;
};

template <typename T>
int add_accessor(tinygltf::Model& model, const std::vector<T>& data, int type, int component_type, int target,
                 std::size_t count) {
  auto& buffer = model.buffers[0].data;
  while (buffer.size() % 4 != 0) buffer.push_back(0);
  tinygltf::BufferView bv;
  bv.buffer = 0;
  bv.byteOffset = buffer.size();
  bv.byteLength = data.size() * sizeof(T);
  bv.target = target;
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
  buffer.insert(buffer.end(), bytes, bytes + bv.byteLength);
  model.bufferViews.push_back(bv);
  tinygltf::Accessor a;
  a.bufferView = static_cast<int>(model.bufferViews.size() - 1);
  a.componentType = component_type;
  a.type = type;
  a.count = count;
  model.accessors.push_back(a);
  return static_cast<int>(model.accessors.size() - 1);
}

tinygltf::Model load_model(std::span<const std::byte> data, bool binary, const std::string& name,
                           const std::filesystem::path& base_dir, const ReadOptions& options) {
  if (data.size() > 0xffffffffull) throw IoError(name, {}, "glTF files above 4 GB are not supported");
  tinygltf::TinyGLTF loader;
  FsContext ctx{base_dir};
  loader.SetFsCallbacks({&fs_file_exists, &fs_expand, &fs_read, &fs_write, &ctx});
  loader.SetImageLoader(&ignore_image, nullptr);
  tinygltf::Model model;
  std::string err, warn;
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
  const auto size = static_cast<unsigned int>(data.size());
  bool ok = false;
  try {
    ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, bytes, size, base_dir.string())
                : loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(bytes), size,
                                             base_dir.string());
  } catch (const std::exception& e) {
    // nlohmann::json throws on some malformed input even though tinygltf asks it not to.
    throw IoError(name, {}, std::string("invalid glTF: ") + e.what());
  }
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
    for (char& c : err) {
      if (c == '\n') c = ';';
    }
    throw IoError(name, {}, "invalid glTF: " + (err.empty() ? std::string("unknown error") : err));
  }
  if (!warn.empty()) io_detail::warn(options, name, "tinygltf: " + warn);
  return model;
}

}  // namespace

IndexedMesh read_gltf(std::span<const std::byte> data, bool binary, const std::string& name,
                      const std::filesystem::path& base_dir, const ReadOptions& options) {
  const tinygltf::Model model = load_model(data, binary, name, base_dir, options);
  IndexedMesh mesh = GltfReader(model, name, options).read();
  return mesh;
}

namespace {

tinygltf::Model new_model() {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "meshlod";
  model.buffers.emplace_back();
  return model;
}

/// glTF attributes are per vertex: every distinct (vertex, corner UV, corner normal) of a triangle mesh becomes a
/// vertex of its own, so UV seams and normal creases survive. Vertices are numbered in first-use order.
IndexedMesh split_wedges(const IndexedMesh& in) {
  const bool has_uv = !in.corner_uvs.empty(), has_n = !in.corner_normals.empty();
  const std::size_t corners = in.indices.size();
  std::vector<std::array<Index, 4>> keys(corners);  // vertex, uv, normal, corner
  for (std::size_t c = 0; c < corners; ++c) {
    keys[c] = {in.indices[c], has_uv ? in.corner_uvs.indices[c] : 0, has_n ? in.corner_normals.indices[c] : 0,
               static_cast<Index>(c)};
  }
  std::sort(keys.begin(), keys.end());
  std::vector<Index> first(corners);  // the first corner of each corner's group
  for (std::size_t i = 0; i < corners; ++i) {
    const bool same = i > 0 && std::equal(keys[i].begin(), keys[i].begin() + 3, keys[i - 1].begin());
    first[keys[i][3]] = same ? first[keys[i - 1][3]] : keys[i][3];
  }
  IndexedMesh out;
  out.face_materials = in.face_materials;
  out.material_names = in.material_names;
  std::vector<Index> vertex_of_group(corners, kInvalidIndex);
  for (std::size_t c = 0; c < corners; ++c) {
    Index& id = vertex_of_group[first[c]];
    if (id == kInvalidIndex) {
      id = static_cast<Index>(out.positions.size());
      const Index v = in.indices[c];
      out.positions.push_back(in.positions[v]);
      if (has_uv || !in.uvs.empty()) out.uvs.push_back(has_uv ? in.corner_uvs.at_corner(c) : in.uvs[v]);
      if (has_n || !in.normals.empty()) out.normals.push_back(has_n ? in.corner_normals.at_corner(c) : in.normals[v]);
      if (!in.colors.empty()) out.colors.push_back(in.colors[v]);
    }
    out.indices.push_back(id);
  }
  return out;
}

/// The glTF material of each name: the model's first material of that name, else a new one holding only the name
/// (glTF's default material otherwise), so the levels of a LOD file share their materials.
std::vector<int> material_slots(tinygltf::Model& model, const std::vector<std::string>& names) {
  std::unordered_map<std::string, int> existing;
  for (std::size_t m = model.materials.size(); m-- > 0;) existing[model.materials[m].name] = static_cast<int>(m);
  std::vector<int> slots;
  slots.reserve(names.size());
  for (const std::string& name : names) {
    const auto [it, added] = existing.try_emplace(name, static_cast<int>(model.materials.size()));
    if (added) {
      tinygltf::Material material;
      material.name = name;
      model.materials.push_back(material);
    }
    slots.push_back(it->second);
  }
  return slots;
}

/// Appends `input` as a new glTF mesh of triangle primitives, one per material; returns the mesh's index.
int add_gltf_mesh(tinygltf::Model& model, const IndexedMesh& input) {
  IndexedMesh triangulated;
  const IndexedMesh* mesh = &input;
  if (!input.is_triangle_mesh()) {
    triangulated = input;
    triangulate(triangulated);
    mesh = &triangulated;
  }
  if (!mesh->corner_uvs.empty() || !mesh->corner_normals.empty()) {
    triangulated = split_wedges(*mesh);
    mesh = &triangulated;
  }
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  const std::size_t nv = mesh->positions.size();
  std::vector<float> positions;
  positions.reserve(nv * 3);
  std::vector<double> lo(3, 0.0), hi(3, 0.0);
  for (std::size_t v = 0; v < nv; ++v) {
    for (int k = 0; k < 3; ++k) {
      const auto value = static_cast<float>(mesh->positions[v][k]);
      positions.push_back(value);
      if (v == 0 || value < lo[static_cast<std::size_t>(k)]) lo[static_cast<std::size_t>(k)] = value;
      if (v == 0 || value > hi[static_cast<std::size_t>(k)]) hi[static_cast<std::size_t>(k)] = value;
    }
  }
  prim.attributes["POSITION"] = add_accessor(model, positions, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                             TINYGLTF_TARGET_ARRAY_BUFFER, nv);
  model.accessors.back().minValues = lo;
  model.accessors.back().maxValues = hi;
  if (!mesh->normals.empty()) {
    std::vector<float> normals;
    normals.reserve(nv * 3);
    for (const Vec3& n : mesh->normals) {
      for (int k = 0; k < 3; ++k) normals.push_back(static_cast<float>(n[k]));
    }
    prim.attributes["NORMAL"] = add_accessor(model, normals, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                             TINYGLTF_TARGET_ARRAY_BUFFER, nv);
  }
  if (!mesh->uvs.empty()) {
    std::vector<float> uvs;
    uvs.reserve(nv * 2);
    for (const Vec2& uv : mesh->uvs) {
      uvs.push_back(static_cast<float>(uv.x()));
      uvs.push_back(static_cast<float>(uv.y()));
    }
    prim.attributes["TEXCOORD_0"] = add_accessor(model, uvs, TINYGLTF_TYPE_VEC2, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                                 TINYGLTF_TARGET_ARRAY_BUFFER, nv);
  }
  if (!mesh->colors.empty()) {
    std::vector<float> colors;
    colors.reserve(nv * 4);
    for (const Color& c : mesh->colors) colors.insert(colors.end(), c.data(), c.data() + 4);
    prim.attributes["COLOR_0"] = add_accessor(model, colors, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                              TINYGLTF_TARGET_ARRAY_BUFFER, nv);
  }
  tinygltf::Mesh gmesh;
  const auto add_primitive = [&](const std::vector<Index>& indices, int material) {
    prim.indices = add_accessor(model, indices, TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER, indices.size());
    prim.material = material;
    gmesh.primitives.push_back(prim);
  };
  if (mesh->face_materials.empty() || mesh->face_count() == 0) {
    add_primitive(mesh->indices, -1);
  } else {
    // A glTF primitive has one material: one primitive per material id, in id order, all on the vertex accessors
    // above (the reader joins them again); faces keep their order within a material.
    std::vector<std::vector<Index>> corners(mesh->material_names.size());
    for (std::size_t f = 0; f < mesh->face_count(); ++f) {
      auto& list = corners[static_cast<std::size_t>(mesh->face_materials[f])];
      list.insert(list.end(), mesh->indices.begin() + static_cast<std::ptrdiff_t>(3 * f),
                  mesh->indices.begin() + static_cast<std::ptrdiff_t>(3 * f + 3));
    }
    const std::vector<int> slots = material_slots(model, mesh->material_names);
    for (std::size_t m = 0; m < corners.size(); ++m) {
      if (!corners[m].empty()) add_primitive(corners[m], slots[m]);
    }
  }
  model.meshes.push_back(gmesh);
  return static_cast<int>(model.meshes.size() - 1);
}

/// Adds a node of `mesh` and returns its index.
int add_node(tinygltf::Model& model, int mesh) {
  tinygltf::Node node;
  node.mesh = mesh;
  model.nodes.push_back(node);
  return static_cast<int>(model.nodes.size() - 1);
}

std::string encode(tinygltf::Model& model, int root, bool binary) {
  tinygltf::Scene scene;
  scene.nodes.push_back(root);
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  tinygltf::TinyGLTF writer;
  std::ostringstream stream;
  if (!writer.WriteGltfSceneToStream(&model, stream, false, binary)) {
    throw IoError("<memory>", {}, "tinygltf could not encode the mesh");
  }
  return std::move(stream).str();
}

}  // namespace

std::string write_gltf(const IndexedMesh& mesh, bool binary, const WriteOptions&) {
  tinygltf::Model model = new_model();
  const int root = add_node(model, add_gltf_mesh(model, mesh));
  return encode(model, root, binary);
}

std::string write_gltf_lod(std::span<const IndexedMesh> levels, std::span<const double> screen_coverage,
                           bool binary) {
  if (levels.empty()) throw InvalidInput("write_gltf_lod: no level to write");
  if (screen_coverage.size() != levels.size()) {
    throw InvalidInput(fmt::format("write_gltf_lod: {} screen-coverage values for {} levels", screen_coverage.size(),
                                   levels.size()));
  }
  tinygltf::Model model = new_model();
  const int root = add_node(model, add_gltf_mesh(model, levels[0]));
  tinygltf::Value::Array ids, coverage;
  for (std::size_t i = 1; i < levels.size(); ++i) ids.emplace_back(add_node(model, add_gltf_mesh(model, levels[i])));
  for (const double c : screen_coverage) coverage.emplace_back(c);
  tinygltf::Node& node = model.nodes[static_cast<std::size_t>(root)];
  node.extensions["MSFT_lod"] = tinygltf::Value(tinygltf::Value::Object{{"ids", tinygltf::Value(std::move(ids))}});
  node.extras = tinygltf::Value(tinygltf::Value::Object{{"MSFT_screencoverage", tinygltf::Value(std::move(coverage))}});
  model.extensionsUsed.emplace_back("MSFT_lod");
  return encode(model, root, binary);
}

GltfLod read_gltf_lod(std::span<const std::byte> data, bool binary, const std::string& name,
                      const std::filesystem::path& base_dir, const ReadOptions& options) {
  const tinygltf::Model model = load_model(data, binary, name, base_dir, options);
  std::vector<int> roots;
  if (!model.scenes.empty()) {
    const std::size_t s = model.defaultScene >= 0 && static_cast<std::size_t>(model.defaultScene) < model.scenes.size()
                              ? static_cast<std::size_t>(model.defaultScene)
                              : 0;
    roots = model.scenes[s].nodes;
  }
  if (roots.empty()) throw IoError(name, {}, "glTF LOD: the scene has no root node");
  const auto valid_node = [&](int n) { return n >= 0 && static_cast<std::size_t>(n) < model.nodes.size(); };
  int root = -1;
  for (const int n : roots) {
    if (valid_node(n) && model.nodes[static_cast<std::size_t>(n)].extensions.count("MSFT_lod") != 0) {
      root = n;
      break;
    }
  }
  if (root < 0) root = roots.front();
  if (!valid_node(root)) throw IoError(name, {}, fmt::format("glTF LOD: root node {} does not exist", root));
  GltfLod lod;
  lod.nodes.push_back(root);
  const tinygltf::Node& node = model.nodes[static_cast<std::size_t>(root)];
  if (const auto it = node.extensions.find("MSFT_lod"); it != node.extensions.end()) {
    const tinygltf::Value& ids = it->second.Get("ids");
    if (!ids.IsArray()) throw IoError(name, {}, "glTF LOD: MSFT_lod has no ids array");
    for (std::size_t i = 0; i < ids.ArrayLen(); ++i) {
      const tinygltf::Value& id = ids.Get(static_cast<int>(i));
      if (!id.IsInt() || !valid_node(id.GetNumberAsInt())) {
        throw IoError(name, {}, fmt::format("glTF LOD: MSFT_lod id {} does not name a node", i));
      }
      lod.nodes.push_back(id.GetNumberAsInt());
    }
  }
  if (node.extras.Has("MSFT_screencoverage")) {
    const tinygltf::Value& coverage = node.extras.Get("MSFT_screencoverage");
    for (std::size_t i = 0; coverage.IsArray() && i < coverage.ArrayLen(); ++i) {
      const tinygltf::Value& c = coverage.Get(static_cast<int>(i));
      if (!c.IsNumber()) throw IoError(name, {}, "glTF LOD: MSFT_screencoverage holds a non-number");
      lod.screen_coverage.push_back(c.GetNumberAsDouble());
    }
  }
  for (const int n : lod.nodes) {
    const int mesh = model.nodes[static_cast<std::size_t>(n)].mesh;
    if (mesh < 0) throw IoError(name, {}, fmt::format("glTF LOD: node {} has no mesh", n));
    lod.levels.push_back(GltfReader(model, name, options).read_mesh(mesh));
  }
  return lod;
}

}  // namespace meshlod
