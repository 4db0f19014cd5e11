#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/terrain/height_field.hpp"

/// Cesium's quantized-mesh-1.0 terrain tile format (github.com/CesiumGS/quantized-mesh), written from the public
/// specification, and a decoder of our own that checks every count, index and length.
///
///   header (88 bytes): f64 center[3], f32 min_height, max_height, f64 sphere_center[3], sphere_radius,
///                      f64 horizon_occlusion_point[3]
///   u32 vertex_count; u16 u[n], v[n], height[n]   each array zig-zag encoded deltas, values in 0..32767
///   padding to 2 (16-bit indices) or 4 (32-bit, when vertex_count > 65536)
///   u32 triangle_count; indices[3 * t]            high-water-mark encoded, counter-clockwise seen from above
///   u32 count + indices for west, south, east, north edges (same width as the triangle indices)
///   extensions: u8 id, u32 length, data          id 1 = oct-encoded vertex normals (2 bytes per vertex)
///
/// u runs west -> east over the tile's rectangle, v south -> north, height min -> max of the header. The file
/// carries no rectangle (a terrain client takes it from the tile's z/x/y), so decoding positions needs it.
namespace meshlod {

/// The ground rectangle a tile covers: degrees of longitude/latitude when `is_geographic`, else the raster's own
/// x/y units (a projected or unreferenced raster, which has no place on the globe).
struct TileRectangle {
  double west = 0.0, south = 0.0, east = 1.0, north = 1.0;
  bool is_geographic = false;
};

/// The rectangle spanned by a raster's sample centres (a mesh of the raster has its border vertices on it), with
/// the raster's is_geographic flag.
[[nodiscard]] TileRectangle raster_rectangle(const HeightField& field);

/// Settings of encode_quantized_mesh().
struct QuantizedMeshSettings {
  TileRectangle rectangle;
  /// The header's height range is the vertices' range widened to include these (e.g. the raster's own range,
  /// which the specification recommends for analysis). Defaults widen nothing.
  double min_height = std::numeric_limits<double>::infinity();
  double max_height = -std::numeric_limits<double>::infinity();
  /// Append the oct-encoded vertex normals extension (id 1): area-weighted vertex normals in the header's frame.
  bool vertex_normals = false;
};

/// The 88-byte header. For a geographic tile every point is in WGS84 Earth-centred, Earth-fixed metres (the
/// occlusion point in the ellipsoid-scaled frame, as Cesium's EllipsoidalOccluder computes it). For a projected or
/// unreferenced tile they are in the raster's own frame (x, y, height) and horizon_occlusion_point equals the
/// sphere centre: such a tile cannot be horizon-culled.
struct QuantizedMeshHeader {
  std::array<double, 3> center{};
  float min_height = 0.0f, max_height = 0.0f;
  std::array<double, 3> sphere_center{};
  double sphere_radius = 0.0;
  std::array<double, 3> horizon_occlusion_point{};
};

/// A tile as stored: quantized vertices (0..32767), triangles, edge lists, optional oct-encoded normals.
struct QuantizedMesh {
  QuantizedMeshHeader header;
  std::vector<std::uint16_t> u, v, height;
  std::vector<std::uint32_t> indices;  ///< 3 per triangle, counter-clockwise in (u, v)
  std::vector<std::uint32_t> west, south, east, north;  ///< vertices on each edge (u = 0, v = 0, u = max, v = max)
  std::vector<std::uint8_t> oct_normals;                ///< empty, or 2 bytes (x, y) per vertex
  static constexpr std::uint16_t kMaxValue = 32767;
};

/// Encodes a triangle mesh (x, y inside `settings.rectangle`, in degrees for a geographic rectangle, z = height in
/// metres) as a quantized-mesh-1.0 tile. Vertices are renumbered by first use (what high-water-mark coding needs;
/// unreferenced ones go last), triangles are made counter-clockwise seen from above, edge lists are sorted along
/// their edge. Throws InvalidInput for a non-triangle mesh, an empty or inverted rectangle, or a vertex outside
/// it. O(vertices + triangles).
[[nodiscard]] std::string encode_quantized_mesh(const IndexedMesh& mesh, const QuantizedMeshSettings& settings);

/// Decodes a tile. Throws IoError(name_for_errors, byte offset, reason) for a truncated file, a count that does not
/// fit the file, a high-water-mark code above the mark, an index, edge index or value out of range, or a malformed
/// extension (unknown extensions are skipped). Never reads past `data`. O(file size).
[[nodiscard]] QuantizedMesh decode_quantized_mesh(std::span<const std::byte> data,
                                                  const std::string& name_for_errors = "quantized-mesh");

/// The tile as a mesh: x, y interpolated over `rectangle` from u, v; z from the header's height range.
[[nodiscard]] IndexedMesh quantized_mesh_to_mesh(const QuantizedMesh& tile, const TileRectangle& rectangle);

/// WGS84 Earth-centred, Earth-fixed position (metres) of a longitude, latitude (degrees) and ellipsoidal height.
[[nodiscard]] std::array<double, 3> wgs84_to_ecef(double longitude_deg, double latitude_deg, double height);

/// Writes encode_quantized_mesh() to `path` (uncompressed: servers add the gzip transfer encoding). Throws
/// IoError or InvalidInput.
void write_quantized_mesh(const IndexedMesh& mesh, const QuantizedMeshSettings& settings,
                          const std::filesystem::path& path);

/// Reads and decodes a tile file. Throws IoError.
[[nodiscard]] QuantizedMesh read_quantized_mesh(const std::filesystem::path& path);

}  // namespace meshlod
