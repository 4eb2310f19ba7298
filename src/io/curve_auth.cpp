#include "io/curve_auth.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "io/config.hpp"

namespace telewalk::io {

// --- CURVE keys ------------------------------------------------------------------------------------
CurveKeys CurveKeys::generate() {
  char pub[41], sec[41];
  if (zmq_curve_keypair(pub, sec) != 0) throw std::runtime_error("zmq_curve_keypair failed (libzmq without CURVE?)");
  return {pub, sec};
}

CurveKeys CurveKeys::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open CURVE key file", path));
  CurveKeys k;
  std::getline(in, k.public_key);
  std::getline(in, k.secret_key);
  // Two lines, public then secret, each a Z85 CURVE key (its length and alphabet: keyProblem).
  for (const std::string* key : {&k.public_key, &k.secret_key})
    if (const std::string why = keyProblem(*key); !why.empty())
      throw std::runtime_error(fmt::format("{}: line {}: {}", path, key == &k.public_key ? 1 : 2, why));
  return k;
}

std::string CurveKeys::keyProblem(const std::string& z85) {
  if (z85.size() != 40)
    return fmt::format("expected a CURVE key of 40 Z85 characters, got {} characters", z85.size());
  std::uint8_t raw[32];
  if (zmq_z85_decode(raw, z85.c_str()) == nullptr)
    return "not a Z85-encoded CURVE key (characters outside the Z85 alphabet)";
  return {};
}

void CurveKeys::save(const std::string& path) const {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(fmt::format("{}: cannot open the CURVE key file for writing", path));
  out << public_key << "\n" << secret_key << "\n";
  out.flush();  // the buffered lines reach the file here: a full disk fails now, not silently later
  out.close();
  if (out.fail()) throw std::runtime_error(fmt::format("{}: cannot write the CURVE key file (disk full?)", path));
}

void CurveKeys::savePublic(const std::string& path, const std::string& comment) const {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(fmt::format("{}: cannot open the public key file for writing", path));
  out << "# " << comment << "\n" << public_key << "\n";
  out.flush();
  out.close();
  if (out.fail()) throw std::runtime_error(fmt::format("{}: cannot write the public key file (disk full?)", path));
}

// --- authorized keys --------------------------------------------------------------------------------
CurvePublicKey decodeCurvePublicKey(const std::string& z85) {
  if (const std::string why = CurveKeys::keyProblem(z85); !why.empty()) throw std::invalid_argument(why);
  CurvePublicKey raw{};
  zmq_z85_decode(raw.data(), z85.c_str());
  return raw;
}

AuthorizedKeys AuthorizedKeys::load(const std::string& path) {
  // A list of keys is a few KiB; a folder, a device or a huge file is a mistake in the option.
  constexpr std::uintmax_t kMaxBytes = 1u << 20;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ConfigError(path, 0, 0, "", "is a folder, expected an authorized-keys file");
  if (!std::filesystem::exists(path, ec)) throw ConfigError(path, 0, 0, "", "no such authorized-keys file");
  if (!std::filesystem::is_regular_file(path, ec))
    throw ConfigError(path, 0, 0, "", "not a regular file (a device or a pipe?)");
  if (const auto bytes = std::filesystem::file_size(path, ec); ec || bytes > kMaxBytes)
    throw ConfigError(path, 0, 0, "", fmt::format("larger than the {} KiB accepted for an authorized-keys file", kMaxBytes >> 10));
  std::ifstream in(path);
  if (!in) throw ConfigError(path, 0, 0, "", "cannot open the authorized-keys file");
  AuthorizedKeys a;
  a.source = path;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    // '#' is a Z85 character: a line whose first word is a key is a key (a comment may follow after a
    // space); otherwise a line starting with '#' is a comment.
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;  // blank
    const auto end = line.find_first_of(" \t\r", first);
    const std::string word = line.substr(first, end == std::string::npos ? std::string::npos : end - first);
    const std::string why = CurveKeys::keyProblem(word);
    if (!why.empty() && line[first] == '#') continue;  // a comment
    if (!why.empty())
      throw ConfigError(path, number, static_cast<int>(first) + 1, "",
                        "not a CURVE public key (" + why + "; one Z85 key per line, comment lines start with #)");
    if (const auto rest = end == std::string::npos ? end : line.find_first_not_of(" \t\r", end);
        rest != std::string::npos && line[rest] != '#')
      throw ConfigError(path, number, static_cast<int>(rest) + 1, "", "expected one key per line (a comment starts with #)");
    const CurvePublicKey key = decodeCurvePublicKey(word);
    if (a.contains(key)) throw ConfigError(path, number, static_cast<int>(first) + 1, "", "this key is listed twice");
    a.keys.push_back(key);
  }
  if (a.keys.empty()) throw ConfigError(path, 0, 0, "", "no key in the authorized-keys file: no client could connect");
  return a;
}

bool AuthorizedKeys::contains(const CurvePublicKey& key) const {
  return std::find(keys.begin(), keys.end(), key) != keys.end();
}

// --- ZAP handler -------------------------------------------------------------------------------------
struct CurveAuthenticator::Impl {
  explicit Impl(zmq::context_t& ctx) : socket(ctx, zmq::socket_type::rep) {}
  zmq::socket_t socket;
};

CurveAuthenticator::CurveAuthenticator(zmq::context_t& ctx, AuthorizedKeys authorized)
    : impl_(std::make_unique<Impl>(ctx)), authorized_(std::move(authorized)) {
  impl_->socket.set(zmq::sockopt::linger, 0);
  // Bound here, before the caller's server socket exists: no handshake can come before the handler.
  impl_->socket.bind("inproc://zeromq.zap.01");
  thread_ = std::thread([this] { run(); });
}

CurveAuthenticator::~CurveAuthenticator() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void CurveAuthenticator::run() {
  // ZAP request (RFC 27): version "1.0", request id, domain, address, routing id, mechanism, then the
  // mechanism's credentials (CURVE: the client's 32-byte long-term public key). The reply echoes the
  // version and request id, then status code, status text, user id and (empty) metadata.
  std::vector<zmq::message_t> request;
  try {
    while (!stop_) {
      zmq::pollitem_t item{static_cast<void*>(impl_->socket), 0, ZMQ_POLLIN, 0};
      if (zmq::poll(&item, 1, std::chrono::milliseconds(50)) <= 0) continue;  // wakes to see stop_
      request.clear();
      if (!zmq::recv_multipart(impl_->socket, std::back_inserter(request), zmq::recv_flags::dontwait)) continue;
      bool ok = false;
      const char* status_text = "malformed ZAP request";
      if (request.size() >= 7 && request[0].to_string_view() == "1.0" && request[5].to_string_view() == "CURVE" &&
          request[6].size() == 32) {
        CurvePublicKey key;
        std::memcpy(key.data(), request[6].data(), key.size());
        ok = authorized_.contains(key);
        status_text = ok ? "OK" : "client key not authorized";
        if (ok) {
          ++accepted_;
        } else {
          ++refused_;
          if (seen_refused_.size() < kMaxRemembered && seen_refused_.insert(key).second) ++refused_keys_;
        }
      } else {
        ++refused_;
      }
      // The REP socket must answer every request it took, even a malformed one.
      const std::string request_id = request.size() >= 2 ? request[1].to_string() : std::string();
      std::array<zmq::const_buffer, 6> reply{zmq::str_buffer("1.0"), zmq::buffer(request_id),
                                             ok ? zmq::str_buffer("200") : zmq::str_buffer("400"),
                                             zmq::buffer(std::string_view(status_text)), zmq::str_buffer(""),
                                             zmq::str_buffer("")};
      zmq::send_multipart(impl_->socket, reply);
    }
  } catch (const zmq::error_t&) {
    // The context is being terminated (ETERM): nothing left to authenticate.
  }
}

// --- endpoints ---------------------------------------------------------------------------------------
bool isLoopbackEndpoint(const std::string& endpoint) {
  if (endpoint.rfind("ipc://", 0) == 0 || endpoint.rfind("inproc://", 0) == 0) return true;
  if (endpoint.rfind("tcp://", 0) != 0) return false;
  std::string host = endpoint.substr(6);
  // tcp://host:port or tcp://[v6]:port; a source;destination pair is not taken as loopback.
  if (host.find(';') != std::string::npos) return false;
  if (!host.empty() && host.front() == '[') {
    const auto close = host.find(']');
    return close != std::string::npos && host.substr(1, close - 1) == "::1";
  }
  if (const auto colon = host.rfind(':'); colon != std::string::npos) host = host.substr(0, colon);
  if (host == "localhost") return true;
  return host.rfind("127.", 0) == 0 && host.find_first_not_of("0123456789.") == std::string::npos;
}

void requireAuthenticatedUnlessLoopback(const std::string& endpoint, bool authorized, bool insecure,
                                        std::string_view harm) {
  if (authorized || insecure || isLoopbackEndpoint(endpoint)) return;
  throw std::invalid_argument(fmt::format(
      "{} is reachable from other hosts: binding it without --key-file and --authorized-keys would let anyone who "
      "reaches the port {}; give both (telewalk keygen), bind 127.0.0.1, or pass --insecure",
      endpoint, harm));
}

std::string linkSecurityDescription(const std::string& endpoint, bool encrypted, std::size_t authorized_keys,
                                    std::string_view peer) {
  if (authorized_keys > 0) return fmt::format("curve, {} authorized {} key(s)", authorized_keys, peer);
  if (!isLoopbackEndpoint(endpoint))
    return encrypted ? "INSECURE: curve without --authorized-keys on a non-loopback address (--insecure)"
                     : "INSECURE: plain TCP on a non-loopback address (--insecure)";
  return encrypted ? fmt::format("curve on loopback (any {} holding the public key)", peer) : "plain TCP on loopback";
}

}  // namespace telewalk::io
