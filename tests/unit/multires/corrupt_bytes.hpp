#pragma once
// Deterministic random corruption of a file image, for the decoders' "valid or IoError, never a crash" tests.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace meshlod::test {

/// Overwrites `changes` pseudo-random bytes of `bytes` (a linear congruential generator advanced in `state`).
inline void corrupt_bytes(std::vector<std::byte>& bytes, int changes, std::uint32_t& state) {
  for (int k = 0; k < changes; ++k) {
    state = state * 1664525u + 1013904223u;
    const std::size_t at = state % bytes.size();
    state = state * 1664525u + 1013904223u;
    bytes[at] = static_cast<std::byte>(state >> 24);
  }
}

}  // namespace meshlod::test
