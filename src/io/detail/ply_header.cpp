#include "io/detail/ply_header.hpp"

#include <fmt/format.h>

#include <optional>
#include <string_view>

#include "io/detail/text_cursor.hpp"

namespace meshlod::io_detail {
namespace {

std::optional<PlyType> parse_type(std::string_view s) {
  if (s == "char" || s == "int8") return PlyType::int8;
  if (s == "uchar" || s == "uint8") return PlyType::uint8;
  if (s == "short" || s == "int16") return PlyType::int16;
  if (s == "ushort" || s == "uint16") return PlyType::uint16;
  if (s == "int" || s == "int32") return PlyType::int32;
  if (s == "uint" || s == "uint32") return PlyType::uint32;
  if (s == "float" || s == "float32") return PlyType::float32;
  if (s == "double" || s == "float64") return PlyType::float64;
  return std::nullopt;
}

}  // namespace

PlyHeader parse_ply_header(std::span<const std::byte> data, const std::string& name, const ReadOptions& options) {
  PlyHeader header;
  TextCursor in(data, name);
  if (in.word() != "ply") in.fail("not a PLY file: the first line must be 'ply'");
  if (!in.at_eol()) in.fail("unexpected text after 'ply'");
  in.next_line();
  bool has_format = false;
  while (true) {
    if (in.at_end()) in.fail("the header ends without 'end_header'");
    const std::string_view key = in.word();
    if (key.empty()) {
      // blank line: tolerated
    } else if (key == "comment" || key == "obj_info") {
      // free text
    } else if (key == "format") {
      const std::string_view kind = in.word();
      if (kind == "ascii") {
        header.encoding = PlyEncoding::ascii;
      } else if (kind == "binary_little_endian") {
        header.encoding = PlyEncoding::little;
      } else if (kind == "binary_big_endian") {
        header.encoding = PlyEncoding::big;
      } else {
        in.fail(fmt::format("unknown PLY format '{}'", kind));
      }
      const std::string_view version = in.word();
      if (version != "1.0" && version != "1") in.fail(fmt::format("unsupported PLY version '{}'", version));
      has_format = true;
    } else if (key == "element") {
      PlyElement e;
      e.name = std::string(in.word());
      if (e.name.empty()) in.fail("element without a name");
      e.count = in.number<std::uint64_t>("an element count");
      e.line = in.line();
      header.elements.push_back(std::move(e));
    } else if (key == "property") {
      if (header.elements.empty()) in.fail("property before any element");
      PlyProperty p;
      std::string_view type_name = in.word();
      if (type_name == "list") {
        p.is_list = true;
        const std::string_view count_name = in.word();
        const auto count_type = parse_type(count_name);
        if (!count_type) in.fail(fmt::format("unknown PLY type '{}'", count_name));
        if (is_float(*count_type)) in.fail(fmt::format("list count type '{}' is not an integer type", count_name));
        p.count_type = *count_type;
        type_name = in.word();
      }
      const auto type = parse_type(type_name);
      if (!type) in.fail(fmt::format("unknown PLY type '{}'", type_name));
      p.type = *type;
      p.name = std::string(in.word());
      if (p.name.empty()) in.fail("property without a name");
      header.elements.back().properties.push_back(std::move(p));
    } else if (key == "end_header") {
      if (!in.at_eol()) in.fail("unexpected text after 'end_header'");
      if (!has_format) in.fail("the header has no 'format' line");
      header.end_header_line = in.line();
      in.next_line();
      header.body_offset = in.offset();
      return header;
    } else {
      // Some exporters write free text without "comment" (Blender 2.4: "Created by Blender3D ...").
      warn(options, name, fmt::format("line {}: unknown header line '{}' ignored", in.line(), key));
    }
    in.next_line();
  }
}

}  // namespace meshlod::io_detail
