#pragma once
// A loopback TCP port P with P + 1 free too (the robot protocol and the operator link use a second port
// at P + 1), chosen by the kernel, so that two test suites on one host do not collide on fixed ports.
// Both are released before returning: another process could take one before the test binds it, a
// window of microseconds against the certain collision of fixed numbers.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <stdexcept>
#include <string>

namespace telewalk::testing {

inline int bindLoopback(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

/// A free port P (< 65535) whose P + 1 is free as well.
inline int freeLoopbackPortPair() {
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = bindLoopback(0);
    if (fd < 0) continue;
    sockaddr_in a{};
    socklen_t len = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    const int port = ntohs(a.sin_port);
    const int next = port < 65535 ? bindLoopback(port + 1) : -1;
    ::close(fd);
    if (next >= 0) {
      ::close(next);
      return port;
    }
  }
  throw std::runtime_error("no two consecutive free loopback ports");
}

/// "tcp://127.0.0.1:P" with P from freeLoopbackPortPair().
inline std::string freeLoopbackAddress() { return "tcp://127.0.0.1:" + std::to_string(freeLoopbackPortPair()); }

}  // namespace telewalk::testing
