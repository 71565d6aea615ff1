// The CPU plan: the haptic thread alone on one CPU, every other thread on the rest.
#include <gtest/gtest.h>

#include <thread>

#include "rt/cpu_plan.h"
#include "rt/haptic_loop.h"
#include "rt/thread_usage.h"
#include "scene/error.h"

namespace microsim {
namespace {

TEST(CpuPlan, AutoGivesTheHighestCpuToTheHapticThread) {
  const CpuPlan p = planCpus("auto", {0, 1, 2, 3});
  EXPECT_EQ(p.haptic_cpu, 3);
  EXPECT_EQ(p.others, (std::vector<int>{0, 1, 2}));
  const CpuPlan two = planCpus("auto", {4, 5});
  EXPECT_EQ(two.haptic_cpu, -1) << "two CPUs: rendering would lose half of them, for no gain measured";
  EXPECT_TRUE(two.others.empty());
  const CpuPlan named = planCpus("5", {4, 5});
  EXPECT_EQ(named.haptic_cpu, 5) << "asked for by number, it is pinned whatever the count";
  EXPECT_EQ(named.others, (std::vector<int>{4}));
  const CpuPlan off = planCpus("off", {0, 1});
  EXPECT_EQ(off.haptic_cpu, -1);
  EXPECT_TRUE(off.others.empty());
  const CpuPlan chosen = planCpus("0", {0, 1, 2});
  EXPECT_EQ(chosen.haptic_cpu, 0);
  EXPECT_EQ(chosen.others, (std::vector<int>{1, 2}));
}

TEST(CpuPlan, ABadSpecNamesTheOption) {
  for (const char* bad : {"", "two", "1x", "-1"}) {
    try {
      planCpus(bad, {0, 1});
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--haptic-cpu"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(planCpus("7", {0, 1}), InputError) << "a CPU the process may not use";
}

TEST(CpuPlan, ThreadsStartedWhileConfinedStayOffTheHapticCpu) {
  const std::vector<int> allowed = allowedCpus();
  if (allowed.size() < 2) GTEST_SKIP() << "needs two CPUs";
  const CpuPlan plan = planCpus(std::to_string(allowed.back()), allowed);
  std::vector<int> child;
  {
    const ConfineToOthers guard(plan);
    ASSERT_TRUE(guard.confined());
    EXPECT_EQ(allowedCpus(), plan.others);
    std::thread t([&] { child = allowedCpus(); });  // a render or llvmpipe thread
    t.join();
  }
  EXPECT_EQ(child, plan.others);
  EXPECT_EQ(allowedCpus(), allowed) << "the guard puts the old mask back";
}

TEST(CpuPlan, TheBareLoopRunsPinnedAndReportsItsUsage) {
  const std::vector<int> allowed = allowedCpus();
  if (allowed.size() < 2) GTEST_SKIP() << "needs two CPUs";
  RealtimeSettings rt;
  rt.enable = true;
  rt.lock_memory = false;
  rt.cpu = allowed.back();
  BareLoopInfo info;
  const Histogram h = runBareLoop(0.05, 1000000, 0, rt, &info);
  EXPECT_TRUE(info.realtime.pinned) << info.realtime.warning;
  EXPECT_GT(h.count(), 20u);
  // Every sleeping period wait is a voluntary switch.
  EXPECT_GT(info.usage.voluntary_switches, 20);
  // The loop allocates nothing once started: it may fault while its stack and the
  // histogram's pages are first touched, but not on every period.
  EXPECT_LT(info.usage.minor_faults, int64_t(h.count()));
}

}  // namespace
}  // namespace microsim
