// The OBJ reader's parallel path: counting lines by statement, cutting the text into pieces of whole lines, and
// parsing the pieces side by side must give exactly what one serial pass gives, errors and warnings included.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "io/detail/obj_chunks.hpp"
#include "io_test_util.hpp"

namespace meshlod::test {
namespace {

using io_detail::ObjLineCounts;

ObjLineCounts count_one_line_at_a_time(const std::string& text) {
  ObjLineCounts c;
  for (std::size_t start = 0; start <= text.size();) {
    if (text.size() - start >= 2) {
      const char a = text[start], b = text[start + 1];
      if (a == 'v' && b == ' ') ++c.v;
      if (a == 'v' && b == 't') ++c.vt;
      if (a == 'v' && b == 'n') ++c.vn;
      if (a == 'f' && b == ' ') ++c.f;
    }
    const std::size_t newline = text.find('\n', start);
    if (newline == std::string::npos) break;
    ++c.newlines;
    start = newline + 1;
  }
  return c;
}

std::string random_text(std::mt19937& rng, std::size_t size) {
  static constexpr char kAlphabet[] = "vftn \n\n\\\rx1";
  std::uniform_int_distribution<std::size_t> pick(0, sizeof(kAlphabet) - 2);
  std::string text(size, ' ');
  for (char& c : text) c = kAlphabet[pick(rng)];
  return text;
}

TEST(ObjLines, VectorCountsEqualALineByLineCount) {
  std::mt19937 rng(7);
  // Lengths around the 16-byte blocks; a run of 6,000 "\nv " lines puts several newlines in every block.
  std::vector<std::string> texts;
  for (std::size_t size : {0, 1, 2, 3, 17, 18, 19, 33, 100, 4096, 4097, 4113, 70000}) {
    texts.push_back(random_text(rng, size));
  }
  std::string lines;
  for (int i = 0; i < 6000; ++i) lines += "\nv ";
  texts.push_back(lines);
  // Every statement in long runs, and newlines only.
  std::string statements;
  for (int i = 0; i < 3000; ++i) statements += "\nf \nvt\nvn\nv \n\n";
  texts.push_back(statements);
  texts.emplace_back(9000, '\n');
  for (const std::string& text : texts) {
    const ObjLineCounts want = count_one_line_at_a_time(text);
    const ObjLineCounts got = io_detail::count_obj_lines(text);
    EXPECT_EQ(got.newlines, want.newlines) << text.size();
    EXPECT_EQ(got.v, want.v) << text.size();
    EXPECT_EQ(got.vt, want.vt) << text.size();
    EXPECT_EQ(got.vn, want.vn) << text.size();
    EXPECT_EQ(got.f, want.f) << text.size();
  }
}

TEST(ObjLines, PiecesAreWholeLinesNotAfterAContinuation) {
  std::mt19937 rng(11);
  for (int round = 0; round < 200; ++round) {
    const std::string text = random_text(rng, 1 + rng() % 300);
    const std::size_t parts = 1 + rng() % 9;
    const auto pieces = io_detail::split_obj_lines(text, parts);
    ASSERT_LE(pieces.size(), parts);
    std::string joined;
    for (std::size_t k = 0; k < pieces.size(); ++k) {
      ASSERT_FALSE(pieces[k].empty());
      if (k > 0) {
        const std::size_t at = joined.size();
        ASSERT_EQ(text[at - 1], '\n');
        EXPECT_FALSE(at >= 2 && text[at - 2] == '\\');
        EXPECT_FALSE(at >= 3 && text[at - 2] == '\r' && text[at - 3] == '\\');
      }
      joined.append(pieces[k].data(), pieces[k].size());
    }
    EXPECT_EQ(joined, text);
  }
}

/// An OBJ file with every statement the reader keeps, in random order: vertices with and without colours,
/// texture coordinates and normals appearing part-way, triangles, polygons and short faces in every corner form,
/// forward references, materials, mtllib, comments, continuations, blank lines and CRLF; and lines the statement
/// count gets wrong (a blank before "v", statements the reader ignores), so pieces leave gaps or overflow their
/// parts of the arrays.
std::string random_obj(std::mt19937& rng, int lines, bool relative_indices) {
  std::string text;
  int v = 0, vt = 0, vn = 0;
  const auto uniform = [&](int n) { return static_cast<int>(rng() % static_cast<unsigned>(n)); };
  const auto index = [&](int count) {
    const int i = 1 + uniform(count + 2);  // up to two past the count: forward references resolved later
    return relative_indices && uniform(4) == 0 && count > 0 ? std::to_string(-(1 + uniform(count))) : std::to_string(i);
  };
  for (int line = 0; line < lines; ++line) {
    const int kind = uniform(22);
    if (kind < 7) {
      text += "v " + std::to_string(uniform(100)) + ' ' + std::to_string(uniform(100) * 0.5) + ' ' +
              std::to_string(-uniform(100));
      if (uniform(10) == 0) text += " 0.5 0.25 1";
      ++v;
    } else if (kind == 7) {
      text += "vt " + std::to_string(uniform(10) * 0.1) + ' ' + std::to_string(uniform(10) * 0.1);
      ++vt;
    } else if (kind == 8) {
      text += "vn 0 " + std::to_string(uniform(3)) + " 1";
      ++vn;
    } else if (kind < 16) {
      text += "f";
      const int corners = uniform(12) == 0 ? 2 : (uniform(5) == 0 ? 4 : 3);
      const int form = uniform(4);
      for (int c = 0; c < corners; ++c) {
        text += ' ' + index(v);
        if (form == 1 && vt > 0) text += '/' + index(vt);
        if (form == 2 && vn > 0) text += "//" + index(vn);
        if (form == 3 && vt > 0 && vn > 0) text += '/' + index(vt) + '/' + index(vn);
      }
    } else if (kind == 16) {
      text += "usemtl m" + std::to_string(uniform(4));
    } else if (kind == 17) {
      text += uniform(2) == 0 ? "mtllib a.mtl" : "# comment \\";
    } else if (kind == 18) {
      text += "v 1 \\\n 2 3";
      ++v;
    } else if (kind == 19) {
      text += "  v 1 2 3";  // read, not counted
      ++v;
    } else if (kind == 20) {
      text += uniform(2) == 0 ? "vtx 1" : "vnx 1";  // counted, not read
    }
    text += uniform(8) == 0 ? "\r\n" : "\n";
  }
  // Every forward reference lands.
  for (int k = 0; k < 2; ++k) text += "v 0 0 0\nvt 0 0\nvn 0 0 1\n";
  return text;
}

struct Parsed {
  IndexedMesh mesh;
  std::vector<std::string> warnings;
  std::string error;
  bool serial = false;  ///< the pieces were given up for one serial pass
};

Parsed parse_in_parts(const std::string& text, std::size_t parts, bool keep_polygons) {
  Parsed out;
  out.serial = parts <= 1;
  ReadOptions options;
  options.keep_polygons = keep_polygons;
  options.warn = [&](const std::string& w) { out.warnings.push_back(w); };
  try {
    out.mesh = io_detail::read_obj_in_parts(bytes_of(text), "mem.obj", options, parts, &out.serial);
  } catch (const IoError& e) {
    out.error = e.what();
  }
  return out;
}

void expect_same(const Parsed& a, const Parsed& b) {
  EXPECT_EQ(a.error, b.error);
  EXPECT_EQ(a.warnings, b.warnings);
  EXPECT_EQ(a.mesh.positions, b.mesh.positions);
  EXPECT_EQ(a.mesh.indices, b.mesh.indices);
  EXPECT_EQ(a.mesh.face_offsets, b.mesh.face_offsets);
  EXPECT_EQ(a.mesh.colors, b.mesh.colors);
  EXPECT_EQ(a.mesh.corner_uvs.values, b.mesh.corner_uvs.values);
  EXPECT_EQ(a.mesh.corner_uvs.indices, b.mesh.corner_uvs.indices);
  EXPECT_EQ(a.mesh.corner_normals.values, b.mesh.corner_normals.values);
  EXPECT_EQ(a.mesh.corner_normals.indices, b.mesh.corner_normals.indices);
  EXPECT_EQ(a.mesh.face_materials, b.mesh.face_materials);
  EXPECT_EQ(a.mesh.material_names, b.mesh.material_names);
}

TEST(ObjPieces, ParallelPiecesEqualOneSerialPass) {
  std::mt19937 rng(3);
  int with_materials = 0, with_polygons = 0, with_colors = 0;
  for (int round = 0; round < 60; ++round) {
    const std::string text = random_obj(rng, 20 + static_cast<int>(rng() % 300), false);
    const bool keep = round % 2 == 0;
    const Parsed serial = parse_in_parts(text, 1, keep);
    ASSERT_TRUE(serial.error.empty()) << serial.error;
    with_materials += !serial.mesh.material_names.empty();
    with_polygons += !serial.mesh.face_offsets.empty();
    with_colors += !serial.mesh.colors.empty();
    for (std::size_t parts : {2, 3, 5, 8}) {
      SCOPED_TRACE(::testing::Message() << "round " << round << ", " << parts << " parts");
      const Parsed pieces = parse_in_parts(text, parts, keep);
      EXPECT_FALSE(pieces.serial);  // the join itself made the result, not the fallback
      expect_same(pieces, serial);
    }
  }
  // The generator exercised what the join has to carry across pieces.
  EXPECT_GT(with_materials, 10);
  EXPECT_GT(with_polygons, 10);
  EXPECT_GT(with_colors, 10);
}

TEST(ObjPieces, ExactlyCountedTrianglesEqualOneSerialPass) {
  std::mt19937 rng(13);
  std::string text = "vt 0 0\nvn 0 0 1\n";
  for (int i = 0; i < 3000; ++i) {
    text += "v " + std::to_string(i) + " " + std::to_string(rng() % 1000) + " 0.5\n";
    if (i >= 2) text += "f " + std::to_string(i - 1) + "/1/1 " + std::to_string(i) + "/1/1 " + std::to_string(i + 1) + "/1/1\n";
  }
  const Parsed serial = parse_in_parts(text, 1, false);
  ASSERT_TRUE(serial.error.empty()) << serial.error;
  for (std::size_t parts : {2, 3, 8}) {
    const Parsed pieces = parse_in_parts(text, parts, false);
    EXPECT_FALSE(pieces.serial);
    expect_same(pieces, serial);
  }
}

TEST(ObjPieces, RelativeIndicesInALaterPieceFallBackToOneSerialPass) {
  std::mt19937 rng(5);
  int fell_back = 0;
  for (int round = 0; round < 20; ++round) {
    const std::string text = random_obj(rng, 200, true);
    const Parsed serial = parse_in_parts(text, 1, false);
    ASSERT_TRUE(serial.error.empty()) << serial.error;
    const Parsed pieces = parse_in_parts(text, 4, false);
    fell_back += pieces.serial;
    expect_same(pieces, serial);
  }
  EXPECT_GT(fell_back, 10);  // relative indices in later pieces are what the rounds test
}

TEST(ObjPieces, ErrorsNameTheFirstBadLineWhicheverPieceFails) {
  std::string text;
  for (int i = 0; i < 400; ++i) text += "v 0 0 0\nf 1 2 3\n";
  std::string late = text, early = text;
  late.replace(late.rfind("v 0 0 0"), 7, "v 0 x 0");  // the last piece only
  early.replace(early.find("v 0 0 0", 100), 7, "v 0 y 0");  // 16 bytes per two lines: line 15
  early.replace(early.rfind("v 0 0 0"), 7, "v 0 x 0");  // an error in the first and the last piece
  for (const std::string* bad : {&late, &early}) {
    const Parsed serial = parse_in_parts(*bad, 1, false);
    ASSERT_FALSE(serial.error.empty());
    for (std::size_t parts : {2, 4, 7}) expect_same(parse_in_parts(*bad, parts, false), serial);
  }
  const std::string first_error = parse_in_parts(early, 4, false).error;
  EXPECT_NE(first_error.find("mem.obj:15:"), std::string::npos) << first_error;
  EXPECT_NE(first_error.find("'y'"), std::string::npos) << first_error;
  // A forward reference past the end of the file is reported for the whole file.
  const std::string dangling = text + "f 1 2 9999\n";
  const Parsed serial = parse_in_parts(dangling, 1, false);
  EXPECT_NE(serial.error.find("vertex index 9999 is out of range"), std::string::npos);
  expect_same(parse_in_parts(dangling, 3, false), serial);
}

TEST(ObjPieces, ElementLimitIsTheFilesNotEachPieces) {
  std::string text;
  for (int i = 0; i < 100; ++i) text += "v 0 0 0\n";
  text += "f 1 2 3\n";
  ReadOptions options;
  options.max_elements = 60;  // each of 4 pieces holds fewer than 60 vertices, the file 100
  EXPECT_THROW((void)io_detail::read_obj_in_parts(bytes_of(text), "mem.obj", options, 4), IoError);
  // Lines the statement count misses (a blank before "v"): only the joined pieces see the file's total.
  std::string uncounted;
  for (int i = 0; i < 100; ++i) uncounted += "  v 0 0 0\n";
  const auto error_of = [&](std::size_t parts) {
    try {
      (void)io_detail::read_obj_in_parts(bytes_of(uncounted), "mem.obj", options, parts);
    } catch (const IoError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of(1).find("max_elements"), std::string::npos) << error_of(1);
  EXPECT_EQ(error_of(4), error_of(1));
}

}  // namespace
}  // namespace meshlod::test
