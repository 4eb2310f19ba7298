// ViewServer: cpp-httplib in a background thread; /events is a server-sent-event stream of the
// latest published ViewFrame (one message per new frame, a comment line as keep-alive).
#include "io/view_server.hpp"

// Eigen (through json_writer.hpp) before httplib.h: <resolv.h> defines _res, a name Eigen uses.
#include "io/json_writer.hpp"
// clang-format off
#include <fmt/format.h>
#include <httplib.h>
// clang-format on

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace telewalk::io {

struct ViewServer::Impl {
  httplib::Server server;
};

namespace {

template <std::size_t N>
void array(JsonWriter& w, std::string_view key, const std::array<double, N>& a, int n = static_cast<int>(N)) {
  w.key(key);
  w.beginArray();
  for (int i = 0; i < n; ++i) {
    if (std::isfinite(a[i])) {
      w.value(a[i]);
    } else {
      w.null();
    }
  }
  w.endArray();
}

std::string readFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot read", p.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void footstepArray(JsonWriter& w, std::string_view key, const std::array<ViewFrame::Footstep, ViewFrame::kMaxFootsteps>& a,
                   int n) {
  w.key(key);
  w.beginArray();
  for (int i = 0; i < std::clamp(n, 0, ViewFrame::kMaxFootsteps); ++i) {
    w.beginArray();
    w.value(a[i].x);
    w.value(a[i].y);
    w.value(a[i].yaw);
    w.value(a[i].side);
    w.endArray();
  }
  w.endArray();
}

void badRequest(httplib::Response& res, const std::string& why) {
  res.status = 400;
  JsonWriter w;
  w.beginObject();
  w.field("error", why);
  w.endObject();
  res.set_content(w.str(), "application/json");
}


}  // namespace

std::string viewFrameJson(const ViewFrame& f, bool footsteps) {
  JsonWriter w;
  w.beginObject();
  w.field("t", f.t);
  array(w, "base", f.base);
  array(w, "q", f.joints, std::min(f.n_joints, ViewFrame::kMaxJoints));
  array(w, "com", f.com_measured);
  array(w, "com_des", f.com_desired);
  array(w, "dcm", f.dcm_measured);
  array(w, "dcm_des", f.dcm_desired);
  array(w, "zmp", f.zmp_measured);
  array(w, "zmp_des", f.zmp_desired);
  array(w, "lfoot", f.left_foot);
  array(w, "rfoot", f.right_foot);
  array(w, "feet_yaw", f.feet_yaw);
  w.key("contact");
  w.beginArray();
  w.value(f.contact[0]);
  w.value(f.contact[1]);
  w.endArray();
  array(w, "lhand", f.left_hand);
  array(w, "rhand", f.right_hand);
  array(w, "lhand_target", f.left_hand_target);
  array(w, "rhand_target", f.right_hand_target);
  if (footsteps) {
    footstepArray(w, "footsteps", f.footsteps, f.n_footsteps);
    footstepArray(w, "executed", f.executed, f.n_executed);
  }
  array(w, "command", f.command);
  w.field("qp_solve_time_s", f.qp_solve_time_s);
  w.field("qp_status", f.qp_status);
  w.field("cmd_seq", static_cast<long>(f.command_sequence));
  w.field("cmd_sent_s", f.command_sent_s);
  w.field("published_s", f.published_s);
  w.field("safety", f.safety);
  w.key("link");
  w.beginArray();
  for (long v : f.link) w.value(v);
  w.endArray();
  array(w, "neck", f.neck);
  w.endObject();
  return w.str();
}

ViewServer::ViewServer(ViewServerOptions options) : options_(std::move(options)), impl_(std::make_unique<Impl>()) {
  namespace fs = std::filesystem;
  if (!fs::exists(options_.web_root / "index.html")) {
    throw std::runtime_error(fmt::format("{}: no index.html (the view's web page)", options_.web_root.string()));
  }
  if (!fs::exists(options_.web_root / "node_modules" / "three" / "build" / "three.module.js") ||
      !fs::exists(options_.web_root / "node_modules" / "urdf-loader" / "src" / "URDFLoader.js")) {
    throw std::runtime_error(fmt::format("{}: three.js or urdf-loader missing in node_modules (run ./setup.sh)",
                                         options_.web_root.string()));
  }
  const std::string urdf = readFile(options_.urdf);
  JsonWriter info;
  info.beginObject();
  info.field("mode", options_.mode);
  info.field("solver", options_.solver);
  info.key("joint_names");
  info.beginArray();
  for (const auto& n : options_.joint_names) info.value(n);
  info.endArray();
  info.key("eye_frames");
  info.beginArray();
  for (const auto& n : options_.eye_frames) info.value(n);
  info.endArray();
  info.key("added_frames");
  info.beginArray();
  for (const auto& f : options_.added_frames) {
    info.beginObject();
    info.field("name", f.name);
    info.field("link", f.link);
    info.key("xyz");
    info.beginArray();
    for (double v : f.xyz) info.value(v);
    info.endArray();
    info.key("quat_xyzw");
    info.beginArray();
    for (double v : f.quat_xyzw) info.value(v);
    info.endArray();
    info.endObject();
  }
  info.endArray();
  const std::pair<const char*, const std::array<double, 2>*> soles[] = {{"sole_x", &options_.sole_x},
                                                                         {"sole_y", &options_.sole_y},
                                                                         {"right_sole_x", &options_.right_sole_x},
                                                                         {"right_sole_y", &options_.right_sole_y}};
  for (const auto& [key, v] : soles) {
    info.key(key);
    info.beginArray();
    info.value((*v)[0]);
    info.value((*v)[1]);
    info.endArray();
  }
  info.endObject();
  const std::string info_json = info.str();

  httplib::Server& s = impl_->server;
  s.set_payload_max_length(4096);  // the page posts a few bytes; anything bigger is refused (413)
  // cpp-httplib serves each connection on a pool thread for as long as it lives: every /events stream
  // holds one, and a browser keeps up to six keep-alive connections per page. The default pool (8 on
  // this machine) starved a second page's module loads for tens of seconds; 32 threads (idle ones
  // sleep) and a short keep-alive leave room for a few pages.
  s.new_task_queue = [] { return new httplib::ThreadPool(kPoolThreads); };
  s.set_keep_alive_timeout(1);
  // cpp-httplib (Debian's, built with brotli) compresses text/*, application/javascript and
  // application/json for any client that accepts br: three.js's 1.4 MB module took over 10 s to
  // compress on a loaded machine and the page never loaded. "application/x-javascript" is still a
  // JavaScript MIME type for module scripts, and not compressed; /replay's frames likewise use their own type.
  s.set_file_extension_and_mimetype_mapping("js", "application/x-javascript");
  s.set_mount_point("/", options_.web_root.string());
  s.Get("/time", [](const httplib::Request&, httplib::Response& res) {
    const double now = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    res.set_header("Cache-Control", "no-store");
    res.set_content(fmt::format("{{\"t\":{:.6f}}}", now), "application/json");
  });
  s.Post("/estop", [this](const httplib::Request& req, httplib::Response& res) {
    if (!isEstopBody(req.body)) {
      badRequest(res, "expected the body {\"estop\": true}");
      return;
    }
    if (options_.mode.rfind("replay", 0) == 0) {  // a replay drives no robot: say so, do not pretend
      res.status = 409;
      res.set_content("{\"estop\":false,\"error\":\"a replay drives no robot: nothing to stop\"}", "application/json");
      return;
    }
    estop_requested_.store(true);
    res.set_content("{\"estop\":true}", "application/json");
  });
  s.Post("/report", [this](const httplib::Request& req, httplib::Response& res) {
    ViewPageReport r;
    {
      std::lock_guard<std::mutex> lk(report_mutex_);
      r = report_;
    }
    const QueryParams params(req.params.begin(), req.params.end());
    if (const std::string why = parsePageReport(params, r); !why.empty()) {
      badRequest(res, why);
      return;
    }
    {
      std::lock_guard<std::mutex> lk(report_mutex_);
      report_ = r;
    }
    res.set_content("{\"ok\":true}", "application/json");
  });
  s.Get("/replay", [this](const httplib::Request& req, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    const long total = static_cast<long>(replay_.size());
    ReplayWindow window;
    if (const std::string why = parseReplayWindow(QueryParams(req.params.begin(), req.params.end()), window); !why.empty()) {
      badRequest(res, why);
      return;
    }
    if (total == 0) {
      badRequest(res, "no replay on this server (a live view streams /events)");
      return;
    }
    const long i0 = window.from;
    if (i0 >= total) {
      badRequest(res, fmt::format("from: {} is past the last frame ({})", i0, total - 1));
      return;
    }
    const long n = std::min({window.count, total - i0, 500L});  // bounded responses
    std::string out = fmt::format("{{\"total\":{},\"from\":{},\"t0\":{},\"t1\":{},", total, i0, replay_.front().t,
                                  replay_.back().t);
    // Footsteps once per response: in a replay they are those of the whole log.
    {
      JsonWriter w;
      w.beginObject();
      footstepArray(w, "footsteps", replay_.front().footsteps, replay_.front().n_footsteps);
      footstepArray(w, "executed", replay_.front().executed, replay_.front().n_executed);
      w.endObject();
      const std::string fs = w.str();
      out += fs.substr(1, fs.size() - 2);
    }
    out += ",\"frames\":[";
    for (long k = i0; k < i0 + n; ++k) {
      if (k > i0) out += ',';
      out += viewFrameJson(replay_[static_cast<std::size_t>(k)], false);
    }
    out += "]}";
    res.set_content(out, "application/x-telewalk-frames+json");  // JSON, but not compressed (see above)
  });
  s.Get("/robot.urdf", [urdf](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(urdf, "application/xml");
  });
  s.Get("/info.json", [info_json](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(info_json, "application/json");
  });
  s.Get("/events", [this](const httplib::Request& req, httplib::Response& res) {
    long limit = -1;
    if (const std::string why = parseEventFrames(QueryParams(req.params.begin(), req.params.end()), limit); !why.empty()) {
      badRequest(res, why);
      return;
    }
    res.set_header("Cache-Control", "no-store");
    if (event_streams_.fetch_add(1) >= kMaxEventStreams) {
      event_streams_.fetch_sub(1);
      res.status = 503;
      res.set_header("Retry-After", "5");
      res.set_header("Connection", "close");  // and give the thread back now, not after the keep-alive
      res.set_content(fmt::format("{{\"error\":\"{} event streams are open, the most this view serves\"}}", kMaxEventStreams),
                      "application/json");
      return;
    }
    // The stream's slot is given back when cpp-httplib drops the provider (stream ended, client gone).
    struct Client {
      explicit Client(std::atomic<int>& open) : streams(open) {}
      ~Client() { streams.fetch_sub(1); }
      Client(const Client&) = delete;
      Client& operator=(const Client&) = delete;
      std::atomic<int>& streams;
      std::uint64_t last_seq = 0;
      long sent = 0;
      bool started = false;
    };
    auto client = std::make_shared<Client>(event_streams_);
    res.set_chunked_content_provider("text/event-stream", [this, limit, client](std::size_t, httplib::DataSink& sink) {
      if (!client->started) {
        client->started = true;
        const std::string hello = "retry: 1000\n\n";
        return sink.write(hello.data(), hello.size());
      }
      ViewFrame frame;
      bool have = false;
      // Poll at 50 Hz for up to 0.5 s (then a keep-alive): the control loop never notifies anyone.
      for (int k = 0; k < 25 && !have && !stopping_.load(); ++k) {
        {
          std::lock_guard<std::mutex> lk(reader_mutex_);
          takeFresh();
          if (seq_ != client->last_seq) {
            frame = latest_;
            client->last_seq = seq_;
            have = true;
          }
        }
        if (!have) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      if (stopping_.load()) {
        sink.done();
        return true;
      }
      if (!have) {
        static const std::string ping = ": keep-alive\n\n";
        return sink.write(ping.data(), ping.size());
      }
      const std::string msg = "data: " + viewFrameJson(frame) + "\n\n";
      // Counted before the write: a client may read the frame and hang up before this thread runs
      // again, and whoever reads framesSent() after receiving a frame must see it counted.
      ++frames_sent_;
      if (!sink.write(msg.data(), msg.size())) {
        --frames_sent_;
        return false;
      }
      if (limit > 0 && ++client->sent >= limit) sink.done();
      return true;
    });
  });
  port_ = options_.port == 0 ? s.bind_to_any_port(options_.host) : (s.bind_to_port(options_.host, options_.port) ? options_.port : -1);
  if (port_ <= 0) {
    throw std::runtime_error(fmt::format("view: cannot listen on {}:{}", options_.host, options_.port));
  }
  thread_ = std::thread([this] { impl_->server.listen_after_bind(); });
}

ViewServer::~ViewServer() { stop(); }

void ViewServer::stop() {
  if (stopping_.exchange(true)) return;
  impl_->server.stop();
  if (thread_.joinable()) thread_.join();
}

bool ViewServer::publish(const ViewFrame& frame) noexcept {
  slots_[back_] = frame;
  back_ = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel) & 3u;
  return true;
}

void ViewServer::setReplay(std::vector<ViewFrame> frames) { replay_ = std::move(frames); }

ViewPageReport ViewServer::pageReport() const {
  std::lock_guard<std::mutex> lk(report_mutex_);
  return report_;
}

void ViewServer::takeFresh() {
  if ((middle_.load(std::memory_order_acquire) & kFresh) == 0) return;
  front_ = middle_.exchange(front_, std::memory_order_acq_rel) & 3u;
  latest_ = slots_[front_];
  ++seq_;
}

}  // namespace telewalk::io
