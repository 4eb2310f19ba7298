// The view server's hand-over from the control loop: publish() never waits, the newest frame wins, and
// a streaming client receives it.
#include "io/view_server.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <string>
#include <thread>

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

}  // namespace
}  // namespace telewalk::io
