// Builds a sphere, simplifies it, writes and reads it back: exercises core, simplify, io and metrics through the
// installed headers and library. Exits non-zero if anything is off.
#include <cstdio>
#include <filesystem>

#include "meshlod/core/generators.hpp"
#include "meshlod/io/mesh_io.hpp"
#include "meshlod/metrics/compare.hpp"
#include "meshlod/metrics/mesh_info.hpp"
#include "meshlod/simplify/simplify.hpp"

int main() {
  meshlod::IndexedMesh sphere = meshlod::generate::icosphere(4);
  const meshlod::IndexedMesh original = sphere;
  const auto result = meshlod::simplify(sphere, {.target_ratio = 0.25});
  const auto path = std::filesystem::temp_directory_path() / "meshlod_consumer.ply";
  meshlod::write_mesh(sphere, path);
  const meshlod::IndexedMesh back = meshlod::read_mesh(path);
  std::filesystem::remove(path);
  const auto info = meshlod::mesh_info(back);
  const auto distance = meshlod::compare(original, back, {.samples = 20000});
  std::printf("consumer: %zu -> %zu faces, genus %lld, Hausdorff %.3g of the diagonal\n", result.input_faces,
              back.face_count(), info.genus.value_or(-1), distance.hausdorff / distance.diagonal);
  const bool ok = back.face_count() == result.output_faces && info.genus == 0 && distance.hausdorff < 0.05 * distance.diagonal;
  return ok ? 0 : 1;
}
