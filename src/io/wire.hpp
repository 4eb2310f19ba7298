#pragma once
// Little-endian field copies for the wire formats (operator link, robot protocol). The targets we
// build for are little-endian; memcpy gives the wire order and avoids alignment traps.
#include <cstdint>
#include <cstring>

namespace telewalk::io::wire {

template <typename T>
void put(std::uint8_t*& p, T v) {
  std::memcpy(p, &v, sizeof(T));
  p += sizeof(T);
}

template <typename T>
T get(const std::uint8_t*& p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  p += sizeof(T);
  return v;
}

}  // namespace telewalk::io::wire
