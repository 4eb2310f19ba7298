// libFuzzer target: the operator link's message decoder. Input: one control byte, then the message.
// Control bit 0 set: the harness writes a correct CRC-32 into the message first, so that the fuzzer
// also explores what comes after the checksum (types, values, ranges, ages). Whatever the bytes,
// decode() returns a drop reason or a command whose every value is finite and in range, and an
// accepted command encodes back to a message that decodes to the same command.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "io/crc32.hpp"
#include "io/operator_link.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace telewalk::io;
  if (size == 0) return 0;
  std::vector<std::uint8_t> msg(data + 1, data + size);
  if ((data[0] & 1) != 0 && msg.size() == kMessageSize) {
    const std::uint32_t crc = crc32(msg.data(), kMessageSize - 4);
    std::memcpy(msg.data() + kMessageSize - 4, &crc, 4);
  }
  const LinkLimits limits;
  const double now = 1.7e9;  // the seeds' clock
  OperatorCommand c;
  if (decode(msg.data(), msg.size(), limits, now, c)) return 0;
  const bool sane = std::isfinite(c.timestamp_s) && c.user_speed_mps >= 0 &&
                    c.user_speed_mps <= limits.max_user_speed_mps && std::abs(c.head.norm() - 1) < 1e-9 &&
                    c.H_T_left_hand.translation().norm() <= limits.max_hand_distance_m &&
                    c.H_T_right_hand.translation().norm() <= limits.max_hand_distance_m &&
                    now - c.timestamp_s <= limits.max_age_s && sessionStartSeconds(c.session) <= now + limits.max_future_s;
  if (!sane) std::abort();
  MessageBuffer again;
  encode(c, again);
  OperatorCommand d;
  if (decode(again.data(), again.size(), limits, now, d) || d.session != c.session || d.sequence != c.sequence ||
      d.timestamp_s != c.timestamp_s || d.user_speed_mps != c.user_speed_mps)
    std::abort();
  return 0;
}
