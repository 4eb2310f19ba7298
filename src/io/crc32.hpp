#pragma once
// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320) of the wire messages: the operator link and
// the robot protocol. Bitwise: messages are a few hundred bytes, and it allocates nothing.
#include <cstddef>
#include <cstdint>

namespace telewalk::io {

std::uint32_t crc32(const std::uint8_t* data, std::size_t n);

}  // namespace telewalk::io
