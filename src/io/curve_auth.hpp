#pragma once
// Client authentication for CURVE servers: who may connect, not only who can read.
//
// A CURVE server (ZMQ_CURVE_SERVER) encrypts every connection, but by itself lets in any client that
// knows the server's public key, and that key is public by design. libzmq asks a ZAP handler
// (ZeroMQ RFC 27, a REP socket bound to inproc://zeromq.zap.01 in the server's context) about each
// handshake, with the client's long-term public key; CurveAuthenticator is that handler, and it
// answers 200 only for keys of an authorized-keys file. A refused client's connection is closed by
// libzmq before any message of it reaches the server socket.
//
// CURVE also defeats byte replay: each connection uses fresh short-term keys and a cookie the server
// made for that connection, so a captured session sent again fails the handshake.
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace zmq {
class context_t;
}

namespace telewalk::io {

/// CURVE key pair in Z85 text (40 characters each), read from files "public" / "secret" lines.
struct CurveKeys {
  std::string public_key, secret_key;
  /// A file with two lines: the public key then the secret key (as written by save()).
  static CurveKeys load(const std::string& path);
  static CurveKeys generate();
  /// Writes both lines and flushes them; throws std::runtime_error naming the file when any write fails
  /// (a full disk, /dev/full): a key pair is on disk complete or not at all reported written.
  void save(const std::string& path) const;
  /// Writes the public key alone as an authorized-keys file (a `# comment` line, then the key), for
  /// the other end's --authorized-keys; the same write checks as save().
  void savePublic(const std::string& path, const std::string& comment) const;
  /// Empty when `z85` is a CURVE key (40 Z85 characters that decode), else why not, for a message
  /// naming the option or file it came from (libzmq says only "Invalid argument").
  static std::string keyProblem(const std::string& z85);
};

/// A CURVE public key, raw (32 bytes).
using CurvePublicKey = std::array<std::uint8_t, 32>;

/// The clients a CURVE server lets in: an authorized-keys file holds one Z85 public key (40
/// characters, as `telewalk keygen` writes it to FILE.pub) per line, optionally followed by a space
/// and a `#` comment; other lines starting with `#` are comments ('#' is also a Z85 character: a
/// line whose first word is a key is a key); blank lines and surrounding spaces are ignored.
struct AuthorizedKeys {
  std::string source;                ///< the file the keys came from
  std::vector<CurvePublicKey> keys;  ///< in file order, each once
  /// Throws io::ConfigError at the file's line for a malformed key, a duplicate, or a file without
  /// any key (a server that lets nobody in is a mistake, not a configuration).
  static AuthorizedKeys load(const std::string& path);
  bool contains(const CurvePublicKey& key) const;
};

/// Decodes a Z85 CURVE public key; throws std::invalid_argument (CurveKeys::keyProblem's reason).
CurvePublicKey decodeCurvePublicKey(const std::string& z85);

/// The ZAP handler of one ZeroMQ context (at most one per context: libzmq asks the socket bound to
/// inproc://zeromq.zap.01). Construct it before the CURVE server socket binds; destroy it after that
/// socket is closed and before the context (declare it between them). Its thread only answers
/// handshakes; the counters are atomics, read from the control loop without locking.
class CurveAuthenticator {
 public:
  CurveAuthenticator(zmq::context_t& ctx, AuthorizedKeys authorized);
  ~CurveAuthenticator();
  CurveAuthenticator(const CurveAuthenticator&) = delete;
  CurveAuthenticator& operator=(const CurveAuthenticator&) = delete;

  long handshakesAccepted() const { return accepted_.load(std::memory_order_relaxed); }
  /// Handshakes refused: an unknown client key (a refused client retries, each retry counts).
  long handshakesRefused() const { return refused_.load(std::memory_order_relaxed); }
  /// Distinct unknown keys among the refused handshakes (at most kMaxRemembered are remembered).
  long refusedKeys() const { return refused_keys_.load(std::memory_order_relaxed); }
  std::size_t authorizedCount() const { return authorized_.keys.size(); }
  static constexpr std::size_t kMaxRemembered = 1024;

 private:
  void run();
  struct Impl;
  std::unique_ptr<Impl> impl_;
  AuthorizedKeys authorized_;
  std::set<CurvePublicKey> seen_refused_;  ///< the handler thread's only
  std::atomic<long> accepted_{0}, refused_{0}, refused_keys_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

/// True for endpoints only this host can reach: tcp://127.x.y.z, tcp://localhost, tcp://[::1], ipc://
/// and inproc://. A wildcard (tcp://*) or an interface name is not loopback.
bool isLoopbackEndpoint(const std::string& endpoint);

/// For a server about to bind `endpoint` (the robot protocol's, the operator link's): throws
/// std::invalid_argument when other hosts can reach it and no authorized-keys file says who may
/// connect, unless `insecure` (the user's --insecure). `harm` ends "would let anyone who reaches the
/// port ...", e.g. "command the robot".
void requireAuthenticatedUnlessLoopback(const std::string& endpoint, bool authorized, bool insecure,
                                        std::string_view harm);

/// The link's protection, for a summary: "curve, N authorized <peer> key(s)", "curve on loopback (any
/// <peer> holding the public key)", "plain TCP on loopback", or "INSECURE: ..." (bound with --insecure).
std::string linkSecurityDescription(const std::string& endpoint, bool encrypted, std::size_t authorized_keys,
                                    std::string_view peer);

}  // namespace telewalk::io
