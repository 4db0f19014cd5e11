#include "simplify/detail/edge_collapse.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "core/detail/populated_reserve.hpp"
#include "meshlod/metrics/point_triangle_distance.hpp"
#include "meshlod/simplify/quadric.hpp"
#include "simplify/detail/attribute_quadrics.hpp"
#include "simplify/detail/volume_placement.hpp"
#include "simplify/detail/wedges.hpp"

// Data layout. The engine does not use core's Connectivity: a collapse rewrites the faces around the removed
// vertex, which a static half-edge structure cannot follow, and the collapse loop only ever needs "faces around a
// vertex". So it keeps its own flat vertex → face lists (CSR-like slots in one pool, each slot with spare capacity;
// a slot that overflows moves to the pool's end, and the pool is compacted when it would grow), the triangle
// corners of the input (rewritten in place), and per pass one flat array of candidate collapses, counting-sorted
// by cost and invalidated lazily by a per-vertex "changed in this pass" flag (see run()). There is no per-collapse
// allocation.
//
/* Collapse of `removed` (r) into `kept` (k), interior edge:

          w1                       w1
         /  \                     /  \
        / f1 \                   /    \
     r ------- k      ==>       /  k'  \         f1, f2 deleted; r's other faces now use k;
        \ f2 /                   \    /          k' = k moved to the placement p
         \  /                     \  /
          w2                       w2

*/
// Legality, by vertex kind (r removed, k kept):
//                 k interior  k boundary  k complex  k locked
//   r interior       yes         yes        yes        yes (p = k)
//   r boundary       yes         yes (*)    no         yes (p = k)
//   r complex/locked no          no         no         no
// (*) through the link condition with a virtual vertex joined to every boundary vertex: a boundary edge's link
// holds the virtual vertex, an interior edge's does not, so pinches and hole closures are refused.
//
// Seams (meshes with corner UVs or normals, or face materials; see wedges.hpp), on top of that table:
//                 k no seam   k seam      k seam corner
//   r no seam        yes         p = k (*)   p = k (*)
//   r seam           no          along a seam edge only (**)
//   r seam corner    no          no          no
// A seam vertex has exactly two edges whose faces differ at it (in a wedge or a material) and is not on the
// boundary; any other vertex with such an edge is a seam corner and never moves. (*) not for a boundary r, nor
// across an edge whose faces differ at k. (**) an edge whose faces differ at both ends, p = k also for qem: seam
// vertices stay input seam vertices with their input values, so a seam keeps its polyline and stays closed.

namespace meshlod::detail {
namespace {

constexpr std::uint8_t kBoundary = 1;      // on one boundary loop, one open fan
constexpr std::uint8_t kComplex = 2;       // non-manifold edge or several fans: kept fixed
constexpr std::uint8_t kLocked = 4;        // SimplifySettings::locked_vertices
constexpr std::uint8_t kBorderLocked = 8;  // SimplifySettings::preserve_boundary on a boundary vertex
constexpr std::uint8_t kFixed = kComplex | kLocked | kBorderLocked;
constexpr std::uint8_t kDead = 16;  // collapsed away
constexpr std::uint8_t kSeam = 32;        // two edges whose faces differ at it: moves only along them
constexpr std::uint8_t kSeamCorner = 64;  // any other vertex with such an edge: never moves
constexpr std::uint8_t kSeamAny = kSeam | kSeamCorner;
// Kept by a collapse of the current pass: its candidates of this pass are stale. Set by apply(), cleared at the
// start of the next pass (generate_candidates()). It replaced two version stamps per candidate (20 → 12 bytes):
// every candidate of a pass is made at its start, so "a version changed since" is "kept since the pass began".
constexpr std::uint8_t kChanged = 128;

// Reference-normal guard: a changed face must keep dot(n, reference) > kNormalMargin · |n| · |reference|.
constexpr double kNormalMargin = 1e-3;

struct Candidate {
  float cost;  // mean squared distance (absolute length²); float is enough for ordering
  Index removed;
  Index kept;
};

// Candidates of a pass are ordered by a counting sort over the float bits of their cost: bucket = exponent and
// top 5 mantissa bits, i.e. to within 2^-5 (3 %) of the cost, stable inside a bucket. O(n) per pass.
constexpr int kMantissaBits = 5;
constexpr std::size_t kBuckets = std::size_t{1} << (8 + kMantissaBits);
inline std::size_t bucket_of(float cost) {
  return cost > 0 ? std::bit_cast<std::uint32_t>(cost) >> (23 - kMantissaBits) : 0;
}

struct Slot {
  Index begin = 0;
  std::uint32_t size = 0;
  std::uint32_t capacity = 0;
};

// What choose() decided for an edge.
struct Choice {
  Index removed = kInvalidIndex;
  Index kept = kInvalidIndex;
  Vec3 position;
  double cost = 0;  // mean squared distance, length²
  bool optimal = false;  // position is the quadric's optimum (the attributes go to theirs too)
};

Vec3 triangle_normal(const Vec3& a, const Vec3& b, const Vec3& c) { return (b - a).cross(c - a); }

// 4√3·area / Σ edge²; |n| = 2·area.
double triangle_quality(const Vec3& a, const Vec3& b, const Vec3& c, double normal_length) {
  const double l2 = (b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm();
  return l2 > 0 ? 2.0 * std::sqrt(3.0) * normal_length / l2 : 0.0;
}

class Engine {
 public:
  Engine(IndexedMesh& mesh, const SimplifySettings& settings, const StopRule& stop, Placement placement,
         SimplifyObserver* observer, SimplifyResult& result)
      : mesh_(mesh),
        pos_(mesh.positions),
        indices_(mesh.indices),
        settings_(settings),
        stop_(stop),
        placement_(placement),
        observer_(observer),
        result_(result) {}

  void run();

 private:
  void reorder();
  void write_back();
  void build_adjacency();
  void classify_and_build_quadrics();
  // Per thread: a vertex's fan, and per neighbour w how many of its faces have w next (out) / previous (in) to it
  // and the first fan index i with prv[i] == w (what a search of prv would return), in an open-addressing table
  // keyed by w (kInvalidIndex: empty) whose used slots are emptied after each vertex.
  struct NeighbourCount {
    Index vertex = kInvalidIndex;
    std::uint32_t out = 0, in = 0, first_in = 0;
  };
  struct ClassifyScratch {
    std::vector<Index> nxt, prv, face;
    std::vector<std::uint32_t> nxt_slot, prv_slot;  // where nxt[i] / prv[i] are in `counts`
    std::vector<NeighbourCount> counts;             // all empty between vertices
  };
  void classify_vertex(Index v, const std::vector<Vec3>& face_normal, const std::vector<double>& face_area,
                       ClassifyScratch& scratch);
  void generate_candidates();
  void sort_candidates();
  // What one run of collapses gathers: the serial loop's, or one block's in the block phase (run()). A block owns
  // the vertices [lo, hi) and collapses only candidates whose closed neighbourhood lies inside them; its slots grow
  // into a region of the pool of its own, and it takes two mark stamps per link check from a range of its own.
  struct Worker {
    Index lo = 0, hi = 0;  // hi == 0: not a block
    bool live = false;     // a block run one after another that keeps face_count_ and stops at the target
    std::uint32_t stamp = 0;
    std::size_t pool_next = 0, pool_end = 0;
    std::vector<Index> changed;
    std::size_t faces_removed = 0;
    std::size_t collapses = 0;
    double max_applied = 0;
    bool over_bound = false;
    std::array<std::size_t, static_cast<std::size_t>(RejectReason::count_)> rejected{};
    [[nodiscard]] bool in_block() const { return hi != 0; }
  };
  enum class Outcome { applied, skipped, over_bound, deferred, target };
  [[nodiscard]] Outcome collapse(const Candidate& top, Worker& w);
  [[nodiscard]] bool block_phase(const std::vector<Index>& ranks, std::size_t shift, bool to_target,
                                 std::vector<Index>& deferred, Worker& pass);
  [[nodiscard]] bool fan_within(Index v, Index lo, Index hi) const;
  void prefetch_candidate(const Candidate& c, bool face_lists) const;
  [[nodiscard]] bool has_halfedge(Index from, Index to) const;

  [[nodiscard]] bool choose(Index a, Index b, Choice& choice, RejectReason& why) const;
  [[nodiscard]] Vec3 optimal_position(const Quadric& q, const Vec3& pa, const Vec3& pb) const;
  [[nodiscard]] Vec3 volume_preserving_position(const Quadric& q, Index a, Index b, const Vec3& start) const;
  [[nodiscard]] bool check_link(Index r, Index k, std::array<Index, 2>& removed_faces, int& removed_count,
                                std::uint32_t s1, std::uint32_t s2);
  [[nodiscard]] bool check_faces(Index moving, Index replacement, const Vec3& p, Index skip_vertex,
                                 RejectReason& why) const;
  [[nodiscard]] bool seam_allows(Index r, Index k) const;
  [[nodiscard]] int seam_mask(Index a, Index b) const;
  void sector(Index v, Index start, std::vector<Index>& out) const;
  [[nodiscard]] bool plan_wedges(const Choice& c, const std::array<Index, 2>& removed_faces, int removed_count,
                                 RejectReason& why);
  void commit_wedges(const Choice& c);
  void apply(const Choice& c, const std::array<Index, 2>& removed_faces, int removed_count, Worker& worker);
  void erase_face(Index v, Index f);
  void compact_pool(std::size_t extra);
  std::uint32_t next_stamp();
  void prefetch_vertex(Index v) const;
  void prefetch_ahead(std::size_t n) const;

  [[nodiscard]] std::span<const Index> faces_of(Index v) const { return {pool_.data() + slot_[v].begin, slot_[v].size}; }

  IndexedMesh& mesh_;             // its corner attributes are written back at the end
  std::vector<Vec3>& pos_;        // the caller's, written back at the end
  std::vector<Index>& indices_;   // the caller's, written back at the end
  // The engine works on its own copy, vertices in Morton order and faces by their first vertex: scanned meshes
  // often come with shuffled indices (bunny00), and every pass then missed the cache on nearly every access
  // (measured: 4x slower on shuffled than on sorted bunny00).
  std::vector<Index> tri_;
  std::vector<Index> vertex_old_;  // input index of each internal vertex
  std::vector<Index> face_old_;    // input index of each internal face
  const SimplifySettings& settings_;
  const StopRule& stop_;
  Placement placement_;
  SimplifyObserver* observer_;
  SimplifyResult& result_;

  std::size_t vertex_count_ = 0;
  std::size_t face_count_ = 0;  // faces alive
  // Everything a candidate's evaluation reads about a vertex, in two cache lines: the loop is bound by cache
  // misses on these (separate arrays cost about twice as many misses).
  struct alignas(64) VertexState {
    Quadric q;
    Vec3 p;
    std::uint32_t mark = 0;
    std::uint8_t flags = 0;
  };
  std::vector<VertexState> vx_;
  std::vector<Vec3> reference_normal_;  // unit area-weighted normal of the input at each vertex
  std::vector<Slot> slot_;
  std::vector<Index> pool_;
  std::uint32_t stamp_ = 0;
  // A pass's candidates, per run of faces (generate_candidates()), with the refusals counted there.
  struct Chunk {
    std::vector<Candidate> candidates;
    std::array<std::size_t, static_cast<std::size_t>(RejectReason::count_)> rejected{};
  };
  std::vector<Chunk> chunks_;
  std::size_t candidate_count_ = 0;
  std::vector<Index> changed_;  // the vertices flagged kChanged in this pass
  int candidates_passes_ = 0;
  std::vector<Candidate> sorted_;  // the chunks' candidates in cost order: the collapse loop reads them in sequence
  std::vector<Index> bucket_start_;
  std::vector<Index> ring_;
  double max_cost_ = 0;  // squared max_error_absolute
  // The block phase's candidate lists (ranks into sorted_) and per rank whether it was deferred.
  std::vector<Index> ranks_, deferred_, block_order_;
  std::vector<std::uint8_t> deferred_flag_;

  Wedges wedges_;
  AttributeQuadrics attributes_;  // active only with a positive attribute weight
  // The wedge update planned for the collapse being checked (plan_wedges), applied by commit_wedges: per side of
  // the collapsed edge (1 or 2), the wedge that r's corners and, when it changes, k's corners of that side get.
  struct WedgePlan {
    int sides = 1;
    bool k_changes = false;
    std::array<Index, 2> wedge{};
    std::array<bool, 2> fresh{};
    std::array<WedgeValue, 2> value{};
    std::array<std::vector<Index>, 2> r_faces, k_faces;
  } plan_;
  std::vector<Index> sector_;
};

// The engine's arrays are large and fresh (a3: about 700 MB over the run), and a first touch of a 4 KiB page costs
// ~14 µs on the virtual machines measured: they are filled in populated huge pages (populated_reserve.hpp), which
// took about a fifth of the one-thread time on a3 off.
template <typename Vector, typename T>
void fill_populated(Vector& v, std::size_t n, const T& value) {
  reserve_populated(v, n);
  v.assign(n, value);
}

std::uint32_t Engine::next_stamp() {
  if (++stamp_ == 0) {
    for (VertexState& v : vx_) v.mark = 0;
    stamp_ = 1;
  }
  return stamp_;
}

// Software prefetching. Both the edge sweep (vertices of faces further on) and the collapse loop (endpoints of
// candidates further on in cost order, then their face lists) know their next random accesses in advance; the
// hardware prefetcher does not follow indices, and both loops were bound by these cache misses (perf: the first
// loads of a vertex's flags, face list and triangles). Prefetches change no result.
constexpr std::size_t kPrefetchFaces = 8;    // faces ahead in the edge sweep
constexpr std::size_t kPrefetchVertex = 16;  // candidates ahead: their vertex states and slots
constexpr std::size_t kPrefetchFaceList = 8;  // candidates ahead: their face lists (slots fetched by then)

// The edge sweep runs on several threads above kParallelFaces faces, in runs of kChunkFaces faces.
constexpr std::size_t kParallelFaces = 16384;
constexpr std::size_t kChunkFaces = 2048;
// The collapse loop's blocks of vertex ids (Morton order: a block is a compact patch of the surface).
constexpr int kBlockBits = 16;
constexpr std::size_t kBlockVertices = std::size_t{1} << kBlockBits;

void Engine::prefetch_vertex(Index v) const {
  if (v == kInvalidIndex) return;
  const char* state = reinterpret_cast<const char*>(&vx_[v]);
  __builtin_prefetch(state);
  __builtin_prefetch(state + 64);
}

void Engine::prefetch_candidate(const Candidate& c, bool face_lists) const {
  if (face_lists) {
    __builtin_prefetch(pool_.data() + slot_[c.removed].begin);
    __builtin_prefetch(pool_.data() + slot_[c.kept].begin);
    return;
  }
  prefetch_vertex(c.removed);
  prefetch_vertex(c.kept);
  __builtin_prefetch(&slot_[c.removed]);
  __builtin_prefetch(&slot_[c.kept]);
}

void Engine::prefetch_ahead(std::size_t n) const {
  if (n + kPrefetchVertex < sorted_.size()) prefetch_candidate(sorted_[n + kPrefetchVertex], false);
  if (n + kPrefetchFaceList < sorted_.size()) prefetch_candidate(sorted_[n + kPrefetchFaceList], true);
}

std::uint32_t spread_bits(std::uint32_t x) {  // 10 bits → every third bit
  x &= 0x3ffu;
  x = (x | (x << 16)) & 0x030000ffu;
  x = (x | (x << 8)) & 0x0300f00fu;
  x = (x | (x << 4)) & 0x030c30c3u;
  x = (x | (x << 2)) & 0x09249249u;
  return x;
}

void Engine::reorder() {
  vertex_count_ = pos_.size();
  BoundingBox box;
  for (const Vec3& p : pos_) box.add(p);
  const double extent = box.is_empty() ? 0.0 : (box.max - box.min).maxCoeff();
  const double scale = extent > 0 ? 1023.0 / extent : 0.0;
  std::vector<std::uint64_t> keys;
  fill_populated(keys, vertex_count_, std::uint64_t{0});
  for (std::size_t v = 0; v < vertex_count_; ++v) {
    const Vec3 q = (pos_[v] - box.min) * scale;
    const std::uint32_t code = spread_bits(static_cast<std::uint32_t>(q.x())) |
                               (spread_bits(static_cast<std::uint32_t>(q.y())) << 1) |
                               (spread_bits(static_cast<std::uint32_t>(q.z())) << 2);
    keys[v] = (std::uint64_t{code} << 32) | v;
  }
  std::sort(keys.begin(), keys.end());
  std::vector<Index> new_of_old;
  fill_populated(new_of_old, vertex_count_, Index{0});
  fill_populated(vertex_old_, vertex_count_, Index{0});
  fill_populated(vx_, vertex_count_, VertexState{});
  for (std::size_t n = 0; n < vertex_count_; ++n) {
    const auto old = static_cast<Index>(keys[n] & 0xffffffffu);
    vertex_old_[n] = old;
    new_of_old[old] = static_cast<Index>(n);
    vx_[n].p = pos_[old];
  }
  // Faces by their smallest new vertex index (a stable counting sort).
  const std::size_t nf = indices_.size() / 3;
  std::vector<Index> start(vertex_count_ + 1, 0);
  const auto first_vertex = [&](std::size_t f) {
    return std::min({new_of_old[indices_[3 * f]], new_of_old[indices_[3 * f + 1]], new_of_old[indices_[3 * f + 2]]});
  };
  for (std::size_t f = 0; f < nf; ++f) ++start[first_vertex(f) + 1];
  for (std::size_t v = 0; v < vertex_count_; ++v) start[v + 1] += start[v];
  fill_populated(face_old_, nf, Index{0});
  fill_populated(tri_, 3 * nf, Index{0});
  for (std::size_t f = 0; f < nf; ++f) {
    const Index n = start[first_vertex(f)]++;
    face_old_[n] = static_cast<Index>(f);
    for (int k = 0; k < 3; ++k) tri_[3 * n + k] = new_of_old[indices_[3 * f + k]];
  }
}

void Engine::write_back() {
  wedges_.write_back(mesh_, face_old_, tri_);
  attributes_.write_back(mesh_, vertex_old_);
  for (std::size_t n = 0; n < vertex_count_; ++n) pos_[vertex_old_[n]] = vx_[n].p;
  const std::size_t nf = tri_.size() / 3;
  for (std::size_t n = 0; n < nf; ++n) {
    const Index f = face_old_[n];
    for (int k = 0; k < 3; ++k) {
      const Index v = tri_[3 * n + k];
      indices_[3 * f + k] = v == kInvalidIndex ? kInvalidIndex : vertex_old_[v];
    }
  }
}

void Engine::build_adjacency() {
  reorder();
  wedges_.build(mesh_, face_old_);
  attributes_.build(mesh_, settings_, vertex_old_, stop_.diagonal);
  const std::size_t nf = tri_.size() / 3;
  fill_populated(slot_, vertex_count_, Slot{});
  // Faces that repeat a vertex carry no surface: drop them up front.
  face_count_ = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    const Index a = tri_[3 * f], b = tri_[3 * f + 1], c = tri_[3 * f + 2];
    if (a == b || b == c || c == a) {
      tri_[3 * f] = tri_[3 * f + 1] = tri_[3 * f + 2] = kInvalidIndex;
      continue;
    }
    ++face_count_;
    ++slot_[a].size, ++slot_[b].size, ++slot_[c].size;
  }
  // Spare capacity per slot: a collapse merges two lists, most merges then fit in place.
  constexpr std::uint32_t kSpare = 3;
  Index offset = 0;
  for (Slot& s : slot_) {
    s.begin = offset;
    s.capacity = s.size + (s.size > 0 ? kSpare : 0);
    offset += s.capacity;
    s.size = 0;
  }
  reserve_populated(pool_, static_cast<std::size_t>(offset) * 3 / 2 + 16);
  pool_.resize(offset);
  for (std::size_t f = 0; f < nf; ++f) {
    if (tri_[3 * f] == kInvalidIndex) continue;
    for (int k = 0; k < 3; ++k) {
      Slot& s = slot_[tri_[3 * f + k]];
      pool_[s.begin + s.size++] = static_cast<Index>(f);
    }
  }
}

// Per vertex, from its face list alone: the kind of each incident edge (manifold, boundary, complex) from the
// counts of faces using it in each direction, the number of fans by walking them, the face and boundary quadrics,
// and the reference normal. O(Σ valence): how often each neighbour appears as a next / previous vertex of v's
// faces is counted in a small hash table keyed by neighbour (O(valence), emptied after each vertex through the
// slots it used), which replaced counting by search through the lists (armadillo: 59 → 34 M instructions here,
// of 222 M for the whole engine; cachegrind) and then arrays indexed by vertex (12 bytes × V on every thread).
// Every vertex is classified from its own face list and writes only its own state, so with several threads the
// vertices are shared out in runs, each thread with its own scratch: the result does not depend on the split.
void Engine::classify_and_build_quadrics() {
  const std::size_t nf = tri_.size() / 3;
  std::vector<Vec3> face_normal;  // unit
  std::vector<double> face_area;
  fill_populated(face_normal, nf, Vec3(Vec3::Zero()));
  fill_populated(face_area, nf, 0.0);
  const bool parallel = settings_.threads != 1 && face_count_ >= kParallelFaces;
  tbb::task_arena arena(parallel ? (settings_.threads > 0 ? settings_.threads : tbb::task_arena::automatic) : 1);
  const auto for_runs = [&](std::size_t n, const auto& body) {
    if (!parallel) return body(std::size_t{0}, n);
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096),
                        [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
    });
  };
  for_runs(nf, [&](std::size_t begin, std::size_t end) {
    for (std::size_t f = begin; f < end; ++f) {
      if (tri_[3 * f] == kInvalidIndex) continue;
      const Vec3 n = triangle_normal(vx_[tri_[3 * f]].p, vx_[tri_[3 * f + 1]].p, vx_[tri_[3 * f + 2]].p);
      const double len = n.norm();
      face_area[f] = 0.5 * len;
      if (len > 0) face_normal[f] = n / len;
    }
  });

  fill_populated(reference_normal_, vertex_count_, Vec3(Vec3::Zero()));
  tbb::enumerable_thread_specific<ClassifyScratch> scratch;
  for_runs(vertex_count_, [&](std::size_t begin, std::size_t end) {
    ClassifyScratch& s = scratch.local();
    for (std::size_t v = begin; v < end; ++v) classify_vertex(static_cast<Index>(v), face_normal, face_area, s);
  });
  if (attributes_.is_active()) {
    // A face's attribute terms are the same at its three corners: computed once per face.
    for (std::size_t f = 0; f < nf; ++f) {
      const Index* t = &tri_[3 * f];
      if (t[0] == kInvalidIndex) continue;
      Quadric terms;
      attributes_.add_face(t[0], t[1], t[2], vx_[t[0]].p, vx_[t[1]].p, vx_[t[2]].p, face_area[f], terms);
      vx_[t[0]].q += terms, vx_[t[1]].q += terms, vx_[t[2]].q += terms;
    }
  }
}

void Engine::classify_vertex(Index v, const std::vector<Vec3>& face_normal, const std::vector<double>& face_area,
                             ClassifyScratch& s) {
  const auto faces = faces_of(v);
  const std::size_t d = faces.size();
  if (d == 0) return;
  std::vector<Index>& nxt = s.nxt;
  std::vector<Index>& prv = s.prv;
  std::vector<Index>& face = s.face;
  nxt.resize(d), prv.resize(d), face.resize(d);
  Quadric q;
  Vec3 ref = Vec3::Zero();
  for (std::size_t i = 0; i < d; ++i) {
    const Index f = faces[i];
    const int c = tri_[3 * f] == v ? 0 : (tri_[3 * f + 1] == v ? 1 : 2);
    nxt[i] = tri_[3 * f + (c + 1) % 3];
    prv[i] = tri_[3 * f + (c + 2) % 3];
    face[i] = f;
    const Vec3& n = face_normal[f];
    q += Quadric::plane(n, -n.dot(vx_[v].p), face_area[f], face_area[f]);
    ref += (2.0 * face_area[f]) * n;  // the face's cross product
  }
  // At most n = min(2d, V) distinct neighbours. A usual fan gets at least 16d slots, so most lookups end at their
  // first one; a fan of more than 64 faces gets 2n to 4n slots (at least half empty): 16 bytes each, so even a
  // hub joined to every vertex costs O(V) per thread, not 16d slots of it.
  const std::size_t wanted = d <= 64 ? 16 * d : 2 * std::min<std::size_t>(2 * d, vertex_count_);
  const auto bits = static_cast<unsigned>(std::bit_width(wanted - 1));
  const auto mask = static_cast<std::uint32_t>((std::uint64_t{1} << bits) - 1);
  if (s.counts.size() <= mask) s.counts.resize(std::size_t{mask} + 1);
  std::vector<NeighbourCount>& counts = s.counts;
  const auto slot_of = [&](Index w) {
    std::uint32_t h = w & mask;  // neighbours have nearby ids (Morton order): their low bits differ
    for (;; h = (h + 1) & mask) {
      const Index k = counts[h].vertex;
      if ((k == w) | (k == kInvalidIndex)) break;  // one branch: whether found or empty does not predict
    }
    counts[h].vertex = w;
    return h;
  };
  s.nxt_slot.resize(d), s.prv_slot.resize(d);
  for (std::size_t i = 0; i < d; ++i) {
    const std::uint32_t sn = s.nxt_slot[i] = slot_of(nxt[i]);
    ++counts[sn].out;
    const std::uint32_t sp = s.prv_slot[i] = slot_of(prv[i]);
    counts[sp].first_in = counts[sp].in++ == 0 ? static_cast<std::uint32_t>(i) : counts[sp].first_in;
  }
  const auto in_index = [&](std::uint32_t slot) {
    return counts[slot].in > 0 ? static_cast<std::size_t>(counts[slot].first_in) : d;
  };
  bool complex = false;
  int boundary_out = 0, boundary_in = 0, seams = 0;
  std::size_t start = 0;
  for (std::size_t i = 0; i < d && !complex; ++i) {
    // Edge v → nxt[i]: the same direction count (out) must be 1, the reverse (in) 0 or 1.
    const std::uint32_t out_n = counts[s.nxt_slot[i]].out, in_n = counts[s.nxt_slot[i]].in;
    if (out_n != 1 || in_n > 1) complex = true;
    if (in_n == 1 && wedges_.is_active()) {
      // A seam edge gets the boundary's perpendicular plane, about the mean normal of its two faces (the same
      // plane at both ends); it makes v a seam vertex where the faces differ at v.
      const Index g = face[in_index(s.nxt_slot[i])];
      const bool at_v = !wedges_.same_at(tri_, face[i], g, v);
      if (at_v || !wedges_.same_at(tri_, face[i], g, nxt[i])) {
        seams += at_v ? 1 : 0;
        const Vec3 e = vx_[nxt[i]].p - vx_[v].p;
        const Vec3 nb = e.cross(face_normal[face[i]] + face_normal[g]);
        const double len = nb.norm();
        if (len > 0) {
          const Vec3 u = nb / len;
          q += Quadric::plane(u, -u.dot(vx_[v].p), settings_.boundary_weight * e.squaredNorm(), 0.0);
        }
      }
    }
    if (in_n == 0) {
      ++boundary_out;
      const Vec3 e = vx_[nxt[i]].p - vx_[v].p;
      const Vec3 nb = e.cross(face_normal[face[i]]);
      const double len = nb.norm();
      if (len > 0) {
        const Vec3 u = nb / len;
        q += Quadric::plane(u, -u.dot(vx_[v].p), settings_.boundary_weight * e.squaredNorm(), 0.0);
      }
    }
    // Edge prv[i] → v.
    const std::uint32_t in_p = counts[s.prv_slot[i]].in, out_p = counts[s.prv_slot[i]].out;
    if (in_p != 1 || out_p > 1) complex = true;
    if (out_p == 0) {
      ++boundary_in;
      start = i;  // the open fan starts at the face whose incoming edge is a boundary
      const Vec3 e = vx_[v].p - vx_[prv[i]].p;
      const Vec3 nb = e.cross(face_normal[face[i]]);
      const double len = nb.norm();
      if (len > 0) {
        const Vec3 u = nb / len;
        q += Quadric::plane(u, -u.dot(vx_[v].p), settings_.boundary_weight * e.squaredNorm(), 0.0);
      }
    }
  }
  if (!complex && boundary_out != boundary_in) complex = true;
  if (!complex && boundary_out > 1) complex = true;  // several open fans
  if (!complex) {
    // Walk the fan across v → nxt edges; it must visit every face once.
    std::size_t visited = 1, i = start;
    while (visited <= d) {
      const std::size_t next = in_index(s.nxt_slot[i]);
      if (next == d) break;  // reached the boundary
      i = next;
      if (i == start) break;
      ++visited;
    }
    if (visited != d) complex = true;
  }
  for (std::size_t i = 0; i < d; ++i) counts[s.nxt_slot[i]] = counts[s.prv_slot[i]] = NeighbourCount{};
  if (complex) {
    vx_[v].flags |= kComplex;
  } else if (boundary_out == 1) {
    vx_[v].flags |= kBoundary;
    if (settings_.preserve_boundary) vx_[v].flags |= kBorderLocked;
  }
  if (!complex && seams > 0) vx_[v].flags |= (seams == 2 && boundary_out == 0) ? kSeam : kSeamCorner;
  if (!settings_.locked_vertices.empty() && settings_.locked_vertices[vertex_old_[v]]) vx_[v].flags |= kLocked;
  vx_[v].q = q;
  const double len = ref.norm();
  reference_normal_[v] = len > 0 ? Vec3(ref / len) : Vec3::Zero();
}

Vec3 Engine::optimal_position(const Quadric& q, const Vec3& pa, const Vec3& pb) const {
  Vec3 p;
  if (q.minimizer(p)) {
    // A well-conditioned optimum far from the edge is still a numerical accident more often than a feature.
    const Vec3 mid = 0.5 * (pa + pb);
    if ((p - mid).squaredNorm() <= 4.0 * (pb - pa).squaredNorm()) return p;
  }
  return q.segment_minimizer(pa, pb);
}

// Lindstrom–Turk's volume constraint from the faces around edge a–b (volume_placement.hpp), applied to the
// quadric's optimum `start`; `start` itself where the moved point would leave the edge's neighbourhood.
Vec3 Engine::volume_preserving_position(const Quadric& q, Index a, Index b, const Vec3& start) const {
  VolumeConstraint volume;
  for (const Index f : faces_of(a)) {
    const Index* t = &tri_[3 * f];
    volume.add_face(vx_[t[0]].p, vx_[t[1]].p, vx_[t[2]].p);
  }
  for (const Index f : faces_of(b)) {
    const Index* t = &tri_[3 * f];
    if (t[0] != a && t[1] != a && t[2] != a) volume.add_face(vx_[t[0]].p, vx_[t[1]].p, vx_[t[2]].p);
  }
  const Vec3 p = detail::volume_preserving_position(q, start, volume);
  const Vec3 mid = 0.5 * (vx_[a].p + vx_[b].p);
  return (p - mid).squaredNorm() <= 4.0 * (vx_[b].p - vx_[a].p).squaredNorm() ? p : start;
}

bool Engine::choose(Index a, Index b, Choice& c, RejectReason& why) const {
  const std::uint8_t fa = vx_[a].flags, fb = vx_[b].flags;
  // a may go into b if a is free, and b is not complex unless a is interior.
  bool a_into_b = !(fa & kFixed) && (!(fb & kComplex) || !(fa & kBoundary));
  bool b_into_a = !(fb & kFixed) && (!(fa & kComplex) || !(fb & kBoundary));
  if (!a_into_b && !b_into_a) {
    why = ((fa | fb) & (kLocked | kComplex)) ? RejectReason::locked : RejectReason::boundary;
    return false;
  }
  const bool on_seam = ((fa | fb) & kSeamAny) != 0;
  if (on_seam) {
    a_into_b = a_into_b && seam_allows(a, b);
    b_into_a = b_into_a && seam_allows(b, a);
    if (!a_into_b && !b_into_a) {
      why = RejectReason::seam;
      return false;
    }
  }
  const Quadric q = vx_[a].q + vx_[b].q;
  // The cost of keeping vertex k where it is, with its own attributes.
  const auto cost_keeping = [&](Index k) {
    return attributes_.is_active() ? attributes_.mean_squared_error(q, a, b, vx_[k].p, k)
                                   : q.mean_squared_distance(vx_[k].p);
  };
  if (a_into_b && b_into_a) {
    // Two seam vertices of one seam edge: one goes into the other, so seam vertices stay input seam vertices and
    // the seam keeps its polyline (a position on the edge would drift off it collapse after collapse).
    if (placement_ == Placement::endpoint || on_seam) {
      double cost_keep_b, cost_keep_a;
      if (attributes_.is_active()) {
        attributes_.endpoint_errors(q, a, b, vx_[a].p, vx_[b].p, cost_keep_a, cost_keep_b);
      } else {
        cost_keep_b = q.mean_squared_distance(vx_[b].p);
        cost_keep_a = q.mean_squared_distance(vx_[a].p);
      }
      const bool keep_b = cost_keep_b < cost_keep_a || (cost_keep_b == cost_keep_a && b < a);
      c.removed = keep_b ? a : b;
      c.kept = keep_b ? b : a;
      c.position = vx_[c.kept].p;
      c.cost = keep_b ? cost_keep_b : cost_keep_a;
      return true;
    }
    // With attributes: the reduced quadric, i.e. the attributes at their optimum for any position.
    const Quadric placed = attributes_.is_active() ? attributes_.reduced(q, a, b) : q;
    c.position = optimal_position(placed, vx_[a].p, vx_[b].p);
    if (settings_.preserve_volume) c.position = volume_preserving_position(placed, a, b, c.position);
    c.cost = placed.mean_squared_distance(c.position);
    c.optimal = true;
    // Keep the boundary vertex (its kind survives), else the one nearer the new position (its birth index
    // describes the output vertex best).
    bool keep_b;
    if ((fa & kBoundary) != (fb & kBoundary)) {
      keep_b = (fb & kBoundary) != 0;
    } else {
      const double da = (vx_[a].p - c.position).squaredNorm(), db = (vx_[b].p - c.position).squaredNorm();
      keep_b = db < da || (db == da && b < a);
    }
    c.removed = keep_b ? a : b;
    c.kept = keep_b ? b : a;
    return true;
  }
  c.removed = a_into_b ? a : b;
  c.kept = a_into_b ? b : a;
  c.position = vx_[c.kept].p;  // the kept vertex is fixed
  c.cost = cost_keeping(c.kept);
  return true;
}

// The seam rows of the legality table at the top of this file (r into k).
bool Engine::seam_allows(Index r, Index k) const {
  const std::uint8_t fr = vx_[r].flags, fk = vx_[k].flags;
  if (fr & kSeamCorner) return false;
  if (fr & kSeam) return (fk & kSeamAny) && seam_mask(r, k) == 3;  // an edge of this seam at both ends
  if (!(fk & kSeamAny)) return true;
  // A vertex off the seams joins a seam vertex (which stays) across an edge where k's wedge is continuous.
  return !(fr & kBoundary) && seam_mask(r, k) == 0;
}

// Where the two faces of edge a–b differ: bit 0 at a, bit 1 at b (a material border: both); 0 on a boundary or
// non-manifold edge.
int Engine::seam_mask(Index a, Index b) const {
  std::array<Index, 2> f{};
  int n = 0;
  for (const Index g : faces_of(a)) {
    const Index* t = &tri_[3 * g];
    if (t[0] == b || t[1] == b || t[2] == b) {
      if (n == 2) return 0;  // non-manifold: never a seam edge the engine moves along
      f[n++] = g;
    }
  }
  if (n != 2) return 0;
  return (wedges_.same_at(tri_, f[0], f[1], a) ? 0 : 1) | (wedges_.same_at(tri_, f[0], f[1], b) ? 0 : 2);
}

// The faces around v reachable from `start` without crossing a seam edge (v's side of its seams holding start).
void Engine::sector(Index v, Index start, std::vector<Index>& out) const {
  out.clear();
  out.push_back(start);
  const auto faces = faces_of(v);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Index g = out[i];
    const Index* t = &tri_[3 * g];
    for (int j = 0; j < 3; ++j) {
      const Index u = t[j];
      if (u == v) continue;
      for (const Index h : faces) {  // the face across edge v–u
        if (h == g || std::find(out.begin(), out.end(), h) != out.end()) continue;
        const Index* s = &tri_[3 * h];
        if ((s[0] == u || s[1] == u || s[2] == u) && wedges_.same_at(tri_, g, h, v)) out.push_back(h);
      }
    }
  }
}

// Decides the wedges after collapsing c.removed (r) into c.kept (k), and refuses a collapse that would fold a seam
// onto itself or turn a UV triangle over. Sides: the removed faces f1, f2; r's corners on f_i's side take k's
// wedge of f_i. k moves (qem) only when neither vertex is on a seam: its one wedge then gets the attributes of the
// current face nearest to the new position, interpolated barycentrically there.
bool Engine::plan_wedges(const Choice& c, const std::array<Index, 2>& removed_faces, int removed_count,
                         RejectReason& why) {
  const Index r = c.removed, k = c.kept;
  const bool r_seam = (vx_[r].flags & kSeam) != 0;
  WedgePlan& plan = plan_;
  plan.sides = r_seam ? 2 : 1;
  plan.k_changes = c.position != vx_[k].p;
  if (r_seam) {
    if (removed_count != 2) {
      why = RejectReason::seam;
      return false;
    }
    // r's other seam edge must not be an edge of a removed face: the collapse would fold the seam onto k's.
    for (int i = 0; i < removed_count; ++i) {
      const Index* t = &tri_[3 * removed_faces[i]];
      const Index w = t[0] != r && t[0] != k ? t[0] : (t[1] != r && t[1] != k ? t[1] : t[2]);
      if (seam_mask(r, w) != 0) {
        why = RejectReason::seam;
        return false;
      }
    }
  }
  if (!wedges_.has_values()) return true;  // material borders only: nothing to carry
  const auto is_removed = [&](Index f) {
    return f == removed_faces[0] || (removed_count == 2 && f == removed_faces[1]);
  };
  for (int s = 0; s < 2; ++s) plan.r_faces[s].clear(), plan.k_faces[s].clear();
  // r's faces by side.
  if (r_seam) sector(r, removed_faces[0], sector_);
  for (const Index f : faces_of(r)) {
    if (is_removed(f)) continue;
    const bool first = !r_seam || std::find(sector_.begin(), sector_.end(), f) != sector_.end();
    plan.r_faces[first ? 0 : 1].push_back(f);
  }
  if (plan.k_changes) {
    for (const Index f : faces_of(k)) {
      if (!is_removed(f)) plan.k_faces[0].push_back(f);
    }
  }
  for (int s = 0; s < plan.sides; ++s) {
    const Index f = removed_faces[s];
    plan.wedge[s] = wedges_.at(tri_, f, k);
    plan.fresh[s] = plan.k_changes;
    if (!plan.k_changes) continue;
    double best = std::numeric_limits<double>::infinity();
    for (const Index v : {r, k}) {
      for (const Index g : faces_of(v)) {
        const Index* t = &tri_[3 * g];
        const TrianglePoint cp = closest_point_on_triangle(c.position, vx_[t[0]].p, vx_[t[1]].p, vx_[t[2]].p);
        if (cp.squared_distance < best) {
          best = cp.squared_distance;
          plan.value[s] = blend(wedges_.value(wedges_.at(tri_, g, t[0])), wedges_.value(wedges_.at(tri_, g, t[1])),
                                wedges_.value(wedges_.at(tri_, g, t[2])), cp.barycentric);
        }
      }
    }
  }
  if (!wedges_.has_uvs()) return true;
  // No UV triangle may turn over (or collapse) where it had an orientation.
  const auto keeps_orientation = [&](Index f, Index v, const Vec2& uv) {
    const double before = wedges_.uv_area(tri_, f, kInvalidIndex, uv);
    const double after = wedges_.uv_area(tri_, f, v, uv);
    return before > 0 ? after > 0 : (before < 0 ? after < 0 : true);
  };
  for (int s = 0; s < plan.sides; ++s) {
    const Vec2 uv = plan.fresh[s] ? plan.value[s].uv : wedges_.value(plan.wedge[s]).uv;
    for (const Index f : plan.r_faces[s]) {
      if (!keeps_orientation(f, r, uv)) {
        why = RejectReason::flip;
        return false;
      }
    }
    for (const Index f : plan.k_faces[s]) {
      if (!keeps_orientation(f, k, uv)) {
        why = RejectReason::flip;
        return false;
      }
    }
  }
  return true;
}

void Engine::commit_wedges(const Choice& c) {
  WedgePlan& plan = plan_;
  for (int s = 0; s < plan.sides; ++s) {
    const Index w = plan.fresh[s] ? wedges_.add(plan.value[s]) : plan.wedge[s];
    for (const Index f : plan.r_faces[s]) wedges_.set(tri_, f, c.removed, w);
    for (const Index f : plan.k_faces[s]) wedges_.set(tri_, f, c.kept, w);
  }
}

bool Engine::has_halfedge(Index from, Index to) const {
  for (const Index f : faces_of(from)) {
    const Index* t = &tri_[3 * f];
    const int c = t[0] == from ? 0 : (t[1] == from ? 1 : 2);
    if (t[(c + 1) % 3] == to) return true;
  }
  return false;
}

// One candidate per edge, streaming over the faces (coherent memory access, unlike following collapses around):
// a half-edge a → b stands for its edge when a < b, or when it is a boundary edge (it has no reverse).
// The faces are cut into fixed runs of kChunkFaces, each writing its candidates to its own list; read in chunk
// order the lists are the face-order list whatever the thread count (the sort reads them so, no copy is made).
void Engine::generate_candidates() {
  for (const Index v : changed_) vx_[v].flags &= static_cast<std::uint8_t>(~kChanged);
  changed_.clear();
  const std::size_t nf = tri_.size() / 3;
  const bool parallel = settings_.threads != 1 && face_count_ >= kParallelFaces;
  const std::size_t chunk_faces = parallel ? kChunkFaces : std::max<std::size_t>(nf, 1);
  const std::size_t chunk_count = (nf + chunk_faces - 1) / chunk_faces;
  if (chunks_.size() < chunk_count) chunks_.resize(chunk_count);
  for (std::size_t i = chunk_count; i < chunks_.size(); ++i) chunks_[i].candidates.clear();
  // Refusals by vertex kind are permanent: counted in the first pass only.
  const bool count_refusals = candidates_passes_++ == 0;
  // Read-only on the engine: safe to run in parallel.
  const auto sweep = [this, nf, chunk_faces, count_refusals](std::size_t chunk) {
    std::vector<Candidate>& out = chunks_[chunk].candidates;
    auto& rejected = chunks_[chunk].rejected;
    out.clear();
    rejected.fill(0);
    const std::size_t end = std::min(nf, (chunk + 1) * chunk_faces);
    // A closed mesh has 3/2 edges per face: reserved once, so the list does not grow by doubling to up to twice
    // that (on a3 the largest allocation of the run).
    const std::size_t faces = end - chunk * chunk_faces;
    if (out.capacity() == 0) out.reserve(faces * 3 / 2 + faces / 32 + 16);
    for (std::size_t f = chunk * chunk_faces; f < end; ++f) {
      if (f + kPrefetchFaces < end) {
        for (int j = 0; j < 3; ++j) prefetch_vertex(tri_[3 * (f + kPrefetchFaces) + j]);
      }
      const Index* t = &tri_[3 * f];
      if (t[0] == kInvalidIndex) continue;
      for (int j = 0; j < 3; ++j) {
        const Index a = t[j], b = t[j == 2 ? 0 : j + 1];
        if (a > b && !((vx_[a].flags & vx_[b].flags & kBoundary) && !has_halfedge(b, a))) continue;
        Choice c;
        RejectReason why;
        if (choose(a, b, c, why)) {
          out.push_back({static_cast<float>(c.cost), c.removed, c.kept});
        } else if (count_refusals) {
          ++rejected[static_cast<std::size_t>(why)];
        }
      }
    }
  };
  if (!parallel) {
    for (std::size_t i = 0; i < chunk_count; ++i) sweep(i);
  } else {
    tbb::task_arena arena(settings_.threads > 0 ? settings_.threads : tbb::task_arena::automatic);
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunk_count, 1),
                        [&](const tbb::blocked_range<std::size_t>& range) {
                          for (std::size_t i = range.begin(); i < range.end(); ++i) sweep(i);
                        });
    });
  }
  candidate_count_ = 0;
  for (std::size_t i = 0; i < chunk_count; ++i) {
    candidate_count_ += chunks_[i].candidates.size();
    if (!count_refusals) continue;
    for (std::size_t r = 0; r < result_.rejected.size(); ++r) result_.rejected[r] += chunks_[i].rejected[r];
  }
}

void Engine::sort_candidates() {
  bucket_start_.assign(kBuckets + 1, 0);
  for (const Chunk& chunk : chunks_) {
    for (const Candidate& c : chunk.candidates) ++bucket_start_[bucket_of(c.cost) + 1];
  }
  for (std::size_t b = 0; b < kBuckets; ++b) bucket_start_[b + 1] += bucket_start_[b];
  reserve_populated(sorted_, candidate_count_);
  sorted_.resize(candidate_count_);
  for (const Chunk& chunk : chunks_) {
    for (const Candidate& c : chunk.candidates) sorted_[bucket_start_[bucket_of(c.cost)]++] = c;
  }
}

// Link condition (Dey et al.) with a virtual vertex joined to all boundary vertices:
// |Lk(r) ∩ Lk(k)| == |Lk(rk)|, plus the tetrahedron exception (both valences 3 would leave two coincident faces).
bool Engine::check_link(Index r, Index k, std::array<Index, 2>& removed_faces, int& removed_count,
                        std::uint32_t s1, std::uint32_t s2) {
  for (const Index f : faces_of(k)) {
    vx_[tri_[3 * f]].mark = s1, vx_[tri_[3 * f + 1]].mark = s1, vx_[tri_[3 * f + 2]].mark = s1;
  }
  removed_count = 0;
  int common = 0;
  for (const Index f : faces_of(r)) {
    const Index* t = &tri_[3 * f];
    if (t[0] == k || t[1] == k || t[2] == k) {
      if (removed_count == 2) return false;
      removed_faces[removed_count++] = f;
    }
    for (int j = 0; j < 3; ++j) {
      const Index w = t[j];
      if (w != r && w != k && vx_[w].mark == s1) {
        vx_[w].mark = s2;
        ++common;
      }
    }
  }
  if (removed_count == 0) return false;
  const bool rb = vx_[r].flags & kBoundary, kb = vx_[k].flags & kBoundary;
  const int expected = removed_count + (removed_count == 1 ? 1 : 0);
  if (common + (rb && kb ? 1 : 0) != expected) return false;
  const std::size_t valence_r = slot_[r].size + (rb ? 2 : 0), valence_k = slot_[k].size + (kb ? 2 : 0);
  return !(valence_r == 3 && valence_k == 3);
}

// The faces of `moving` that do not contain `skip_vertex`, with `moving` moved to p and renamed `replacement`:
// none may turn against its current normal or against the input's normals at its corners, nor become a sliver.
bool Engine::check_faces(Index moving, Index replacement, const Vec3& p, Index skip_vertex,
                         RejectReason& why) const {
  const double min_quality = settings_.min_triangle_quality;
  for (const Index f : faces_of(moving)) {
    const Index* t = &tri_[3 * f];
    if (t[0] == skip_vertex || t[1] == skip_vertex || t[2] == skip_vertex) continue;
    const int c = t[0] == moving ? 0 : (t[1] == moving ? 1 : 2);
    const Index i1 = t[(c + 1) % 3], i2 = t[(c + 2) % 3];
    const Vec3& p0 = vx_[moving].p;
    const Vec3& p1 = vx_[i1].p;
    const Vec3& p2 = vx_[i2].p;
    const Vec3 n_old = triangle_normal(p0, p1, p2);
    const Vec3 n_new = triangle_normal(p, p1, p2);
    if (n_new.dot(n_old) <= 0) {
      why = RejectReason::flip;
      return false;
    }
    const Vec3 ref = reference_normal_[replacement] + reference_normal_[i1] + reference_normal_[i2];
    const double len_new = n_new.norm();
    if (n_new.dot(ref) <= kNormalMargin * len_new * ref.norm()) {
      why = RejectReason::flip;
      return false;
    }
    const double q_new = triangle_quality(p, p1, p2, len_new);
    if (len_new == 0 || (q_new < min_quality && q_new < triangle_quality(p0, p1, p2, n_old.norm()))) {
      why = RejectReason::degenerate;
      return false;
    }
  }
  return true;
}

void Engine::erase_face(Index v, Index f) {
  Slot& s = slot_[v];
  Index* begin = pool_.data() + s.begin;
  Index* end = begin + s.size;
  Index* it = std::find(begin, end, f);
  if (it == end) return;
  std::copy(it + 1, end, it);
  --s.size;
}

void Engine::compact_pool(std::size_t extra) {
  std::size_t total = extra;
  for (Index v = 0; v < vertex_count_; ++v) {
    if (!(vx_[v].flags & kDead)) total += slot_[v].size + 2;
  }
  std::vector<Index> fresh;
  reserve_populated(fresh, total * 3 / 2 + 16);
  for (Index v = 0; v < vertex_count_; ++v) {
    Slot& s = slot_[v];
    if (vx_[v].flags & kDead) {
      s = Slot{};
      continue;
    }
    const Index begin = static_cast<Index>(fresh.size());
    fresh.insert(fresh.end(), pool_.begin() + s.begin, pool_.begin() + s.begin + s.size);
    fresh.resize(fresh.size() + 2);
    s.begin = begin;
    s.capacity = s.size + 2;
  }
  pool_.swap(fresh);
}

void Engine::apply(const Choice& c, const std::array<Index, 2>& removed_faces, int removed_count, Worker& worker) {
  const Index r = c.removed, k = c.kept;
  if (wedges_.has_values()) commit_wedges(c);
  for (int i = 0; i < removed_count; ++i) {
    const Index f = removed_faces[i];
    for (int j = 0; j < 3; ++j) {
      const Index w = tri_[3 * f + j];
      if (w != r) erase_face(w, f);  // k and the opposite vertex
    }
  }
  if (observer_) {
    CollapseRecord record;
    record.kept = vertex_old_[k];
    record.removed = vertex_old_[r];
    record.kept_position_before = vx_[k].p;
    record.removed_position = vx_[r].p;
    record.new_position = c.position;
    record.error = std::sqrt(c.cost) / stop_.diagonal;
    std::array<Index, 2> input_faces{};
    for (int i = 0; i < removed_count; ++i) input_faces[i] = face_old_[removed_faces[i]];
    record.removed_faces = std::span<const Index>(input_faces.data(), static_cast<std::size_t>(removed_count));
    observer_->on_collapse(record);
  }
  for (int i = 0; i < removed_count; ++i) {
    const Index f = removed_faces[i];
    tri_[3 * f] = tri_[3 * f + 1] = tri_[3 * f + 2] = kInvalidIndex;
  }
  // Merge r's surviving faces into k's slot, renaming r to k.
  std::uint32_t extra = 0;
  for (const Index f : faces_of(r)) {
    Index* t = &tri_[3 * f];
    if (t[0] == kInvalidIndex) continue;
    (t[0] == r ? t[0] : (t[1] == r ? t[1] : t[2])) = k;
    ++extra;
  }
  const std::uint32_t merged = slot_[k].size + extra;
  if (merged > slot_[k].capacity) {
    const std::size_t capacity = merged + 4;
    Index begin;
    if (worker.in_block()) {  // collapse() made sure the block's region holds it
      begin = static_cast<Index>(worker.pool_next);
      worker.pool_next += capacity;
    } else {
      if (pool_.size() + capacity > pool_.capacity()) compact_pool(capacity);
      begin = static_cast<Index>(pool_.size());
      pool_.resize(pool_.size() + capacity);
    }
    Slot& s = slot_[k];
    std::copy(pool_.begin() + s.begin, pool_.begin() + s.begin + s.size, pool_.begin() + begin);
    s.begin = begin;
    s.capacity = static_cast<std::uint32_t>(capacity);
  }
  Slot& sk = slot_[k];
  const Slot& sr = slot_[r];
  for (std::uint32_t i = 0; i < sr.size; ++i) {
    const Index f = pool_[sr.begin + i];
    if (tri_[3 * f] != kInvalidIndex) pool_[sk.begin + sk.size++] = f;
  }
  slot_[r] = Slot{sr.begin, 0, 0};

  vx_[k].flags |= vx_[r].flags & kBoundary;
  vx_[r].flags |= kDead;
  vx_[k].q += vx_[r].q;
  vx_[k].p = c.position;
  if (attributes_.is_active()) {
    attributes_.merge(k, r);
    if (c.optimal) attributes_.set_optimal(k, c.position, vx_[k].q.weight);
  }
  if (!(vx_[k].flags & kChanged)) (worker.in_block() ? worker.changed : changed_).push_back(k);
  vx_[k].flags |= kChanged;
  if (worker.in_block() && !worker.live) {
    worker.faces_removed += static_cast<std::size_t>(removed_count);
  } else {
    face_count_ -= static_cast<std::size_t>(removed_count);
  }
  ++worker.collapses;
  worker.max_applied = std::max(worker.max_applied, c.cost);
}

bool Engine::fan_within(Index v, Index lo, Index hi) const {
  for (const Index f : faces_of(v)) {
    const Index* t = &tri_[3 * f];
    if (t[0] - lo >= hi - lo || t[1] - lo >= hi - lo || t[2] - lo >= hi - lo) return false;
  }
  return true;
}

// One candidate of a pass: stale (an endpoint was kept by a collapse of this pass, or removed), illegal, over the
// error bound, deferred (in a block: its closed neighbourhood reaches out of the block, or k's face list would
// outgrow the block's pool region), or applied. choose() (and a volume placement) runs before the fans are checked
// and may read neighbours outside the block; that is safe because a vertex sharing a face with one of this block's
// vertices never passes another block's fan check, so no block moves it while this one runs. Both fans are inside
// the block before anything is written: a block writes only its own vertices, the faces made of them and its own
// region, and the result does not depend on what runs beside it.
Engine::Outcome Engine::collapse(const Candidate& top, Worker& w) {
  if ((vx_[top.removed].flags | vx_[top.kept].flags) & (kDead | kChanged)) return Outcome::skipped;
  Choice c;
  RejectReason why;
  if (!choose(top.removed, top.kept, c, why)) return Outcome::skipped;
  if (c.cost > max_cost_) return Outcome::over_bound;
  const auto refuse = [&w](RejectReason reason) {
    ++w.rejected[static_cast<std::size_t>(reason)];
    return Outcome::skipped;
  };
  if (w.in_block() && !(fan_within(c.removed, w.lo, w.hi) && fan_within(c.kept, w.lo, w.hi))) {
    return Outcome::deferred;
  }
  std::uint32_t s1, s2;
  if (w.in_block()) {
    s1 = ++w.stamp;
    s2 = ++w.stamp;
  } else {
    s1 = next_stamp();
    s2 = next_stamp();
  }
  std::array<Index, 2> removed_faces{};
  int removed_count = 0;
  if (!check_link(c.removed, c.kept, removed_faces, removed_count, s1, s2)) return refuse(RejectReason::link_condition);
  if (w.in_block()) {
    const std::size_t merged = std::size_t{slot_[c.kept].size} + slot_[c.removed].size - 2 * removed_count;
    if (merged > slot_[c.kept].capacity && w.pool_next + merged + 4 > w.pool_end) return Outcome::deferred;
  }
  if ((!w.in_block() || w.live) && face_count_ - static_cast<std::size_t>(removed_count) < stop_.target_faces) {
    return Outcome::target;  // a two-face collapse would overshoot a target one face away
  }
  if (!check_faces(c.removed, c.kept, c.position, c.kept, why) ||
      (c.position != vx_[c.kept].p && !check_faces(c.kept, c.kept, c.position, c.removed, why))) {
    return refuse(why);
  }
  if (wedges_.is_active() && !plan_wedges(c, removed_faces, removed_count, why)) return refuse(why);
  if (observer_ && !observer_->allow_collapse(vertex_old_[c.kept], vertex_old_[c.removed], c.position)) {
    return refuse(RejectReason::observer);
  }
  apply(c, removed_faces, removed_count, w);
  return Outcome::applied;
}

// Block phase over the candidates `ranks` (indices into sorted_, ascending). The vertices (Morton order) are cut
// into blocks of kBlockVertices ids, offset by `shift`; each block takes, in cost order, the candidates with both
// endpoints in it. Blocks are independent (collapse()), so they run on several threads, and the result is that of
// running them one after the other in any order: it depends on neither the thread count nor the timing. What a
// block defers is returned in cost order. The counts of the blocks go into `pass`. `to_target`: the blocks run one
// after the other in block order and stop at the target face count; returns whether it was reached.
bool Engine::block_phase(const std::vector<Index>& ranks, std::size_t shift, bool to_target,
                         std::vector<Index>& deferred, Worker& pass) {
  const std::size_t block_count = ((vertex_count_ + shift) >> kBlockBits) + 1;
  const auto block_of = [shift](Index v) { return (std::size_t{v} + shift) >> kBlockBits; };
  std::vector<std::size_t> start(block_count + 1, 0);
  for (const Index n : ranks) {
    const std::size_t b = block_of(sorted_[n].removed);
    if (b == block_of(sorted_[n].kept)) ++start[b + 1];
  }
  for (std::size_t b = 0; b < block_count; ++b) start[b + 1] += start[b];
  block_order_.resize(start[block_count]);
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  for (const Index n : ranks) {
    deferred_flag_[n] = 1;  // cleared by its block unless it defers it; set for good when it spans two blocks
    const std::size_t b = block_of(sorted_[n].removed);
    if (b == block_of(sorted_[n].kept)) block_order_[fill[b]++] = n;
  }
  const std::size_t count = block_order_.size();
  // Each block's slots grow into a region of its own, 1 entry per candidate: on a3 (1.66 M vertices) the blocks
  // used none in the first pass and 0.03-0.5 per candidate later; the rest is wasted until the pool is compacted.
  std::vector<std::size_t> region(block_count + 1, 0);
  for (std::size_t b = 0; b < block_count; ++b) {
    const std::size_t n = start[b + 1] - start[b];
    region[b + 1] = region[b] + (n > 0 ? n + 64 : 0);
  }
  if (pool_.size() + region[block_count] > pool_.capacity()) compact_pool(region[block_count]);
  const std::size_t pool_base = pool_.size();
  pool_.resize(pool_base + region[block_count]);
  // Two mark stamps per candidate, a disjoint range per block.
  if (stamp_ > std::numeric_limits<std::uint32_t>::max() - 2 * count - 2) {
    for (VertexState& v : vx_) v.mark = 0;
    stamp_ = 0;
  }
  std::vector<Worker> workers(block_count);
  for (std::size_t b = 0; b < block_count; ++b) {
    Worker& w = workers[b];
    w.lo = static_cast<Index>((b << kBlockBits) > shift ? (b << kBlockBits) - shift : 0);
    w.hi = static_cast<Index>(((b + 1) << kBlockBits) - shift);
    w.stamp = stamp_ + static_cast<std::uint32_t>(2 * start[b]);
    w.pool_next = pool_base + region[b];
    w.pool_end = pool_base + region[b + 1];
    w.live = to_target;
  }
  stamp_ += static_cast<std::uint32_t>(2 * count);
  bool reached = false;  // only when to_target
  const auto run_block = [&](std::size_t b) {
    Worker& w = workers[b];
    const std::size_t end = start[b + 1];
    for (std::size_t i = start[b]; i < end; ++i) {
      if (i + kPrefetchVertex < end) prefetch_candidate(sorted_[block_order_[i + kPrefetchVertex]], false);
      if (i + kPrefetchFaceList < end) prefetch_candidate(sorted_[block_order_[i + kPrefetchFaceList]], true);
      const Index n = block_order_[i];
      const Outcome outcome = to_target && face_count_ <= stop_.target_faces ? Outcome::target
                                                                             : collapse(sorted_[n], w);
      if (outcome == Outcome::target) {
        reached = true;
        return;
      }
      if (outcome == Outcome::over_bound) w.over_bound = true;
      if (outcome != Outcome::deferred) deferred_flag_[n] = 0;
    }
  };
  // The wedge plan is one per engine, and the observer hears the collapses in block order.
  const bool parallel = !to_target && settings_.threads != 1 && face_count_ >= kParallelFaces && !observer_ &&
                        !wedges_.is_active();
  if (!parallel) {
    for (std::size_t b = 0; b < block_count && !reached; ++b) run_block(b);
  } else {
    tbb::task_arena arena(settings_.threads > 0 ? settings_.threads : tbb::task_arena::automatic);
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, block_count, 1),
                        [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t b = r.begin(); b < r.end(); ++b) run_block(b);
                        });
    });
  }
  for (Worker& w : workers) {
    face_count_ -= w.faces_removed;
    changed_.insert(changed_.end(), w.changed.begin(), w.changed.end());
    pass.collapses += w.collapses;
    pass.max_applied = std::max(pass.max_applied, w.max_applied);
    pass.over_bound = pass.over_bound || w.over_bound;
    for (std::size_t r = 0; r < pass.rejected.size(); ++r) pass.rejected[r] += w.rejected[r];
  }
  deferred.clear();
  if (reached) return true;
  for (const Index n : ranks) {
    if (deferred_flag_[n]) deferred.push_back(n);
  }
  return false;
}

// Passes of collapses in cost order (meshoptimizer's scheme, applied here to an exact incremental adjacency):
// every pass evaluates all edges in one coherent sweep, sorts them, and applies them cheapest first up to a pass
// limit. A candidate whose endpoint has changed during the pass is stale and waits for the next pass; all others
// keep their exact cost, so within the limit the order is the greedy one. Compared with a heap updated after every
// collapse this trades ~3 re-evaluations per edge for sequential memory access (measured on bunny00: the binary
// heap spent 45 % of the run in cache misses, the bucket queue that replaced it still ran at a third of
// meshopt_simplify's rate because of the random re-evaluations).
// On a mesh of more than one block, the first candidates of a pass, as many as cannot reach the target face count
// even if each removed two faces, go through the block phase (block_phase(): cost order inside each block of
// vertices), then what reached across a block border through blocks shifted by half a block, then what is left
// one by one in cost order; the rest of the pass runs one by one as above. Nothing in it depends on the thread count.
// With target_independent_order, a pass that could reach the target sends all its candidates within the limit
// through the same phases, run one block after the other up to the target, so a run to N faces is the prefix of
// a longer one.
void Engine::run() {
  build_adjacency();
  classify_and_build_quadrics();
  result_.collapses = 0;

  const std::size_t initial_faces = face_count_;
  const std::size_t target = stop_.target_faces;
  const std::size_t work = initial_faces > target ? initial_faces - target : 0;
  const std::size_t progress_step = std::max<std::size_t>(1, work / 100);
  std::size_t next_progress = initial_faces > progress_step ? initial_faces - progress_step : 0;
  max_cost_ = stop_.max_error_absolute * stop_.max_error_absolute;
  double max_applied = 0;
  const bool blocks = vertex_count_ > kBlockVertices;
  // False when the callback cancels.
  const auto report_progress = [&] {
    if (!settings_.progress || face_count_ > next_progress) return true;
    next_progress = face_count_ > progress_step ? face_count_ - progress_step : 0;
    const double done = work > 0 ? static_cast<double>(initial_faces - face_count_) / static_cast<double>(work) : 1;
    return settings_.progress(std::min(1.0, done));
  };

  StopReason reason = StopReason::no_legal_collapse;
  bool unlimited = false;  // the previous pass was cut by its limit without applying anything
  bool finished = false;
  while (!finished) {
    if (face_count_ <= target) {
      reason = stop_.target_reason;
      break;
    }
    generate_candidates();
    if (candidate_count_ == 0) break;
    sort_candidates();
    // Pass limit (meshoptimizer's heuristic): 1.5 × the cost at half the collapses still needed. Past it, costs
    // are about to be changed by this pass's collapses; they are re-evaluated in the next pass. With
    // target_independent_order the collapses are counted as if the run went on to no faces (F / 2), so the order
    // does not depend on the target.
    const std::size_t goal = settings_.target_independent_order ? face_count_ / 2 : (face_count_ - target) / 2;
    double limit = max_cost_;
    if (!unlimited && goal / 2 < sorted_.size()) {
      limit = std::min(limit, 1.5 * static_cast<double>(sorted_[goal / 2].cost));
    }
    Worker pass;
    bool cut = false;
    std::size_t first_serial = 0;
    if (blocks) {
      std::size_t within = 0;
      while (within < sorted_.size() && static_cast<double>(sorted_[within].cost) <= limit) ++within;
      const std::size_t safe = face_count_ > target ? (face_count_ - target - 1) / 2 : 0;
      const bool to_target = within > safe && settings_.target_independent_order;
      first_serial = to_target ? within : std::min(within, safe);
      ranks_.resize(first_serial);
      std::iota(ranks_.begin(), ranks_.end(), Index{0});
      deferred_flag_.resize(std::max(deferred_flag_.size(), first_serial));
      finished = block_phase(ranks_, 0, to_target, deferred_, pass) ||
                 block_phase(deferred_, kBlockVertices / 2, to_target, ranks_, pass);
      for (std::size_t i = 0; i < ranks_.size() && !finished; ++i) {
        if (i + kPrefetchVertex < ranks_.size()) prefetch_candidate(sorted_[ranks_[i + kPrefetchVertex]], false);
        const Outcome outcome = face_count_ <= target ? Outcome::target : collapse(sorted_[ranks_[i]], pass);
        if (outcome == Outcome::target) finished = true;
        if (outcome == Outcome::over_bound) pass.over_bound = true;
      }
      if (finished) {
        reason = stop_.target_reason;
      } else if (!report_progress()) {
        reason = StopReason::cancelled;
        finished = true;
      }
    }
    for (std::size_t n = first_serial; n < sorted_.size() && !finished; ++n) {
      prefetch_ahead(n);
      const Candidate& top = sorted_[n];
      if (face_count_ <= target) {
        reason = stop_.target_reason;
        finished = true;
        break;
      }
      if (static_cast<double>(top.cost) > limit) {
        (static_cast<double>(top.cost) > max_cost_ ? pass.over_bound : cut) = true;
        break;
      }
      const Outcome outcome = collapse(top, pass);
      if (outcome == Outcome::target) {
        reason = stop_.target_reason;
        finished = true;
      } else if (outcome == Outcome::over_bound) {
        pass.over_bound = true;
      } else if (outcome == Outcome::applied && !report_progress()) {
        reason = StopReason::cancelled;
        finished = true;
      }
    }
    result_.collapses += pass.collapses;
    for (std::size_t r = 0; r < pass.rejected.size(); ++r) result_.rejected[r] += pass.rejected[r];
    max_applied = std::max(max_applied, pass.max_applied);
    if (finished) break;
    if (pass.collapses == 0) {
      if (cut && !unlimited) {
        unlimited = true;
        continue;
      }
      reason = pass.over_bound ? StopReason::max_error : StopReason::no_legal_collapse;
      break;
    }
    unlimited = false;
  }
  if (face_count_ <= target && reason != StopReason::cancelled) reason = stop_.target_reason;
  write_back();
  result_.stop_reason = reason;
  result_.error_absolute = std::sqrt(max_applied);
  result_.error = result_.error_absolute / stop_.diagonal;
}

}  // namespace

void collapse_edges(IndexedMesh& mesh, const SimplifySettings& settings, const StopRule& stop, Placement placement,
                    SimplifyObserver* observer, SimplifyResult& result) {
  Engine engine(mesh, settings, stop, placement, observer, result);
  engine.run();
}

}  // namespace meshlod::detail
