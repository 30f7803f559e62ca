#pragma once
// CRC-32 as used by zlib, PNG and Ethernet (IEEE 802.3): reflected polynomial
// 0xEDB88320, initial value 0xFFFFFFFF, final XOR 0xFFFFFFFF. crc32("123456789") =
// 0xCBF43926. Used as the checksum of stream frames (docs/stream-protocol.md).

#include <cstddef>
#include <cstdint>
#include <span>

namespace pdrig::daq::stream {

/// CRC-32 of `bytes`; pass a previous result as `crc` to continue over several buffers.
std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc = 0);

}  // namespace pdrig::daq::stream
