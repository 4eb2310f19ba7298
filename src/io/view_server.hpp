#pragma once
// The 3D view's server: serves the web page (src/apps/view), three.js and urdf-loader (its
// node_modules), the robot URDF, and a server-sent-event stream of ViewFrame at /events, from a
// background thread (cpp-httplib). publish() is the only call a control loop makes: it never blocks
// and never allocates (it copies into a preallocated frame, or drops the frame if the server thread
// holds the lock at that instant). GET /events?frames=N closes the stream after N frames (tests).
// Besides the stream:
//   GET  /replay?from=I&count=N  frames I..I+N-1 of a replay (setReplay), so that each browser keeps
//                                its own timeline (play, pause, scrub) instead of joining a shared one
//   GET  /time                   the server's system clock [s] (the page estimates its clock offset)
//   POST /estop                  body {"estop": true}: latches estopRequested(), which the runtime turns
//                                into the same emergency stop as the link's
//   POST /report?K=V&...         the page's own measurements (head-to-frame latency, eye fps), kept
//                                for the run summary (pageReport())
// Anything else malformed gets a 400 with a one-line reason.
#include <array>
#include <cmath>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "io/view_requests.hpp"

namespace telewalk::io {

/// One snapshot for the view. Angles in rad, positions in m, world frame W (z up).
struct ViewFrame {
  static constexpr int kMaxJoints = 64;
  static constexpr int kMaxFootsteps = 64;
  struct Footstep {
    double x = 0, y = 0, yaw = 0;
    int side = 0;  ///< 0 left, 1 right
  };
  double t = 0;
  std::array<double, 6> base{};  ///< x y z roll pitch yaw, R = Rz(yaw) Ry(pitch) Rx(roll)
  int n_joints = 0;              ///< in the order of ViewServerOptions::joint_names
  std::array<double, kMaxJoints> joints{};
  std::array<double, 3> com_measured{}, com_desired{};
  std::array<double, 2> dcm_measured{}, dcm_desired{}, zmp_measured{}, zmp_desired{};
  std::array<double, 3> left_foot{}, right_foot{};  ///< sole origins
  std::array<double, 2> feet_yaw{};                 ///< left, right
  std::array<int, 2> contact{};                     ///< left, right: 1 in contact
  std::array<double, 6> left_hand{}, right_hand{}, left_hand_target{}, right_hand_target{};  ///< x y z r p y
  int n_footsteps = 0;  ///< planned footsteps
  std::array<Footstep, kMaxFootsteps> footsteps{};
  std::array<double, 3> command{};  ///< operator command (e.g. vx, vy, yaw rate); NaN if none
  double qp_solve_time_s = 0;
  int qp_status = 0;
  /// Footsteps executed: where each sole landed (ground truth), oldest first; the last kMaxFootsteps.
  int n_executed = 0;
  std::array<Footstep, kMaxFootsteps> executed{};
  /// The operator's command this cycle used: its sequence and its operator send time [s, system
  /// clock] echoed (0: none), so that a page measures head command -> drawn frame.
  std::uint64_t command_sequence = 0;
  double command_sent_s = 0;
  double published_s = 0;  ///< system clock [s] when the loop published the frame (0: replay)
  int safety = -1;         ///< io::RobotSafety of a teleoperated robot (0 ok ... 3 fallen); -1: no link
  std::array<long, 3> link{};  ///< received, accepted, dropped commands
  std::array<double, 3> neck{};  ///< measured neck pitch, roll, yaw [rad] (NaN: no neck joints)
};

struct ViewServerOptions {
  std::string host = "127.0.0.1";
  int port = 0;                      ///< 0: any free port (see ViewServer::port())
  std::filesystem::path web_root;    ///< holds index.html, view.js and node_modules/
  std::filesystem::path urdf;        ///< served as /robot.urdf
  std::vector<std::string> joint_names;
  std::string mode = "live";         ///< "live" or "replay", shown in the panel
  std::string solver;                ///< shown in the panel
  /// URDF links the operator page renders the robot's eyes from (one: mono, two: stereo, left first).
  std::vector<std::string> eye_frames = {"head"};
  /// Sole rectangles (the robot description's [contact]), each in its sole frame: [back, front], [right, left].
  std::array<double, 2> sole_x{-0.068, 0.131}, sole_y{-0.045, 0.053};              ///< left foot
  std::array<double, 2> right_sole_x{-0.068, 0.131}, right_sole_y{-0.053, 0.045};  ///< right foot
  /// Frames the robot TOML declares as offsets from a URDF link (not in the URDF the page loads): the
  /// page attaches each to its link, so eye frames and soles declared that way are drawn where they are.
  struct AddedFrame {
    std::string name, link;
    std::array<double, 3> xyz{};        ///< m, in the link's frame
    std::array<double, 4> quat_xyzw{0, 0, 0, 1};
  };
  std::vector<AddedFrame> added_frames;
};

/// JSON of one frame, as sent on /events (joint names are in /info.json).
/// With footsteps = false the planned and executed footsteps are left out (a replay sends them once).
std::string viewFrameJson(const ViewFrame& f, bool footsteps = true);

class ViewServer {
 public:
  /// Binds and starts the server thread; throws std::runtime_error if the port cannot be bound or
  /// web_root has no index.html.
  explicit ViewServer(ViewServerOptions options);
  ~ViewServer();
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  int port() const { return port_; }
  /// Open /events streams at most: one more is answered 503 at once. Each stream holds one of the
  /// kPoolThreads for as long as it lives, so the cap keeps kPoolThreads - kMaxEventStreams threads for
  /// short requests: /info.json, the page's files and POST /estop are answered whatever the streams
  /// (40 idle streams took all 32 threads and the e-stop went unanswered).
  static constexpr int kPoolThreads = 32;
  static constexpr int kMaxEventStreams = 8;
  int eventStreams() const { return event_streams_.load(); }
  /// Wait-free and allocation-free, no system call: the frame goes into a triple buffer that the
  /// server's threads read on their own clock (50 Hz), so a connected browser never makes the
  /// control loop wait or wake anyone. Always true (kept for callers that count drops).
  bool publish(const ViewFrame& frame) noexcept;
  /// Frames sent to all clients so far.
  std::uint64_t framesSent() const { return frames_sent_.load(); }
  /// A replay's frames, served by index on /replay; before any client asks (not thread-safe with it).
  void setReplay(std::vector<ViewFrame> frames);
  /// A POST /estop was accepted (latched). One atomic load: safe in the control loop.
  bool estopRequested() const noexcept { return estop_requested_.load(std::memory_order_relaxed); }
  /// The last /report a page posted (copied under a lock: not for the control loop).
  ViewPageReport pageReport() const;
  void stop();

 private:
  struct Impl;
  ViewServerOptions options_;
  std::unique_ptr<Impl> impl_;
  int port_ = 0;
  // Triple buffer: the loop writes slots_[back_] and swaps it with the middle; the readers (under
  // reader_mutex_, which the loop never takes) swap the middle with their front when it is fresh.
  static constexpr unsigned kFresh = 4;
  ViewFrame slots_[3];
  unsigned back_ = 0, front_ = 2;
  std::atomic<unsigned> middle_{1};
  std::mutex reader_mutex_;
  ViewFrame latest_;          // the readers' copy of the newest frame, under reader_mutex_
  std::uint64_t seq_ = 0;     // frames taken from the buffer, under reader_mutex_
  /// Takes a fresh frame from the triple buffer, if any; under reader_mutex_.
  void takeFresh();
  std::atomic<bool> stopping_{false};
  std::atomic<bool> estop_requested_{false};
  std::vector<ViewFrame> replay_;
  mutable std::mutex report_mutex_;
  ViewPageReport report_;
  std::atomic<std::uint64_t> frames_sent_{0};
  std::atomic<int> event_streams_{0};  // open /events streams (each holds a pool thread while it lives)
  std::thread thread_;
};

}  // namespace telewalk::io
