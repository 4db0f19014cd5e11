// The OBJ reader reads lines of the common forms ("v x y z", "vt u v", "vn x y z", "f a b c" with a/b/c corners) on
// a fast path and every other line with the general parser. A line followed by a comment never takes the fast path,
// so a file and the same file with " #" after every statement line must read alike: equal meshes and warnings, or
// errors on the same line. (No line ends in a continuation backslash here: the comment would cancel it.)
#include <gtest/gtest.h>

#include <charconv>
#include <random>
#include <string>
#include <vector>

#include "io/detail/obj_chunks.hpp"
#include "io_test_util.hpp"

namespace meshlod::test {
namespace {

struct Result {
  IndexedMesh mesh;
  std::vector<std::string> warnings;
  std::string error;
};

Result read_serially(const std::string& text) {
  Result out;
  ReadOptions options;
  options.keep_polygons = true;
  options.warn = [&](const std::string& w) { out.warnings.push_back(w); };
  try {
    out.mesh = io_detail::read_obj_in_parts(bytes_of(text), "mem.obj", options, 1);
  } catch (const IoError& e) {
    out.error = e.what();
  }
  return out;
}

/// "mem.obj:LINE:" of an error message (its place; the wording may name the comment that follows).
std::string place_of(const std::string& error) {
  const std::size_t second = error.find(':', error.find(':') + 1);
  return error.substr(0, second);
}

/// Numbers and indices in the forms files hold and in many they should not.
std::string random_number(std::mt19937& rng, bool odd_forms) {
  static const std::vector<std::string> odd = {
      "+1",   "-0",  ".5",    "5.",      "inf",  "nan",  "1e400",  "1e-400", "0x10", "1.2.3", "12345678901234567890",
      "1e5",  "-2E-3", "1,5", "--1",     "1e",   "1e+",  "0.1e1",  "",       "#",     "1#",
      "4.9e-324", "9007199254740993", "0.30000000000000004", "123456789.123456789"};
  const unsigned pick = rng() % 10;
  if (pick == 0 && odd_forms) return odd[rng() % odd.size()];
  char buffer[32];
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, unit(rng) * (pick < 5 ? 1.0 : 1000.0),
                                 std::chars_format::general, 1 + static_cast<int>(rng() % 17)).ptr;
  return std::string(buffer, end);
}

std::string random_index(std::mt19937& rng, int count, bool odd_forms) {
  static const std::vector<std::string> odd = {"0",  "-1", "+2", "01", "99999999", "123456789", "1234567890123",
                                               "1a", "",   "-0", "2x"};
  if (odd_forms && rng() % 12 == 0) return odd[rng() % odd.size()];
  return std::to_string(1 + rng() % static_cast<unsigned>(count + 2));
}

std::string random_corner(std::mt19937& rng, int v, int vt, int vn, bool odd_forms) {
  std::string c = random_index(rng, v, odd_forms);
  switch (rng() % 8) {
    case 0: c += '/' + random_index(rng, vt, odd_forms); break;
    case 1: c += "//" + random_index(rng, vn, odd_forms); break;
    case 2: c += '/' + random_index(rng, vt, odd_forms) + '/' + random_index(rng, vn, odd_forms); break;
    case 3:
      if (odd_forms) c += rng() % 2 == 0 ? "/" : "//";
      break;
    case 4:
      if (odd_forms) c += '/' + random_index(rng, vt, odd_forms) + '/';
      break;
    default: break;
  }
  return c;
}

std::string random_blank(std::mt19937& rng) {
  static const std::vector<std::string> blanks = {" ", " ", " ", " ", "  ", "\t", " \r", "\v"};
  return blanks[rng() % blanks.size()];
}

/// Statement lines without their line end; with `odd_forms`, some tokens are malformed or unusual.
std::vector<std::string> random_lines(std::mt19937& rng, int lines, bool odd_forms) {
  std::vector<std::string> out;
  int v = 0, vt = 0, vn = 0;
  for (int i = 0; i < lines; ++i) {
    const unsigned kind = rng() % 10;
    std::string line;
    if (kind < 4) {
      line = "v";
      const unsigned n = rng() % 12 == 0 ? (odd_forms ? 2 + rng() % 6 : 6) : 3;  // colours, too few, too many
      for (unsigned k = 0; k < n; ++k) line += random_blank(rng) + random_number(rng, odd_forms);
      ++v;
    } else if (kind == 4) {
      line = "vt";
      const unsigned n = (odd_forms ? 1 : 2) + rng() % 2;
      for (unsigned k = 0; k < n; ++k) line += random_blank(rng) + random_number(rng, odd_forms);
      ++vt;
    } else if (kind == 5) {
      line = "vn";
      for (int k = 0; k < 3; ++k) line += random_blank(rng) + random_number(rng, odd_forms);
      ++vn;
    } else {
      line = "f";
      const unsigned n = rng() % 10 == 0 ? 2 + rng() % 4 : 3;
      for (unsigned k = 0; k < n; ++k) line += random_blank(rng) + random_corner(rng, v, vt, vn, odd_forms);
    }
    if (rng() % 10 == 0) line += random_blank(rng);
    out.push_back(line);
  }
  return out;
}

std::string join(const std::vector<std::string>& lines, std::mt19937& rng, bool commented) {
  std::string text;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    text += lines[i];
    if (commented) text += " #";
    const bool last = i + 1 == lines.size();
    if (!last || rng() % 2 == 0) text += rng() % 6 == 0 ? "\r\n" : "\n";
  }
  return text;
}

TEST(ObjFastPaths, ReadAsTheGeneralParserReads) {
  std::mt19937 rng(2026);
  int read = 0, failed = 0;
  for (int round = 0; round < 3000; ++round) {
    const auto lines = random_lines(rng, 1 + static_cast<int>(rng() % (round % 10 == 0 ? 200 : 8)), round % 2 == 0);
    const unsigned seed = static_cast<unsigned>(rng());
    std::mt19937 ends_a(seed), ends_b(seed);  // the same line ends in both texts
    const std::string text = join(lines, ends_a, false), commented = join(lines, ends_b, true);
    const Result fast = read_serially(text), general = read_serially(commented);
    SCOPED_TRACE(text);
    if (general.error.empty()) {
      ++read;
      ASSERT_EQ(fast.error, "");
      EXPECT_EQ(fast.warnings, general.warnings);
      EXPECT_EQ(fast.mesh.positions, general.mesh.positions);
      EXPECT_EQ(fast.mesh.colors, general.mesh.colors);
      EXPECT_EQ(fast.mesh.indices, general.mesh.indices);
      EXPECT_EQ(fast.mesh.face_offsets, general.mesh.face_offsets);
      EXPECT_EQ(fast.mesh.corner_uvs.values, general.mesh.corner_uvs.values);
      EXPECT_EQ(fast.mesh.corner_uvs.indices, general.mesh.corner_uvs.indices);
      EXPECT_EQ(fast.mesh.corner_normals.values, general.mesh.corner_normals.values);
      EXPECT_EQ(fast.mesh.corner_normals.indices, general.mesh.corner_normals.indices);
    } else {
      ++failed;
      ASSERT_NE(fast.error, "");
      EXPECT_EQ(place_of(fast.error), place_of(general.error)) << fast.error << "\n" << general.error;
    }
  }
  // Both outcomes were exercised many times.
  EXPECT_GT(read, 400);
  EXPECT_GT(failed, 500);
}

/// The plain forms a writer emits, read by the fast path, give the values written.
TEST(ObjFastPaths, PlainLinesGiveTheirValues) {
  const Result r = read_serially(
      "v -0.525731112 0.850650808 0\nv 1e-3 2.5E2 -7\nv 3 4 5\nvt 0.25 0.75\nvt 0.5 0.5 0\nvn 0 0 1\n"
      "f 1 2 3\nf 1/1 2/2 3/1\nf 3//1 2//1 1//1\nf 1/2/1 2/1/1 3/2/1\n");
  ASSERT_EQ(r.error, "");
  ASSERT_EQ(r.mesh.positions.size(), 3u);
  EXPECT_EQ(r.mesh.positions[0], Vec3(-0.525731112, 0.850650808, 0));
  EXPECT_EQ(r.mesh.positions[1], Vec3(1e-3, 2.5e2, -7));
  EXPECT_EQ(r.mesh.indices, (std::vector<Index>{0, 1, 2, 0, 1, 2, 2, 1, 0, 0, 1, 2}));
  EXPECT_EQ(r.mesh.corner_uvs.values.size(), 3u);  // two read, one for the corners without
  EXPECT_EQ(r.mesh.corner_uvs.values[1], Vec2(0.5, 0.5));
}

}  // namespace
}  // namespace meshlod::test
