// The byte layout of the .dee file: the one place its constants live.
// protocol/dee-format.md is the specification; keep the two in step.
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>

namespace de::dee {

static_assert(std::endian::native == std::endian::little, "the .dee reader and writer copy little-endian fields directly");

inline constexpr std::array<unsigned char, 8> kMagic = {0x44, 0x45, 0x45, 0x46, 0x0D, 0x0A, 0x1A, 0x0A};
inline constexpr std::uint32_t kVersion = 1;
inline constexpr std::size_t kHeaderBytes = 64;
inline constexpr std::size_t kIndexEntryBytes = 72;
inline constexpr std::size_t kSampleBytes = 32;
inline constexpr std::size_t kMaxMetadataBytes = 1 << 20;
inline constexpr std::uint32_t kMinSamplesPerElement = 2;
// |q1 · tangent| above this is "not perpendicular"; also the writer's tolerance on unit length.
inline constexpr double kAxisTolerance = 1e-3;

// Field offsets inside the header.
namespace header {
inline constexpr std::size_t magic = 0, version = 8, header_bytes = 12, element_count = 16, sample_count = 24, index_offset = 32,
                             cell_size = 40, metadata_bytes = 48, metadata_crc = 52, index_crc = 56, header_crc = 60;
}
// Field offsets inside an index entry.
namespace entry {
inline constexpr std::size_t id = 0, block_offset = 8, sample_count = 16, block_crc = 20, phi_min = 24, phi_max = 32, origin = 40,
                             grid_points = 64;
}
// Field offsets inside a sample.
namespace sample {
inline constexpr std::size_t c = 0, q1_oct = 12, r1 = 20, r2 = 24, sigma = 28;
}

}  // namespace de::dee
