#include "meshlod/multires/pm_format.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>

#include "meshlod/core/error.hpp"
#include "meshlod/io/atomic_file.hpp"
#include "range_coder.hpp"

namespace meshlod {
namespace {

using detail::RangeDecoder;
using detail::RangeEncoder;
using detail::UIntModel;
using QPos = std::array<std::int64_t, 3>;

constexpr char kMagic[8] = {'M', 'E', 'S', 'H', 'L', 'D', 'P', 'M'};
constexpr std::uint32_t kVersion = 2;
constexpr std::size_t kHeaderBytes = 80;
constexpr std::uint32_t kFlagKeptMoves = 1;
constexpr std::size_t kFirstBlock = 64, kMaxBlock = 16384;
// Split residuals are coded with one model per role (two tangent axes, then the normal axis) and per bit length of
// the neighbours' spread along that axis.
constexpr std::size_t kScaleContexts = 18;

// Error levels: 16 steps per octave, 0 = exactly zero.
std::uint32_t quantize_error(double e) {
  if (!(e > 0)) return 0;
  const double q = std::round(16.0 * std::log2(e)) + 2048.0;
  return static_cast<std::uint32_t>(std::clamp(q, 1.0, 4095.0));
}
double dequantize_error(std::uint32_t q) { return q == 0 ? 0.0 : std::exp2((static_cast<double>(q) - 2048.0) / 16.0); }

// The models, shared by encoder and decoder and carried from block to block.
struct Models {
  std::uint16_t explicit_flag = detail::kProbInit;
  std::array<UIntModel, 13> run_length;  // by min(fan size, 12)
  std::array<std::uint16_t, 4> new_faces{detail::kProbInit, detail::kProbInit, detail::kProbInit, detail::kProbInit};
  std::uint16_t mask_bit = detail::kProbInit;
  std::uint16_t face_pair = detail::kProbInit;
  std::uint16_t orientation = detail::kProbInit;
  std::array<std::array<UIntModel, 3>, kScaleContexts> residual;
  std::array<UIntModel, 3> kept_residual, base_residual;
  UIntModel error_step;
  UIntModel split_vertex;
};

// The decoder-side state both ends replay: the current faces, the vertex → face lists and the quantized positions.
struct Replay {
  std::vector<Index> corners;
  std::vector<std::vector<Index>> vertex_faces;
  std::vector<QPos> pos;

  struct FanFace {
    Index face, next, prev;  // the face, the vertex after s in it, the vertex before s
    bool has_pred;
  };

  void add_face(Index a, Index b, Index c) {
    const auto f = static_cast<Index>(corners.size() / 3);
    corners.insert(corners.end(), {a, b, c});
    for (const Index v : {a, b, c}) vertex_faces[v].push_back(f);
  }

  // The faces around s ordered fan by fan (each open fan from its first face; a closed fan from its smallest id).
  std::vector<FanFace> fan(Index s) const {
    std::vector<FanFace> all;
    for (const Index f : vertex_faces[s]) {
      int slot = 0;
      while (slot < 3 && corners[3 * f + slot] != s) ++slot;
      all.push_back({f, corners[3 * f + (slot + 1) % 3], corners[3 * f + (slot + 2) % 3], false});
    }
    std::sort(all.begin(), all.end(), [](const FanFace& x, const FanFace& y) { return x.face < y.face; });
    for (auto& x : all) {
      for (const auto& y : all) x.has_pred = x.has_pred || (&x != &y && y.next == x.prev);
    }
    std::vector<FanFace> out;
    std::vector<char> used(all.size(), 0);
    const auto walk = [&](std::size_t start) {
      std::size_t cur = start;
      while (true) {
        used[cur] = 1;
        out.push_back(all[cur]);
        std::size_t nxt = all.size();
        for (std::size_t k = 0; k < all.size(); ++k) {
          if (!used[k] && all[k].prev == all[cur].next) {
            nxt = k;
            break;
          }
        }
        if (nxt == all.size()) break;
        cur = nxt;
      }
    };
    for (std::size_t k = 0; k < all.size(); ++k) {
      if (!used[k] && !all[k].has_pred) walk(k);
    }
    for (std::size_t k = 0; k < all.size(); ++k) {
      if (!used[k]) walk(k);
    }
    return out;
  }

  // Moves face f's corner that holds s to r.
  void repoint(Index f, Index s, Index r) {
    for (int slot = 0; slot < 3; ++slot) {
      if (corners[3 * f + slot] == s) corners[3 * f + slot] = r;
    }
    auto& list = vertex_faces[s];
    list.erase(std::find(list.begin(), list.end(), f));
    vertex_faces[r].push_back(f);
  }

  // Prediction of the new vertex r split from s: the rounded mean of the corners of r's faces other than r, where a
  // face holding s counts s twice instead of its third corner. A half-edge collapse takes a short edge, so r lies
  // nearer s than the centre of its ring (armadillo: 40.5 -> 39.9 bits/vertex).
  QPos predict(Index r, Index s) const {
    QPos sum{0, 0, 0};
    std::int64_t count = 0;
    for (const Index f : vertex_faces[r]) {
      const Index* t = &corners[3 * f];
      const bool holds_s = t[0] == s || t[1] == s || t[2] == s;
      for (int slot = 0; slot < 3; ++slot) {
        const Index v = t[slot];
        if (v == r || (holds_s && v != s)) continue;
        const std::int64_t w = holds_s ? 2 : 1;
        for (int a = 0; a < 3; ++a) sum[a] += w * pos[v][a];
        count += w;
      }
    }
    if (count == 0) return sum;
    for (auto& x : sum) x = static_cast<std::int64_t>(std::floor(static_cast<double>(x) / count + 0.5));
    return sum;
  }

  // The area vector of the polygon of r's neighbours (the sum over r's faces of (a − c) × (b − c) with a, b the
  // corners after r): the normal of the surface there, without r's own position.
  std::array<double, 3> ring_normal(Index r, const QPos& c) const {
    std::array<double, 3> n{0.0, 0.0, 0.0};
    for (const Index f : vertex_faces[r]) {
      int slot = 0;
      while (slot < 3 && corners[3 * f + slot] != r) ++slot;
      const QPos& a = pos[corners[3 * f + (slot + 1) % 3]];
      const QPos& b = pos[corners[3 * f + (slot + 2) % 3]];
      std::array<double, 3> u, w;
      for (int k = 0; k < 3; ++k) {
        u[k] = static_cast<double>(a[k] - c[k]);
        w[k] = static_cast<double>(b[k] - c[k]);
      }
      n[0] += u[1] * w[2] - u[2] * w[1];
      n[1] += u[2] * w[0] - u[0] * w[2];
      n[2] += u[0] * w[1] - u[1] * w[0];
    }
    return n;
  }

  // The context of each axis of r's residual: the bit length of the neighbours' mean distance from the prediction
  // along that axis (residuals scale with the local edge length and are smaller across a flat patch).
  std::array<std::size_t, 3> scale_contexts(Index r, const QPos& pred) const {
    QPos sum{0, 0, 0};
    std::int64_t count = 0;
    for (const Index f : vertex_faces[r]) {
      for (int slot = 0; slot < 3; ++slot) {
        const Index v = corners[3 * f + slot];
        if (v == r) continue;
        for (int a = 0; a < 3; ++a) sum[a] += std::abs(pos[v][a] - pred[a]);
        ++count;
      }
    }
    std::array<std::size_t, 3> ctx{0, 0, 0};
    if (count == 0) return ctx;
    for (int a = 0; a < 3; ++a) {
      const auto mean = static_cast<std::uint32_t>(std::min<std::int64_t>(sum[a] / count, 0xFFFFFFFF));
      ctx[a] = std::min<std::size_t>(UIntModel::length_of(mean), kScaleContexts - 1);
    }
    return ctx;
  }
};

// The run form of a split: the moved faces are fan[j .. j+m) within one fan (cyclic when the fan is closed).
struct Run {
  std::size_t j = 0, m = 0;
};

// Returns the run and the predicted new faces when the moved set has run form.
bool find_run(const std::vector<Replay::FanFace>& fan, const std::vector<char>& moved, Run& run) {
  const std::size_t d = fan.size();
  // fan boundaries: faces k .. with the same fan; a face's successor is k+1 when fan[k+1].prev == fan[k].next.
  std::size_t starts = 0;
  std::size_t count = 0;
  for (std::size_t k = 0; k < d; ++k) count += moved[k] ? 1 : 0;
  if (count == 0 || count == d) return false;
  for (std::size_t k = 0; k < d; ++k) {
    if (!moved[k]) continue;
    // predecessor of k within its fan
    std::size_t pred = d;
    if (k > 0 && fan[k - 1].next == fan[k].prev) pred = k - 1;
    else {
      // closed fan wrapping: the last face of k's fan whose next is k's prev
      for (std::size_t q = k + 1; q < d && pred == d; ++q) {
        if (q + 1 < d && fan[q + 1].prev == fan[q].next) continue;
        if (fan[q].next == fan[k].prev) pred = q;
        break;
      }
    }
    if (pred == d || !moved[pred]) {
      ++starts;
      run.j = k;
    }
  }
  if (starts != 1) return false;
  // length: follow successors from j
  std::size_t k = run.j, m = 0;
  while (m < d && moved[k]) {
    ++m;
    std::size_t nxt = d;
    if (k + 1 < d && fan[k + 1].prev == fan[k].next) nxt = k + 1;
    else {
      for (std::size_t q = k + 1; q-- > 0;) {  // wrap to the start of k's fan
        if (q > 0 && fan[q].prev == fan[q - 1].next) continue;
        if (fan[q].prev == fan[k].next) nxt = q;
        break;
      }
    }
    if (nxt == d) break;
    k = nxt;
  }
  run.m = m;
  return m == count;
}

// The two predicted new faces of a run: (s, r, prev of the first moved face), (r, s, next of the last one).
std::array<std::array<Index, 3>, 2> predicted_faces(const std::vector<Replay::FanFace>& fan, Run run, Index s,
                                                    Index r, const std::vector<char>& moved) {
  // last moved face: the run's faces are the moved ones; find the one whose successor is not moved.
  Index last_next = kInvalidIndex;
  for (std::size_t k = 0; k < fan.size(); ++k) {
    if (!moved[k]) continue;
    bool succ_moved = false;
    for (std::size_t q = 0; q < fan.size(); ++q) {
      if (q != k && moved[q] && fan[q].prev == fan[k].next) succ_moved = true;
    }
    if (!succ_moved) last_next = fan[k].next;
  }
  return {{{s, r, fan[run.j].prev}, {r, s, last_next}}};
}

std::array<Index, 3> rotate_canonical(std::array<Index, 3> t) {
  while (t[0] != std::min({t[0], t[1], t[2]})) t = {t[1], t[2], t[0]};
  return t;
}

void put_u32(std::vector<std::byte>& out, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out[at + i] = static_cast<std::byte>((v >> (8 * i)) & 0xFFu);
}
void put_f64(std::vector<std::byte>& out, std::size_t at, double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, 8);
  for (int i = 0; i < 8; ++i) out[at + i] = static_cast<std::byte>((bits >> (8 * i)) & 0xFFu);
}
std::uint32_t get_u32(std::span<const std::byte> in, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(in[at + i]) << (8 * i);
  return v;
}
double get_f64(std::span<const std::byte> in, std::size_t at) {
  std::uint64_t bits = 0;
  for (int i = 0; i < 8; ++i) bits |= static_cast<std::uint64_t>(in[at + i]) << (8 * i);
  double v;
  std::memcpy(&v, &bits, 8);
  return v;
}
void append_chunk(std::vector<std::byte>& out, const std::vector<std::uint8_t>& payload, std::uint32_t splits,
                  bool with_count) {
  const std::size_t at = out.size();
  out.resize(at + (with_count ? 8 : 4));
  put_u32(out, at, static_cast<std::uint32_t>(payload.size()));
  if (with_count) put_u32(out, at + 4, splits);
  for (const auto b : payload) out.push_back(static_cast<std::byte>(b));
}

// The order a split's axes are coded in: the two tangent axes, then the axis closest to the ring's normal, whose
// prediction moves onto the ring's plane once the tangent offsets are known (a tilted surface turns a tangent
// offset into a normal-axis one). The ring normal and the plane offset are doubles: encoder and decoder agree because
// they evaluate the same expressions in the same order and src/CMakeLists.txt sets -ffp-contract=off (no fused
// multiply-adds on one side only); keep both.
struct SplitFrame {
  std::array<int, 3> axis{0, 1, 2};
  std::array<double, 3> normal{0.0, 0.0, 0.0};
  bool plane = false;

  SplitFrame(const Replay& replay, Index r, const QPos& pred) {
    normal = replay.ring_normal(r, pred);
    int k = 0;
    for (int a = 1; a < 3; ++a) {
      if (std::abs(normal[a]) > std::abs(normal[k])) k = a;
    }
    plane = std::abs(normal[k]) > 0;
    axis = {(k + 1) % 3, (k + 2) % 3, k};
  }
  // The prediction of the normal axis given the actual tangent coordinates q[axis[0]], q[axis[1]].
  std::int64_t normal_prediction(const QPos& q, const QPos& pred) const {
    const int i = axis[0], j = axis[1], k = axis[2];
    if (!plane) return pred[k];
    const double offset = (normal[i] * static_cast<double>(q[i] - pred[i]) +
                           normal[j] * static_cast<double>(q[j] - pred[j])) / normal[k];
    return pred[k] - static_cast<std::int64_t>(std::round(offset));
  }
};

void encode_split_residual(RangeEncoder& rc, Models& models, const Replay& replay, Index r, const QPos& actual,
                           const QPos& pred) {
  const auto ctx = replay.scale_contexts(r, pred);
  const SplitFrame frame(replay, r, pred);
  for (int role = 0; role < 2; ++role) {
    const int a = frame.axis[role];
    models.residual[ctx[a]][role].encode(rc, detail::zigzag(actual[a] - pred[a]));
  }
  const int k = frame.axis[2];
  models.residual[ctx[k]][2].encode(rc, detail::zigzag(actual[k] - frame.normal_prediction(actual, pred)));
}
QPos decode_split_residual(RangeDecoder& rc, Models& models, const Replay& replay, Index r, const QPos& pred) {
  const auto ctx = replay.scale_contexts(r, pred);
  const SplitFrame frame(replay, r, pred);
  QPos q = pred;
  for (int role = 0; role < 2; ++role) {
    const int a = frame.axis[role];
    q[a] = pred[a] + detail::unzigzag(models.residual[ctx[a]][role].decode(rc));
  }
  const int k = frame.axis[2];
  q[k] = frame.normal_prediction(q, pred) + detail::unzigzag(models.residual[ctx[k]][2].decode(rc));
  return q;
}
void encode_residual(RangeEncoder& rc, std::array<UIntModel, 3>& models, const QPos& actual, const QPos& pred) {
  for (int a = 0; a < 3; ++a) models[a].encode(rc, detail::zigzag(actual[a] - pred[a]));
}
QPos decode_residual(RangeDecoder& rc, std::array<UIntModel, 3>& models, const QPos& pred) {
  QPos q;
  for (int a = 0; a < 3; ++a) q[a] = pred[a] + detail::unzigzag(models[a].decode(rc));
  return q;
}

}  // namespace

std::vector<std::byte> encode_progressive_mesh(const ProgressiveMesh& pm, const PmWriteSettings& settings) {
  if (settings.position_bits < 4 || settings.position_bits > 24) throw InvalidInput("pm: position_bits not in [4, 24]");
  const auto& d = pm.data();
  const std::size_t n = pm.split_count();
  const bool moves = !d.kept_fine.empty();
  // Quantization grid over every position the levels use.
  BoundingBox box;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  const auto grow = [&](const Vec3& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  for (const auto& p : d.base_positions) grow(p);
  for (const auto& p : d.split_position) grow(p);
  for (const auto& p : d.kept_fine) grow(p);
  if (d.base_positions.empty()) lo = hi = Vec3::Zero();
  const double cells = std::exp2(settings.position_bits) - 1.0;
  double step = (hi - lo).maxCoeff() / cells;
  if (!(step > 0)) step = 1.0;
  const auto quantize = [&](const Vec3& p) {
    QPos q;
    for (int a = 0; a < 3; ++a) q[a] = static_cast<std::int64_t>(std::clamp(std::round((p[a] - lo[a]) / step), 0.0, cells));
    return q;
  };

  std::vector<std::byte> out(kHeaderBytes, std::byte{0});
  std::memcpy(out.data(), kMagic, 8);
  put_u32(out, 8, kVersion);
  put_u32(out, 12, moves ? kFlagKeptMoves : 0);
  put_u32(out, 16, static_cast<std::uint32_t>(settings.position_bits));
  put_u32(out, 20, static_cast<std::uint32_t>(pm.base_vertices()));
  put_u32(out, 24, static_cast<std::uint32_t>(pm.base_faces()));
  put_u32(out, 28, static_cast<std::uint32_t>(n));
  put_u32(out, 32, static_cast<std::uint32_t>(pm.face_count(n)));
  for (int a = 0; a < 3; ++a) put_f64(out, 36 + 8 * a, lo[a]);
  put_f64(out, 60, step);
  put_u32(out, 68, quantize_error(pm.level_error(0)));

  Models models;
  Replay replay;
  replay.vertex_faces.resize(pm.base_vertices() + n);
  replay.pos.resize(pm.base_vertices() + n);
  {
    RangeEncoder rc;
    QPos prev{0, 0, 0};
    for (std::size_t v = 0; v < pm.base_vertices(); ++v) {
      replay.pos[v] = quantize(d.base_positions[v]);
      encode_residual(rc, models.base_residual, replay.pos[v], prev);
      prev = replay.pos[v];
    }
    for (std::size_t f = 0; f < pm.base_faces(); ++f) {
      for (int slot = 0; slot < 3; ++slot) rc.uniform(d.corners[3 * f + slot], static_cast<std::uint32_t>(pm.base_vertices()));
      replay.add_face(d.corners[3 * f], d.corners[3 * f + 1], d.corners[3 * f + 2]);
    }
    append_chunk(out, rc.finish(), 0, false);
  }
  // The in-memory face ids differ from the replay's (new faces are reordered and rotated), so corners are mapped.
  std::vector<Index> face_map(pm.face_count(n), kInvalidIndex);
  for (std::size_t f = 0; f < pm.base_faces(); ++f) face_map[f] = static_cast<Index>(f);
  std::uint32_t prev_error = quantize_error(pm.level_error(0));

  std::size_t block = kFirstBlock;
  for (std::size_t i0 = 0; i0 < n; i0 += block, block = std::min(kMaxBlock, 2 * block)) {
    const std::size_t i1 = std::min(n, i0 + block);
    RangeEncoder rc;
    for (std::size_t i = i0; i < i1; ++i) {
      const auto s = d.split_vertex[i];
      const auto r = static_cast<Index>(pm.base_vertices() + i);
      models.split_vertex.encode(rc, r - 1 - s);
      const auto fan = replay.fan(s);
      std::vector<char> moved(fan.size(), 0);
      for (Index k = d.repoint_offset[i]; k < d.repoint_offset[i + 1]; ++k) {
        const Index f = face_map[d.repoint_corner[k] / 3];
        for (std::size_t q = 0; q < fan.size(); ++q) moved[q] = moved[q] || fan[q].face == f;
      }
      // The split's actual new faces, in replay vertex ids (vertex ids agree between the two).
      std::vector<std::array<Index, 3>> actual;
      for (Index f = d.face_offset[i]; f < d.face_offset[i + 1]; ++f) {
        actual.push_back({d.corners[3 * f], d.corners[3 * f + 1], d.corners[3 * f + 2]});
      }
      Run run;
      bool is_run = find_run(fan, moved, run);
      unsigned mask = 0;
      std::array<std::array<Index, 3>, 2> pred{};
      if (is_run) {
        pred = predicted_faces(fan, run, s, r, moved);
        std::vector<char> matched(actual.size(), 0);
        for (int p = 0; p < 2; ++p) {
          for (std::size_t q = 0; q < actual.size(); ++q) {
            if (!matched[q] && pred[p][2] != kInvalidIndex && rotate_canonical(actual[q]) == rotate_canonical(pred[p])) {
              matched[q] = 1;
              mask |= 1u << p;
              break;
            }
          }
        }
        is_run = mask != 0 && static_cast<std::size_t>(std::popcount(mask)) == actual.size();
      }
      rc.bit(models.explicit_flag, is_run ? 0 : 1);
      std::vector<std::array<Index, 3>> new_faces;  // in the order the decoder will create them
      if (is_run) {
        rc.uniform(static_cast<std::uint32_t>(run.j), static_cast<std::uint32_t>(fan.size()));
        models.run_length[std::min<std::size_t>(fan.size(), 12)].encode(rc, static_cast<std::uint32_t>(run.m - 1));
        rc.bit(models.new_faces[0], mask & 1u);
        if (mask & 1u) rc.bit(models.new_faces[1], (mask >> 1) & 1u);
        for (int p = 0; p < 2; ++p) {
          if (mask & (1u << p)) new_faces.push_back(pred[p]);
        }
      } else {
        rc.uniform(static_cast<std::uint32_t>(fan.size()), 1u << 16);
        for (std::size_t q = 0; q < fan.size(); ++q) rc.bit(models.mask_bit, moved[q] ? 1 : 0);
        rc.bit(models.face_pair, actual.size() == 2 ? 1 : 0);
        for (auto t : actual) {
          // stored as (s, r, v) or (r, s, v): rotate so that s and r lead
          t = rotate_canonical(t);
          while (!((t[0] == s && t[1] == r) || (t[0] == r && t[1] == s))) t = {t[1], t[2], t[0]};
          rc.bit(models.orientation, t[0] == s ? 0 : 1);
          rc.uniform(t[2], r);
          new_faces.push_back(t);
        }
      }
      // Apply: re-point, add the faces, then the position.
      for (std::size_t q = 0; q < fan.size(); ++q) {
        if (moved[q]) replay.repoint(fan[q].face, s, r);
      }
      // map the in-memory new faces to the replay's ids
      const auto first = static_cast<Index>(replay.corners.size() / 3);
      for (const auto& t : new_faces) replay.add_face(t[0], t[1], t[2]);
      for (Index f = d.face_offset[i]; f < d.face_offset[i + 1]; ++f) {
        const auto t = rotate_canonical({d.corners[3 * f], d.corners[3 * f + 1], d.corners[3 * f + 2]});
        for (std::size_t q = 0; q < new_faces.size(); ++q) {
          if (rotate_canonical(new_faces[q]) == t) face_map[f] = first + static_cast<Index>(q);
        }
      }
      const QPos predicted = replay.predict(r, s);
      replay.pos[r] = quantize(d.split_position[i]);
      encode_split_residual(rc, models, replay, r, replay.pos[r], predicted);
      if (moves) {
        const QPos fine = quantize(d.kept_fine[i]);
        encode_residual(rc, models.kept_residual, fine, replay.pos[s]);
        replay.pos[s] = fine;
      }
      const std::uint32_t e = quantize_error(pm.level_error(i + 1));
      models.error_step.encode(rc, prev_error - e);
      prev_error = e;
    }
    append_chunk(out, rc.finish(), static_cast<std::uint32_t>(i1 - i0), true);
  }
  return out;
}

void write_progressive_mesh(const ProgressiveMesh& pm, const std::filesystem::path& path,
                            const PmWriteSettings& settings) {
  const auto bytes = encode_progressive_mesh(pm, settings);
  write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

ProgressiveMesh decode_progressive_mesh(std::span<const std::byte> in, const std::string& path, PmFileInfo* info,
                                        std::size_t max_splits) {
  const auto fail = [&](std::size_t offset, const std::string& reason) -> IoError {
    return IoError(path, FileLocation{.line = std::nullopt, .byte_offset = offset}, reason);
  };
  if (in.size() < kHeaderBytes) throw fail(in.size(), "truncated header (a .pm file starts with 80 bytes)");
  if (std::memcmp(in.data(), kMagic, 8) != 0) throw fail(0, "not a meshlod .pm file (bad magic)");
  if (const std::uint32_t version = get_u32(in, 8); version != kVersion) {
    throw fail(8, "unsupported .pm version " + std::to_string(version) + " (this meshlod reads version " +
                      std::to_string(kVersion) + "; version 1 predicted and coded split positions differently: " +
                      "rebuild the file with meshlod pm build)");
  }
  const std::uint32_t flags = get_u32(in, 12);
  if ((flags & ~kFlagKeptMoves) != 0) throw fail(12, "unknown flags");
  const bool moves = (flags & kFlagKeptMoves) != 0;
  const int bits = static_cast<int>(get_u32(in, 16));
  if (bits < 4 || bits > 24) throw fail(16, "position bits not in [4, 24]");
  const std::size_t base_v = get_u32(in, 20), base_f = get_u32(in, 24), n = get_u32(in, 28), full_f = get_u32(in, 32);
  if (base_v == 0 && (base_f > 0 || n > 0)) throw fail(20, "faces or splits without base vertices");
  if (base_v > in.size() * 8 || base_f > in.size() * 8) throw fail(20, "base mesh larger than the file can hold");
  if (full_f < base_f || full_f > base_f + 2 * n) throw fail(32, "face count inconsistent with the split count");
  Vec3 lo;
  for (int a = 0; a < 3; ++a) lo[a] = get_f64(in, 36 + 8 * a);
  const double step = get_f64(in, 60);
  if (!std::isfinite(lo.sum()) || !(step > 0) || !std::isfinite(step)) throw fail(36, "bad quantization grid");
  const auto dequantize = [&](const QPos& q) {
    return Vec3(lo[0] + step * static_cast<double>(q[0]), lo[1] + step * static_cast<double>(q[1]),
                lo[2] + step * static_cast<double>(q[2]));
  };
  const std::int64_t qmax = (std::int64_t{1} << bits) - 1;
  const auto in_grid = [&](const QPos& q) {
    return q[0] >= 0 && q[1] >= 0 && q[2] >= 0 && q[0] <= qmax && q[1] <= qmax && q[2] <= qmax;
  };
  std::uint32_t level_q = get_u32(in, 68);
  if (level_q > 4095) throw fail(68, "bad error level");

  ProgressiveMesh::Data d;
  d.base_vertices = base_v;
  d.level_error.push_back(dequantize_error(level_q));
  d.face_offset.push_back(static_cast<Index>(base_f));
  d.repoint_offset.push_back(0);
  Models models;
  Replay replay;
  replay.vertex_faces.resize(base_v);
  replay.pos.resize(base_v);
  std::size_t at = kHeaderBytes;
  if (in.size() < at + 4) throw fail(at, "truncated before the base mesh");
  {
    const std::size_t size = get_u32(in, at);
    if (in.size() - at - 4 < size) throw fail(at, "truncated base mesh");
    RangeDecoder rc(reinterpret_cast<const std::uint8_t*>(in.data() + at + 4), size);
    QPos prev{0, 0, 0};
    for (std::size_t v = 0; v < base_v; ++v) {
      replay.pos[v] = decode_residual(rc, models.base_residual, prev);
      if (!in_grid(replay.pos[v])) throw fail(at, "base position outside the grid");
      d.base_positions.push_back(dequantize(replay.pos[v]));
      prev = replay.pos[v];
    }
    for (std::size_t f = 0; f < base_f; ++f) {
      std::array<Index, 3> t;
      for (auto& c : t) c = rc.uniform(static_cast<std::uint32_t>(base_v));
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) throw fail(at, "degenerate base face");
      replay.add_face(t[0], t[1], t[2]);
    }
    if (rc.failed()) throw fail(at, "corrupt base mesh");
    d.corners = replay.corners;
    at += 4 + size;
  }
  if (info) {
    *info = {};
    info->bytes = in.size();
    info->header_splits = n;
    info->full_vertices = base_v + n;
    info->full_faces = full_f;
    info->base_bytes = at;
    info->position_bits = bits;
    info->quantization_step = step;
  }
  std::size_t decoded = 0;
  while (decoded < n && decoded < max_splits) {
    if (in.size() < at + 8) break;  // truncated: stop at the last complete block
    const std::size_t size = get_u32(in, at), count = get_u32(in, at + 4);
    if (count == 0 || count > n - decoded) throw fail(at + 4, "block split count inconsistent with the header");
    if (in.size() - at - 8 < size) break;
    RangeDecoder rc(reinterpret_cast<const std::uint8_t*>(in.data() + at + 8), size);
    const std::size_t block_at = at;
    const auto bad = [&](const char* why) { return fail(block_at, std::string("vertex split block: ") + why); };
    for (std::size_t b = 0; b < count; ++b) {
      const auto r = static_cast<Index>(base_v + decoded);
      const std::uint32_t back = models.split_vertex.decode(rc);
      if (back >= r) throw bad("split vertex out of range");
      const Index s = r - 1 - back;
      replay.vertex_faces.emplace_back();
      replay.pos.emplace_back();
      const auto fan = replay.fan(s);
      std::vector<char> moved(fan.size(), 0);
      std::vector<std::array<Index, 3>> new_faces;
      if (rc.bit(models.explicit_flag) == 0) {
        if (fan.empty()) throw bad("split of an isolated vertex");
        Run run;
        run.j = rc.uniform(static_cast<std::uint32_t>(fan.size()));
        run.m = std::size_t{models.run_length[std::min<std::size_t>(fan.size(), 12)].decode(rc)} + 1;
        if (run.m >= fan.size() + 1) throw bad("run longer than the fan");
        // mark the run by following successors from j
        std::size_t k = run.j;
        for (std::size_t t = 0; t < run.m; ++t) {
          if (moved[k]) throw bad("run wraps onto itself");
          moved[k] = 1;
          if (t + 1 == run.m) break;
          std::size_t nxt = fan.size();
          if (k + 1 < fan.size() && fan[k + 1].prev == fan[k].next) nxt = k + 1;
          else {
            for (std::size_t q = k + 1; q-- > 0;) {
              if (q > 0 && fan[q].prev == fan[q - 1].next) continue;
              if (fan[q].prev == fan[k].next) nxt = q;
              break;
            }
          }
          if (nxt == fan.size()) throw bad("run leaves its fan");
          k = nxt;
        }
        const auto pred = predicted_faces(fan, run, s, r, moved);
        unsigned mask = rc.bit(models.new_faces[0]);
        if (mask & 1u) mask |= rc.bit(models.new_faces[1]) << 1;
        else mask = 2;
        for (int p = 0; p < 2; ++p) {
          if (mask & (1u << p)) {
            if (pred[p][2] == kInvalidIndex) throw bad("predicted face does not exist");
            new_faces.push_back(pred[p]);
          }
        }
      } else {
        const std::size_t dsize = rc.uniform(1u << 16);
        if (dsize != fan.size()) throw bad("fan size mismatch");
        for (std::size_t q = 0; q < fan.size(); ++q) moved[q] = static_cast<char>(rc.bit(models.mask_bit));
        const int faces = rc.bit(models.face_pair) ? 2 : 1;
        for (int q = 0; q < faces; ++q) {
          const bool s_first = rc.bit(models.orientation) == 0;
          const Index v = rc.uniform(r);
          new_faces.push_back(s_first ? std::array<Index, 3>{s, r, v} : std::array<Index, 3>{r, s, v});
        }
      }
      for (const auto& t : new_faces) {
        if (t[2] == s || t[2] >= r) throw bad("new face corner out of range");
      }
      for (std::size_t q = 0; q < fan.size(); ++q) {
        if (moved[q]) {
          const Index f = fan[q].face;
          for (int slot = 0; slot < 3; ++slot) {
            if (replay.corners[3 * f + slot] == s) d.repoint_corner.push_back(3 * f + static_cast<Index>(slot));
          }
          replay.repoint(f, s, r);
        }
      }
      for (const auto& t : new_faces) {
        replay.add_face(t[0], t[1], t[2]);
        d.corners.insert(d.corners.end(), t.begin(), t.end());
      }
      const QPos predicted = replay.predict(r, s);
      replay.pos[r] = decode_split_residual(rc, models, replay, r, predicted);
      if (!in_grid(replay.pos[r])) throw bad("position outside the grid");
      d.split_vertex.push_back(s);
      d.split_position.push_back(dequantize(replay.pos[r]));
      if (moves) {
        d.kept_coarse.push_back(dequantize(replay.pos[s]));
        replay.pos[s] = decode_residual(rc, models.kept_residual, replay.pos[s]);
        if (!in_grid(replay.pos[s])) throw bad("position outside the grid");
        d.kept_fine.push_back(dequantize(replay.pos[s]));
      }
      const std::uint32_t step_q = models.error_step.decode(rc);
      if (step_q > level_q) throw bad("error level below zero");
      level_q -= step_q;
      d.level_error.push_back(dequantize_error(level_q));
      d.face_offset.push_back(static_cast<Index>(replay.corners.size() / 3));
      d.repoint_offset.push_back(static_cast<Index>(d.repoint_corner.size()));
      if (rc.failed()) throw bad("corrupt data");
      ++decoded;
    }
    at += 8 + size;
  }
  if (decoded == n && replay.corners.size() / 3 != full_f) throw fail(32, "face count differs from the header");
  if (info) {
    info->decoded_splits = decoded;
    info->truncated = decoded < n;
  }
  try {
    return ProgressiveMesh::from_data(std::move(d));
  } catch (const InvalidInput& e) {
    throw fail(kHeaderBytes, e.what());
  }
}

ProgressiveMesh read_progressive_mesh(const std::filesystem::path& path, PmFileInfo* info, std::size_t max_splits) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw IoError(path.string(), {}, "cannot open");
  const std::vector<char> raw((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  return decode_progressive_mesh(std::as_bytes(std::span(raw)), path.string(), info, max_splits);
}

}  // namespace meshlod
