#include "meshlod/multires/progressive_mesh.hpp"

#include <algorithm>
#include <array>
#include <utility>

#include "meshlod/core/error.hpp"

namespace meshlod {
namespace {

// Records the collapses of one simplify() run in input indices. It keeps its own copy of the faces and of the
// vertex → face lists so that it can tell which corners each collapse re-points (the observer reports only the
// deleted faces); this is the part of the build that costs beyond the simplification itself.
class Recorder final : public SimplifyObserver {
 public:
  struct Collapse {
    Index kept, removed;
    Vec3 kept_before, removed_position, new_position;
    double error;
    std::uint8_t face_count;
    std::array<Index, 2> faces;
    std::array<Index, 6> face_corners;  // corners of the deleted faces just before the collapse
    Index repoint_begin, repoint_end;   // into repoint_ (input corner ids 3·face + slot)
  };

  void on_start(const IndexedMesh& input) override {
    corners_ = input.indices;
    alive_.assign(input.face_count(), 1);
    vertex_faces_.assign(input.vertex_count(), {});
    for (Index f = 0; f < input.face_count(); ++f) {
      for (int c = 0; c < 3; ++c) vertex_faces_[corners_[3 * f + c]].push_back(f);
    }
  }

  void on_collapse(const CollapseRecord& r) override {
    Collapse rec{};
    rec.kept = r.kept;
    rec.removed = r.removed;
    rec.kept_before = r.kept_position_before;
    rec.removed_position = r.removed_position;
    rec.new_position = r.new_position;
    rec.error = r.error;
    rec.face_count = static_cast<std::uint8_t>(std::min<std::size_t>(r.removed_faces.size(), 2));
    for (std::size_t i = 0; i < rec.face_count; ++i) {
      const Index f = r.removed_faces[i];
      rec.faces[i] = f;
      for (int c = 0; c < 3; ++c) rec.face_corners[3 * i + c] = corners_[3 * f + c];
      alive_[f] = 0;
    }
    rec.repoint_begin = static_cast<Index>(repoint_.size());
    auto& kept_faces = vertex_faces_[r.kept];
    std::erase_if(kept_faces, [&](Index f) { return !alive_[f]; });
    for (const Index f : vertex_faces_[r.removed]) {
      if (!alive_[f]) continue;
      for (int c = 0; c < 3; ++c) {
        if (corners_[3 * f + c] == r.removed) {
          corners_[3 * f + c] = r.kept;
          repoint_.push_back(3 * f + static_cast<Index>(c));
        }
      }
      kept_faces.push_back(f);
    }
    vertex_faces_[r.removed] = {};
    rec.repoint_end = static_cast<Index>(repoint_.size());
    collapses_.push_back(rec);
  }

  std::vector<Collapse> collapses_;
  std::vector<Index> repoint_;
  std::vector<Index> corners_;
  std::vector<std::uint8_t> alive_;
  std::vector<std::vector<Index>> vertex_faces_;
};

}  // namespace

ProgressiveMesh ProgressiveMesh::build(const IndexedMesh& input, const ProgressiveMeshSettings& settings) {
  if (settings.simplify.method == SimplifyMethod::vertex_removal || settings.simplify.method == SimplifyMethod::pair) {
    // A pair contraction may join non-adjacent vertices and delete more than two faces: no vertex split undoes it.
    throw InvalidInput("progressive mesh: vertex removal and pair contraction are not sequences of edge collapses "
                       "(use qem, halfedge or triangle_collapse)");
  }
  IndexedMesh work = input;
  triangulate(work);
  const IndexedMesh triangles = work;  // the faces the recorder's ids refer to
  Recorder recorder;
  SimplifyResult result = simplify(work, settings.simplify, &recorder);

  const std::size_t n = recorder.collapses_.size();
  const std::size_t base_v = result.vertex_origin.size();
  const std::size_t base_f = result.face_origin.size();
  std::vector<Index> vmap(triangles.vertex_count(), kInvalidIndex);
  std::vector<Index> fmap(triangles.face_count(), kInvalidIndex);
  ProgressiveMesh pm;
  Data& d = pm.data_;
  d.base_vertices = base_v;
  pm.vertex_origin_ = result.vertex_origin;
  pm.face_origin_ = result.face_origin;
  for (std::size_t v = 0; v < base_v; ++v) vmap[result.vertex_origin[v]] = static_cast<Index>(v);
  for (std::size_t f = 0; f < base_f; ++f) fmap[result.face_origin[f]] = static_cast<Index>(f);
  d.base_positions = work.positions;
  bool kept_moves = false;
  for (const auto& c : recorder.collapses_) kept_moves = kept_moves || c.kept_before != c.new_position;

  Index next_face = static_cast<Index>(base_f);
  d.face_offset.reserve(n + 1);
  d.face_offset.push_back(next_face);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& c = recorder.collapses_[n - 1 - i];
    vmap[c.removed] = static_cast<Index>(base_v + i);
    pm.vertex_origin_.push_back(c.removed);
    for (std::size_t k = 0; k < c.face_count; ++k) {
      fmap[c.faces[k]] = next_face++;
      pm.face_origin_.push_back(c.faces[k]);
    }
    d.face_offset.push_back(next_face);
  }
  d.corners.resize(3 * static_cast<std::size_t>(next_face));
  for (std::size_t f = 0; f < base_f; ++f) {
    for (int s = 0; s < 3; ++s) d.corners[3 * f + s] = vmap[recorder.corners_[3 * result.face_origin[f] + s]];
  }
  d.split_vertex.resize(n);
  d.split_position.resize(n);
  if (kept_moves) {
    d.kept_fine.resize(n);
    d.kept_coarse.resize(n);
  }
  d.repoint_offset.reserve(n + 1);
  d.repoint_offset.push_back(0);
  d.repoint_corner.reserve(recorder.repoint_.size());
  d.level_error.assign(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& c = recorder.collapses_[n - 1 - i];
    d.split_vertex[i] = vmap[c.kept];
    d.split_position[i] = c.removed_position;
    if (kept_moves) {
      d.kept_fine[i] = c.kept_before;
      d.kept_coarse[i] = c.new_position;
    }
    for (std::size_t k = 0; k < c.face_count; ++k) {
      const std::size_t f = fmap[c.faces[k]];
      for (int s = 0; s < 3; ++s) d.corners[3 * f + s] = vmap[c.face_corners[3 * k + s]];
    }
    for (Index r = c.repoint_begin; r < c.repoint_end; ++r) {
      const Index ic = recorder.repoint_[r];
      d.repoint_corner.push_back(3 * fmap[ic / 3] + ic % 3);
    }
    d.repoint_offset.push_back(static_cast<Index>(d.repoint_corner.size()));
  }
  // level_error[k] = max error of the collapses still applied at level k = splits k .. n-1.
  for (std::size_t k = n; k-- > 0;) {
    d.level_error[k] = std::max(d.level_error[k + 1], recorder.collapses_[n - 1 - k].error);
  }
  const auto reorder = [&](const auto& values, auto& out) {
    if (values.size() != triangles.vertex_count()) return;
    out.resize(pm.vertex_origin_.size());
    for (std::size_t v = 0; v < out.size(); ++v) out[v] = values[pm.vertex_origin_[v]];
  };
  reorder(triangles.normals, pm.normals_);
  reorder(triangles.colors, pm.colors_);
  reorder(triangles.uvs, pm.uvs_);
  pm.simplify_result_ = std::move(result);
  pm.reset_to_base();
  pm.set_level(n);
  return pm;
}

ProgressiveMesh ProgressiveMesh::from_data(Data data) {
  const std::size_t n = data.split_vertex.size();
  const auto fail = [](const char* what) { throw InvalidInput(std::string("progressive mesh data: ") + what); };
  if (data.face_offset.size() != n + 1 || data.split_position.size() != n || data.repoint_offset.size() != n + 1 ||
      data.level_error.size() != n + 1 || data.base_positions.size() != data.base_vertices) {
    fail("array sizes do not match the split count");
  }
  if (data.kept_fine.size() != data.kept_coarse.size() || (!data.kept_fine.empty() && data.kept_fine.size() != n)) {
    fail("kept positions: one pair per split or none");
  }
  if (data.corners.size() != 3 * static_cast<std::size_t>(data.face_offset.back()) || data.repoint_offset[0] != 0 ||
      data.repoint_offset.back() != data.repoint_corner.size()) {
    fail("corner arrays do not match the face offsets");
  }
  // Replay the splits on the corner array, checking each index against the level it belongs to.
  std::vector<Index> corners(data.corners.size(), kInvalidIndex);
  for (std::size_t c = 0; c < 3 * static_cast<std::size_t>(data.face_offset[0]); ++c) {
    if (data.corners[c] >= data.base_vertices) fail("base corner out of range");
    corners[c] = data.corners[c];
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t v = data.base_vertices + i;
    if (data.split_vertex[i] >= v) fail("split vertex out of range");
    if (data.face_offset[i + 1] < data.face_offset[i] || data.repoint_offset[i + 1] < data.repoint_offset[i]) {
      fail("offsets not monotone");
    }
    for (Index r = data.repoint_offset[i]; r < data.repoint_offset[i + 1]; ++r) {
      const Index c = data.repoint_corner[r];
      if (c >= 3 * static_cast<std::size_t>(data.face_offset[i]) || corners[c] != data.split_vertex[i]) {
        fail("re-pointed corner does not hold the split vertex");
      }
      corners[c] = static_cast<Index>(v);
    }
    for (std::size_t c = 3 * static_cast<std::size_t>(data.face_offset[i]); c < 3 * data.face_offset[i + 1]; ++c) {
      if (data.corners[c] > v) fail("new face corner out of range");
      corners[c] = data.corners[c];
    }
  }
  ProgressiveMesh pm;
  pm.data_ = std::move(data);
  pm.reset_to_base();
  return pm;
}

void ProgressiveMesh::reset_to_base() {
  corners_.assign(data_.corners.size(), kInvalidIndex);
  positions_.assign(data_.base_vertices + split_count(), Vec3::Zero());
  std::copy_n(data_.corners.begin(), 3 * static_cast<std::size_t>(base_faces()), corners_.begin());
  std::copy(data_.base_positions.begin(), data_.base_positions.end(), positions_.begin());
  level_ = 0;
}

std::size_t ProgressiveMesh::level_for_faces(std::size_t faces) const {
  const auto it = std::lower_bound(data_.face_offset.begin(), data_.face_offset.end(), faces);
  return std::min<std::size_t>(static_cast<std::size_t>(it - data_.face_offset.begin()), split_count());
}

std::size_t ProgressiveMesh::level_for_vertices(std::size_t vertices) const {
  return vertices <= data_.base_vertices ? 0 : std::min(vertices - data_.base_vertices, split_count());
}

std::size_t ProgressiveMesh::level_for_error(double error) const {
  // level_error is non-increasing: the first level at or below the bound.
  const auto it = std::lower_bound(data_.level_error.begin(), data_.level_error.end(), error,
                                   [](double e, double bound) { return e > bound; });
  return std::min<std::size_t>(static_cast<std::size_t>(it - data_.level_error.begin()), split_count());
}

std::size_t ProgressiveMesh::refine(std::size_t count) {
  const std::size_t end = std::min(split_count(), level_ + count);
  const Index* init = data_.corners.data();
  Index* corners = corners_.data();
  const bool moves = !data_.kept_fine.empty();
  for (std::size_t i = level_; i < end; ++i) {
    const Index v = static_cast<Index>(data_.base_vertices + i);
    const std::size_t c0 = 3 * static_cast<std::size_t>(data_.face_offset[i]);
    const std::size_t c1 = 3 * static_cast<std::size_t>(data_.face_offset[i + 1]);
    for (std::size_t c = c0; c < c1; ++c) corners[c] = init[c];
    for (Index r = data_.repoint_offset[i]; r < data_.repoint_offset[i + 1]; ++r) {
      corners[data_.repoint_corner[r]] = v;
    }
    positions_[v] = data_.split_position[i];
    if (moves) positions_[data_.split_vertex[i]] = data_.kept_fine[i];
  }
  const std::size_t applied = end - level_;
  level_ = end;
  return applied;
}

std::size_t ProgressiveMesh::coarsen(std::size_t count) {
  const std::size_t end = level_ - std::min(level_, count);
  Index* corners = corners_.data();
  const bool moves = !data_.kept_fine.empty();
  for (std::size_t i = level_; i-- > end;) {
    const Index s = data_.split_vertex[i];
    for (Index r = data_.repoint_offset[i]; r < data_.repoint_offset[i + 1]; ++r) corners[data_.repoint_corner[r]] = s;
    if (moves) positions_[s] = data_.kept_coarse[i];
  }
  const std::size_t undone = level_ - end;
  level_ = end;
  return undone;
}

void ProgressiveMesh::set_level(std::size_t k) {
  k = std::min(k, split_count());
  if (k > level_) refine(k - level_);
  else coarsen(level_ - k);
}

IndexedMesh ProgressiveMesh::mesh() const {
  IndexedMesh out;
  const std::size_t nv = vertex_count(level_);
  out.positions.assign(positions_.begin(), positions_.begin() + static_cast<std::ptrdiff_t>(nv));
  out.indices.assign(corners_.begin(), corners_.begin() + 3 * static_cast<std::ptrdiff_t>(face_count(level_)));
  const auto prefix = [nv](const auto& values, auto& dst) {
    if (values.size() >= nv) dst.assign(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(nv));
  };
  prefix(normals_, out.normals);
  prefix(colors_, out.colors);
  prefix(uvs_, out.uvs);
  return out;
}

IndexedMesh ProgressiveMesh::extract(std::size_t k) {
  set_level(k);
  return mesh();
}

Geomorph ProgressiveMesh::geomorph(std::size_t coarse, std::size_t fine) {
  if (coarse > fine) std::swap(coarse, fine);
  coarse = std::min(coarse, split_count());
  fine = std::min(fine, split_count());
  set_level(coarse);
  const std::size_t nc = vertex_count(coarse);
  std::vector<Vec3> coarse_pos(positions_.begin(), positions_.begin() + static_cast<std::ptrdiff_t>(nc));
  Geomorph g;
  g.fine = extract(fine);
  const std::size_t nf = g.fine.vertex_count();
  std::vector<Index> ancestor(nf);
  g.coarse_positions.resize(nf);
  for (std::size_t v = 0; v < nf; ++v) {
    ancestor[v] = v < nc ? static_cast<Index>(v) : ancestor[data_.split_vertex[v - data_.base_vertices]];
    g.coarse_positions[v] = coarse_pos[ancestor[v]];
  }
  return g;
}

IndexedMesh Geomorph::at(double t) const {
  t = std::clamp(t, 0.0, 1.0);
  IndexedMesh out = fine;
  for (std::size_t v = 0; v < out.positions.size(); ++v) {
    out.positions[v] = (1.0 - t) * coarse_positions[v] + t * fine.positions[v];
  }
  if (t == 1.0) out.positions = fine.positions;
  return out;
}

}  // namespace meshlod
