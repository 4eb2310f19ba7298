#pragma once
// A loopback TCP relay that records what a client sends, and a raw sender that replays those bytes:
// what an attacker on the path can do with a captured session. The relay forwards both directions
// unchanged, so the session through it works; the capture is the client -> server bytes only, in
// the bursts the client wrote them. ZMTP is a dialogue (the greeting in two steps, then the security
// mechanism's commands), so the replay sends burst by burst, each after the server's answer to the
// one before (or a short silence), as the original client did.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "free_port.hpp"

namespace telewalk::testing {

inline int connectLoopback(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (fd < 0 || ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    if (fd >= 0) ::close(fd);
    return -1;
  }
  return fd;
}

class TcpCaptureRelay {
 public:
  /// Listens on 127.0.0.1:listen_port (0: chosen by the kernel) and relays the first client to
  /// 127.0.0.1:target_port.
  TcpCaptureRelay(int listen_port, int target_port) : target_(target_port) {
    listen_fd_ = bindLoopback(listen_port);
    if (listen_fd_ < 0 || ::listen(listen_fd_, 4) != 0) throw std::runtime_error("relay: cannot listen");
    sockaddr_in a{};
    socklen_t len = sizeof a;
    ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] { run(); });
  }
  ~TcpCaptureRelay() {
    stop_ = true;
    thread_.join();
    ::close(listen_fd_);
  }
  int port() const { return port_; }
  /// Everything the (first) client sent so far, burst by burst.
  std::vector<std::vector<std::uint8_t>> captured() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return captured_;
  }

 private:
  void run() {
    int client = -1, server = -1;
    std::uint8_t buf[65536];
    while (!stop_) {
      if (client < 0) {
        pollfd p{listen_fd_, POLLIN, 0};
        if (::poll(&p, 1, 20) > 0) {
          client = ::accept(listen_fd_, nullptr, nullptr);
          server = connectLoopback(target_);
          if (server < 0) {
            ::close(client);
            client = -1;
          }
        }
        continue;
      }
      pollfd p[2] = {{client, POLLIN, 0}, {server, POLLIN, 0}};
      if (::poll(p, 2, 20) <= 0) continue;
      bool closed = false;
      if (p[0].revents & (POLLIN | POLLHUP | POLLERR)) {
        const ssize_t n = ::read(client, buf, sizeof buf);
        if (n <= 0) closed = true;
        else {
          {
            std::lock_guard<std::mutex> lock(mutex_);
            if (!first_done_) captured_.emplace_back(buf, buf + n);
          }
          if (::write(server, buf, static_cast<std::size_t>(n)) != n) closed = true;
        }
      }
      if (!closed && (p[1].revents & (POLLIN | POLLHUP | POLLERR))) {
        const ssize_t n = ::read(server, buf, sizeof buf);
        if (n <= 0 || ::write(client, buf, static_cast<std::size_t>(n)) != n) closed = true;
      }
      if (closed) {  // the first session is over: later clients are relayed, not recorded
        ::close(client);
        ::close(server);
        client = server = -1;
        std::lock_guard<std::mutex> lock(mutex_);
        first_done_ = true;
      }
    }
    if (client >= 0) ::close(client);
    if (server >= 0) ::close(server);
  }

  int listen_fd_ = -1, port_ = 0, target_ = 0;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  std::vector<std::vector<std::uint8_t>> captured_;
  bool first_done_ = false;
  std::thread thread_;
};

/// Total size of captured bursts.
inline std::size_t capturedBytes(const std::vector<std::vector<std::uint8_t>>& bursts) {
  std::size_t n = 0;
  for (const auto& b : bursts) n += b.size();
  return n;
}

/// Opens a raw TCP connection to 127.0.0.1:port and writes the captured bursts, each once the server
/// answered the previous one or stayed silent for 50 ms, reading and discarding what the server
/// sends; keeps the connection open until destroyed.
class RawReplay {
 public:
  RawReplay(int port, std::vector<std::vector<std::uint8_t>> bursts) : bursts_(std::move(bursts)) {
    fd_ = connectLoopback(port);
    if (fd_ < 0) throw std::runtime_error("replay: cannot connect");
    thread_ = std::thread([this] { run(); });
  }
  ~RawReplay() {
    stop_ = true;
    thread_.join();
    ::close(fd_);
  }

 private:
  void run() {
    std::uint8_t sink[4096];
    for (std::size_t k = 0; k <= bursts_.size() && !stop_; ++k) {
      if (k < bursts_.size() &&
          ::send(fd_, bursts_[k].data(), bursts_[k].size(), MSG_NOSIGNAL) != static_cast<ssize_t>(bursts_[k].size()))
        return;  // the server closed the connection
      // The server's answer, if any, within 50 ms (after the last burst: until destroyed).
      const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(50);
      while (!stop_ && (k == bursts_.size() || std::chrono::steady_clock::now() < end)) {
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, 10) <= 0) continue;
        if (::read(fd_, sink, sizeof sink) <= 0) return;
        break;
      }
    }
  }
  int fd_ = -1;
  std::vector<std::vector<std::uint8_t>> bursts_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace telewalk::testing
