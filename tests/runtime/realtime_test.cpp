// Real-time settings: applied where permitted, refused with a reason otherwise, and undone.
#include "runtime/realtime.hpp"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <thread>

namespace telewalk::runtime {
namespace {

TEST(RealTime, InvalidRequestsAreRefusedWithAReason) {
  std::thread([] {
    RealTimeRequest r;
    r.fifo_priority = 0;
    r.cpu = CPU_SETSIZE + 5;
    r.lock_memory = false;
    const RealTimeReport rep = applyRealTime(r);
    ASSERT_EQ(rep.items.size(), 2u);
    EXPECT_FALSE(rep.allApplied());
    EXPECT_FALSE(rep.items[0].applied);
    EXPECT_EQ(rep.items[0].detail, "no such CPU");
    EXPECT_FALSE(rep.items[1].applied);
    EXPECT_EQ(rep.items[1].detail, "priority outside 1..99");
    EXPECT_NE(rep.summary().find("SCHED_FIFO 0 refused (priority outside 1..99)"), std::string::npos) << rep.summary();
  }).join();
}

TEST(RealTime, PinningAppliesToTheCallingThreadAndIsUndone) {
  std::thread([] {
    const std::vector<int> before = currentAffinity();
    ASSERT_FALSE(before.empty());
    RealTimeRequest r;
    r.cpu = before.back();
    r.fifo = true;  // applied as root or with CAP_SYS_NICE, else refused: both are reported
    r.lock_memory = false;
    const RealTimeReport rep = applyRealTime(r);
    ASSERT_EQ(rep.items.size(), 2u);
    EXPECT_TRUE(rep.items[0].applied) << rep.summary();
    EXPECT_EQ(currentAffinity(), std::vector<int>{before.back()});
    int policy = -1;
    sched_param p{};
    pthread_getschedparam(pthread_self(), &policy, &p);
    EXPECT_EQ(policy == SCHED_FIFO, rep.items[1].applied) << rep.summary();
    if (!rep.items[1].applied) {
      EXPECT_FALSE(rep.items[1].detail.empty());
    }
    revertRealTime(before);
    EXPECT_EQ(currentAffinity(), before);
    pthread_getschedparam(pthread_self(), &policy, &p);
    EXPECT_EQ(policy, SCHED_OTHER);
  }).join();
}

}  // namespace
}  // namespace telewalk::runtime
