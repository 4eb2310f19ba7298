// ViewServer: cpp-httplib in a background thread; /events is a server-sent-event stream of the
// latest published ViewFrame (one message per new frame, a comment line as keep-alive).
#include "io/view_server.hpp"

// Eigen (through json_writer.hpp) before httplib.h: <resolv.h> defines _res, a name Eigen uses.
#include "io/json_writer.hpp"
// clang-format off
#include <fmt/format.h>
#include <httplib.h>
// clang-format on

#include <chrono>
#include <cmath>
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

}  // namespace

std::string viewFrameJson(const ViewFrame& f) {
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
  w.key("footsteps");
  w.beginArray();
  for (int i = 0; i < std::min(f.n_footsteps, ViewFrame::kMaxFootsteps); ++i) {
    const auto& s = f.footsteps[i];
    w.beginArray();
    w.value(s.x);
    w.value(s.y);
    w.value(s.yaw);
    w.value(s.side);
    w.endArray();
  }
  w.endArray();
  array(w, "command", f.command);
  w.field("qp_solve_time_s", f.qp_solve_time_s);
  w.field("qp_status", f.qp_status);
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
  s.set_mount_point("/", options_.web_root.string());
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
    if (req.has_param("frames")) limit = std::strtol(req.get_param_value("frames").c_str(), nullptr, 10);
    res.set_header("Cache-Control", "no-store");
    struct Client {
      std::uint64_t last_seq = 0;
      long sent = 0;
      bool started = false;
    };
    auto client = std::make_shared<Client>();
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
      if (!sink.write(msg.data(), msg.size())) return false;
      ++frames_sent_;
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

void ViewServer::takeFresh() {
  if ((middle_.load(std::memory_order_acquire) & kFresh) == 0) return;
  front_ = middle_.exchange(front_, std::memory_order_acq_rel) & 3u;
  latest_ = slots_[front_];
  ++seq_;
}

}  // namespace telewalk::io
