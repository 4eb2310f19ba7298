// The view server's hand-over from the control loop: publish() never waits, the newest frame wins, and
// a streaming client receives it.
#include "io/view_server.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

// Last: it pulls in <resolv.h>, whose _res macro breaks Eigen headers parsed after it.
#include <httplib.h>

namespace telewalk::io {
namespace {

TEST(ViewServer, AStreamingClientGetsTheNewestFrame) {
  ViewServerOptions o;
  o.web_root = TELEWALK_SOURCE_DIR "/src/apps/view";
  o.urdf = TELEWALK_SOURCE_DIR "/models/icub/icub.urdf";
  ViewServer server(o);
  ViewFrame f;
  // Many frames before anyone reads: the triple buffer keeps the newest only, and never blocks.
  for (int k = 0; k < 1000; ++k) {
    f.t = 0.01 * k;
    EXPECT_TRUE(server.publish(f));
  }
  std::string received;
  std::atomic<bool> stop{false};
  std::thread client([&] {
    httplib::Client cli("127.0.0.1", server.port());
    cli.set_read_timeout(3, 0);
    cli.Get("/events?frames=1", [&](const char* data, size_t n) {
      received.append(data, n);
      return !stop.load() && received.find("\"t\":") == std::string::npos;
    });
  });
  client.join();
  ASSERT_NE(received.find("data: "), std::string::npos) << received;
  EXPECT_NE(received.find("\"t\":9.99"), std::string::npos) << received.substr(0, 300);
  EXPECT_GE(server.framesSent(), 1u);
}

ViewServerOptions testOptions() {
  ViewServerOptions o;
  o.web_root = TELEWALK_SOURCE_DIR "/src/apps/view";
  o.urdf = TELEWALK_SOURCE_DIR "/models/icub/icub.urdf";
  return o;
}

TEST(ViewServer, AReplayAnswersAnEstopWithConflictNotWithSuccess) {
  // Issue 28: a replay answered 200 {"estop":true} though it drives no robot.
  ViewServerOptions o = testOptions();
  o.mode = "replay walk.mat (icub-2.5-telewalk)";
  ViewServer server(o);
  httplib::Client cli("127.0.0.1", server.port());
  const auto r = cli.Post("/estop", "{\"estop\": true}", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 409);
  EXPECT_NE(r->body.find("nothing to stop"), std::string::npos) << r->body;
  EXPECT_FALSE(server.estopRequested());
}

TEST(ViewServer, EstopPostLatchesOnlyOnTheExactBody) {
  ViewServer server(testOptions());
  httplib::Client cli("127.0.0.1", server.port());
  for (const char* garbage : {"", "estop", "{\"estop\": false}", "{\"estop\": 1}", "{\"estop\": true, \"x\": 1}",
                              "\x01\x02\xff{{{", "{\"estop\":true}}"}) {
    const auto r = cli.Post("/estop", garbage, "application/json");
    ASSERT_TRUE(r) << garbage;
    EXPECT_EQ(r->status, 400) << garbage;
    EXPECT_NE(r->body.find("expected the body"), std::string::npos) << r->body;
    EXPECT_FALSE(server.estopRequested()) << garbage;
  }
  // Too large: refused before the handler (cpp-httplib's payload limit), still no stop.
  const auto big = cli.Post("/estop", std::string(100000, ' ') + "{\"estop\": true}", "application/json");
  ASSERT_TRUE(big);
  EXPECT_EQ(big->status, 413);
  EXPECT_FALSE(server.estopRequested());
  const auto get = cli.Get("/estop");  // a GET never stops the robot
  ASSERT_TRUE(get);
  EXPECT_NE(get->status, 200);
  EXPECT_FALSE(server.estopRequested());
  const auto ok = cli.Post("/estop", " { \"estop\" : true }\n", "application/json");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  EXPECT_TRUE(server.estopRequested());
  EXPECT_TRUE(server.estopRequested());  // latched
}

TEST(ViewServer, MalformedRequestsGetAnErrorAndTheServerStaysUp) {
  ViewServer server(testOptions());
  for (const std::string& raw : {std::string("GARBAGE\r\n\r\n"), std::string("GET\r\n\r\n"),
                                std::string("POST /estop HTTP/1.1\r\nContent-Length: -5\r\n\r\n"),
                                std::string("POST /estop HTTP/1.1\r\nContent-Length: 99999999999999999999\r\n\r\n"),
                                std::string(8000, 'A') + "\r\n\r\n", std::string("\0\0\0\xff\r\n\r\n", 8)}) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    ASSERT_GE(fd, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(server.port()));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    ASSERT_EQ(::send(fd, raw.data(), raw.size(), MSG_NOSIGNAL), static_cast<ssize_t>(raw.size()));
    timeval tv{1, 0};  // a request whose body never comes gets no reply: the server waits for it
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    char buf[256] = {};
    const ssize_t n = ::recv(fd, buf, sizeof buf - 1, 0);
    ::close(fd);
    // A 4xx status line, or the connection closed without one; never a 2xx.
    if (n > 0) {
      const std::string reply(buf, static_cast<std::size_t>(n));
      EXPECT_EQ(reply.rfind("HTTP/1.1 4", 0), 0u) << reply;
    }
  }
  EXPECT_FALSE(server.estopRequested());
  httplib::Client cli("127.0.0.1", server.port());
  const auto r = cli.Get("/time");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_NE(r->body.find("\"t\":"), std::string::npos);
}

TEST(ViewServer, ReplayServesFrameRangesByIndex) {
  ViewServer server(testOptions());
  httplib::Client cli("127.0.0.1", server.port());
  const auto none = cli.Get("/replay?from=0");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 400);  // a live server has no replay
  std::vector<ViewFrame> frames(1200);
  for (std::size_t k = 0; k < frames.size(); ++k) frames[k].t = 0.25 * static_cast<double>(k);
  frames[0].n_footsteps = 2;
  frames[0].footsteps[1] = {0.5, -0.1, 0.0, 1};
  server.setReplay(frames);
  const auto r = cli.Get("/replay?from=1000&count=3");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->body.rfind("{\"total\":1200,\"from\":1000,", 0), 0u) << r->body.substr(0, 80);
  EXPECT_NE(r->body.find("\"t\":250,"), std::string::npos);
  EXPECT_NE(r->body.find("\"t\":250.5,"), std::string::npos);
  EXPECT_EQ(r->body.find("\"t\":250.75,"), std::string::npos);  // count honoured
  EXPECT_NE(r->body.find("[0.5,-0.1,0,1]"), std::string::npos);  // the footsteps, once per response
  const auto all = cli.Get("/replay?from=0&count=100000");
  ASSERT_TRUE(all);
  std::size_t n = 0;
  for (std::size_t p = all->body.find("{\"t\":"); p != std::string::npos; p = all->body.find("{\"t\":", p + 1)) ++n;
  EXPECT_EQ(n, 500u);  // responses are bounded
  for (const char* bad : {"/replay?from=1200", "/replay?from=-1", "/replay?from=abc", "/replay?count=0", "/replay?from=1e400"}) {
    const auto b = cli.Get(bad);
    ASSERT_TRUE(b) << bad;
    EXPECT_EQ(b->status, 400) << bad;
    EXPECT_NE(b->body.find("\"error\""), std::string::npos) << b->body;
  }
}

TEST(ViewServer, PageReportsAreValidated) {
  ViewServer server(testOptions());
  httplib::Client cli("127.0.0.1", server.port());
  for (const char* bad : {"/report", "/report?latency_p50_ms=nan", "/report?latency_p50_ms=-1", "/report?eye_fps=1x",
                          "/report?latency_samples=2.5", "/report?what=1", "/report?latency_p99_ms=inf"}) {
    const auto r = cli.Post(bad, "", "text/plain");
    ASSERT_TRUE(r) << bad;
    EXPECT_EQ(r->status, 400) << bad;
  }
  EXPECT_EQ(server.pageReport().reports, 0);
  const auto ok = cli.Post("/report?latency_p50_ms=41.5&latency_p99_ms=80&latency_samples=120&eye_fps=55.5", "", "text/plain");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  const ViewPageReport rep = server.pageReport();
  EXPECT_EQ(rep.reports, 1);
  EXPECT_DOUBLE_EQ(rep.latency_p50_ms, 41.5);
  EXPECT_DOUBLE_EQ(rep.latency_p99_ms, 80);
  EXPECT_EQ(rep.latency_samples, 120);
  EXPECT_DOUBLE_EQ(rep.eye_fps, 55.5);
}

TEST(ViewServer, FrameJsonCarriesTheEchoAndTheExecutedSteps) {
  ViewFrame f;
  f.command_sequence = 42;
  f.command_sent_s = 1765890000.123456;
  f.safety = 2;
  f.n_executed = 1;
  f.executed[0] = {0.25, 0.05, 0.1, 0};
  const std::string j = viewFrameJson(f);
  EXPECT_NE(j.find("\"cmd_seq\":42"), std::string::npos) << j;
  EXPECT_NE(j.find("\"cmd_sent_s\":1765890000.123456"), std::string::npos) << j;
  EXPECT_NE(j.find("\"safety\":2"), std::string::npos);
  EXPECT_NE(j.find("\"executed\":[[0.25,0.05,0.1,0]]"), std::string::npos) << j;
  EXPECT_EQ(viewFrameJson(f, false).find("executed"), std::string::npos);
}

TEST(ViewServer, IdleStreamsAreCappedAndShortRequestsAndTheEstopAreAnswered) {
  // Issue 23: 40 idle GET /events streams took the whole pool; /info.json and POST /estop went unanswered.
  ViewServer server(testOptions());
  std::vector<int> sockets;
  for (int k = 0; k < 40; ++k) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(server.port()));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    const std::string req = "GET /events HTTP/1.1\r\nHost: x\r\n\r\n";  // and never read
    ASSERT_EQ(::send(fd, req.data(), req.size(), 0), static_cast<ssize_t>(req.size()));
    sockets.push_back(fd);
  }
  for (int k = 0; k < 1000 && server.eventStreams() < ViewServer::kMaxEventStreams; ++k)  // up to 10 s
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(server.eventStreams(), ViewServer::kMaxEventStreams);
  httplib::Client cli("127.0.0.1", server.port());
  cli.set_read_timeout(3, 0);
  cli.set_connection_timeout(3, 0);
  const auto info = cli.Get("/info.json");
  ASSERT_TRUE(info) << "no answer to /info.json";
  EXPECT_EQ(info->status, 200);
  const auto stop = cli.Post("/estop", "{\"estop\": true}", "application/json");
  ASSERT_TRUE(stop) << "no answer to POST /estop";
  EXPECT_EQ(stop->status, 200);
  EXPECT_TRUE(server.estopRequested());
  const auto more = cli.Get("/events");  // one stream too many: refused at once
  ASSERT_TRUE(more);
  EXPECT_EQ(more->status, 503);
  for (int fd : sockets) ::close(fd);
  for (int k = 0; k < 1000 && server.eventStreams() > 0; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(server.eventStreams(), 0) << "closed streams keep their slots";
}

}  // namespace
}  // namespace telewalk::io
