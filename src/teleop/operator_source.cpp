#include "teleop/operator_source.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <zmq.hpp>

namespace telewalk::teleop {

namespace {

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

Eigen::Isometry3d pose(const Eigen::Vector3d& p, const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = p;
  return X;
}

}  // namespace

ScriptedOperator::ScriptedOperator(const ScriptedOperatorOptions& o) : o_(o), state_(o.seed * 2654435761u + 1) {}

double ScriptedOperator::noise() {
  state_ = state_ * 1664525u + 1013904223u;  // deterministic LCG: the same session every run
  return static_cast<double>(state_ >> 8) / static_cast<double>(1u << 24) - 0.5;
}

bool ScriptedOperator::next(OperatorSample& s) {
  const double t = static_cast<double>(k_) / o_.rate_hz;
  if (t > o_.duration()) return false;
  ++k_;
  const double t1 = o_.stand_s, t2 = t1 + o_.walk_s, t3 = t2 + o_.turn_s, t4 = t3 + o_.second_walk_s;
  // Speed: human-like ramps (1 s) up and down around each walk.
  double v = 0;
  if (t >= t1 && t < t2) v = o_.walk_speed_mps * smoothstep((t - t1) / 1.0) * smoothstep((t2 - t) / 1.0);
  if (t >= t3 && t < t4) v = o_.walk_speed_mps * smoothstep((t - t3) / 1.0) * smoothstep((t4 - t) / 1.0);
  v = std::max(0.0, v * (1 + 0.05 * noise()));
  const double yaw = o_.turn_deg * M_PI / 180 * smoothstep((t - t2) / o_.turn_s) + 0.002 * noise();
  s.t_s = t;
  s.user_speed_mps = v;
  s.user_yaw_rad = yaw;
  s.emergency_stop = false;
  // Headset at 1.7 m, swaying sideways with the gait; hands at rest in front, reaching sinusoidally.
  const Eigen::Matrix3d Ryaw = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double sway = v > 0 ? 0.02 * std::sin(2 * M_PI * t / 1.6) : 0.0;
  const Eigen::Vector3d head(0, sway, 1.7);
  const double look = o_.head_turn_deg * M_PI / 180 * std::sin(2 * M_PI * t / o_.head_period_s);
  s.vr.V_T_head = pose(head, Ryaw * Eigen::AngleAxisd(look, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  const double a = 2 * M_PI * std::max(0.0, t - t1) / o_.reach_period_s;
  const double ramp = smoothstep((t - t1) / o_.reach_period_s);
  const Eigen::Vector3d reach = o_.reach_amplitude_m * ramp *
                                Eigen::Vector3d(std::sin(a), std::sin(a + 2 * M_PI / 3), std::sin(a + 4 * M_PI / 3));
  const Eigen::Vector3d tremor = 0.001 * Eigen::Vector3d(noise(), noise(), noise());
  s.vr.V_T_left = pose(head + Ryaw * (Eigen::Vector3d(0.3, 0.2, -0.5) + reach + tremor), Ryaw);
  s.vr.V_T_right = pose(head + Ryaw * (Eigen::Vector3d(0.3, -0.2, -0.5) + reach.cwiseProduct(Eigen::Vector3d(1, -1, 1)) + tremor), Ryaw);
  s.vr.user_yaw_rad = yaw;
  return true;
}

std::string parseSessionRow(const std::string& line, OperatorSample& s) {
  std::stringstream ss(line);
  std::vector<double> v;
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(cell, &used));
      if (used != cell.size()) return fmt::format("not a number: '{}'", cell);
    } catch (const std::exception&) {
      return fmt::format("not a number: '{}'", cell);
    }
  }
  if (v.size() != 25) return fmt::format("expected 25 columns, got {}", v.size());
  for (double x : v)
    if (!std::isfinite(x)) return "non-finite value";
  s.t_s = v[0];
  s.user_speed_mps = v[1];
  s.user_yaw_rad = v[2];
  auto readPose = [&](int i) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() << v[i], v[i + 1], v[i + 2];
    X.linear() = Eigen::Quaterniond(v[i + 3], v[i + 4], v[i + 5], v[i + 6]).normalized().toRotationMatrix();
    return X;
  };
  s.vr.V_T_head = readPose(3);
  s.vr.V_T_left = readPose(10);
  s.vr.V_T_right = readPose(17);
  s.vr.user_yaw_rad = s.user_yaw_rad;
  s.emergency_stop = v[24] != 0;
  return "";
}

RecordedSession::RecordedSession(const std::filesystem::path& csv) {
  std::ifstream in(csv);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open session file", csv.string()));
  std::string line;
  std::getline(in, line);  // header
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    OperatorSample s;
    const std::string error = parseSessionRow(line, s);
    if (!error.empty()) throw std::runtime_error(fmt::format("{}:{}: {}", csv.string(), lineno, error));
    if (!samples_.empty() && !(s.t_s > samples_.back().t_s))
      throw std::runtime_error(fmt::format("{}:{}: timestamps must increase", csv.string(), lineno));
    samples_.push_back(s);
  }
  if (samples_.size() >= 2)
    rate_ = static_cast<double>(samples_.size() - 1) / (samples_.back().t_s - samples_.front().t_s);
}

struct LiveSource::Impl {
  zmq::context_t ctx{1};
  zmq::socket_t socket{ctx, zmq::socket_type::sub};
};

LiveSource::LiveSource(const std::string& address, double rate_hz, double timeout_s)
    : impl_(std::make_unique<Impl>()), rate_(rate_hz), timeout_s_(timeout_s) {
  impl_->socket.set(zmq::sockopt::linger, 0);
  impl_->socket.set(zmq::sockopt::subscribe, "");
  impl_->socket.set(zmq::sockopt::rcvtimeo, static_cast<int>(timeout_s * 1000));
  impl_->socket.connect(address);
}

LiveSource::~LiveSource() = default;

bool LiveSource::next(OperatorSample& s) {
  for (int tries = 0; tries < 1000; ++tries) {
    zmq::message_t msg;
    if (!impl_->socket.recv(msg, zmq::recv_flags::none)) return false;  // nothing for timeout_s: ended
    if (parseSessionRow(msg.to_string(), s).empty()) return true;
    ++malformed_;
  }
  return false;
}

bool RecordedSession::next(OperatorSample& s) {
  if (i_ >= samples_.size()) return false;
  s = samples_[i_++];
  return true;
}

void RecordedSession::write(const std::filesystem::path& csv, const std::vector<OperatorSample>& samples) {
  std::ofstream out(csv);
  out << "t,speed,yaw,head_x,head_y,head_z,head_qw,head_qx,head_qy,head_qz,left_x,left_y,left_z,left_qw,left_qx,"
         "left_qy,left_qz,right_x,right_y,right_z,right_qw,right_qx,right_qy,right_qz,estop\n";
  auto writePose = [&](const Eigen::Isometry3d& X) {
    const Eigen::Quaterniond q(X.linear());
    out << fmt::format(",{},{},{},{},{},{},{}", X.translation().x(), X.translation().y(), X.translation().z(), q.w(),
                       q.x(), q.y(), q.z());
  };
  for (const auto& s : samples) {
    out << fmt::format("{},{},{}", s.t_s, s.user_speed_mps, s.user_yaw_rad);
    writePose(s.vr.V_T_head);
    writePose(s.vr.V_T_left);
    writePose(s.vr.V_T_right);
    out << "," << (s.emergency_stop ? 1 : 0) << "\n";
  }
}

}  // namespace telewalk::teleop
