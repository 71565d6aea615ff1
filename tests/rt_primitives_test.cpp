#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <thread>

#include "rt/blackbox.h"
#include "rt/edit_ledger.h"
#include "rt/histogram.h"
#include "devices/lockfree/latest_value.h"
#include "rt/periodic.h"
#include "devices/lockfree/spsc_ring.h"
#include "rt/scene_buffer.h"

namespace microsim {
namespace {

// The render side's ledger of the edit stream: a gap in the sequence numbers is as many
// edits lost, a record its copy could not hold is one more; resets and records in order
// lose nothing.
TEST(EditLedger, CountsGapsAndRecordsThatDidNotFit) {
  EditLedger l;
  CutRecord r;
  for (uint32_t seq : {0u, 1u, 2u}) {
    r.sequence = seq;
    l.onRecord(r, EditStatus::kOk);
  }
  EXPECT_EQ(l.lost(), 0u);
  r.sequence = 5;  // 3 and 4 never came
  l.onRecord(r, EditStatus::kOk);
  EXPECT_EQ(l.gaps(), 2u);
  r.sequence = 6;
  l.onRecord(r, EditStatus::kBrickPoolFull);
  r.sequence = 7;
  l.onRecord(r, EditStatus::kNodePoolFull);
  r.sequence = 8;
  l.onRecord(r, EditStatus::kWhite);  // nothing there to cut: not a loss
  EXPECT_EQ(l.failed(), 2u);
  EXPECT_EQ(l.lost(), 4u);
  r.sequence = 3;  // a late or repeated number does not undo a gap, nor count twice
  l.onRecord(r, EditStatus::kOk);
  EXPECT_EQ(l.lost(), 4u);
}

TEST(SpscRing, KeepsOrderAndRefusesWhenFull) {
  SpscRing<int> r(3);
  EXPECT_TRUE(r.tryPush(1));
  EXPECT_TRUE(r.tryPush(2));
  EXPECT_TRUE(r.tryPush(3));
  EXPECT_FALSE(r.tryPush(4));
  EXPECT_EQ(r.freeSlots(), 0u);
  int v = 0;
  ASSERT_TRUE(r.tryPop(v));
  EXPECT_EQ(v, 1);
  EXPECT_TRUE(r.tryPush(4));
  for (int want : {2, 3, 4}) {
    ASSERT_TRUE(r.tryPop(v));
    EXPECT_EQ(v, want);
  }
  EXPECT_FALSE(r.tryPop(v));
}

TEST(SpscRing, TwoThreadsLoseNothing) {
  struct Item {
    uint64_t seq, check;
  };
  SpscRing<Item> r(1024);
  constexpr uint64_t kN = 2000000;
  std::thread producer([&] {
    for (uint64_t i = 0; i < kN;)
      if (r.tryPush({i, ~i})) ++i;
  });
  uint64_t next = 0;
  while (next < kN) {
    Item it;
    if (!r.tryPop(it)) continue;
    ASSERT_EQ(it.seq, next);
    ASSERT_EQ(it.check, ~next);
    ++next;
  }
  producer.join();
}

TEST(LatestValue, ReaderNeverSeesATornValue) {
  struct V {
    uint64_t a, b[6];
  };
  LatestValue<V> lv;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (uint64_t i = 1; i <= 1000000; ++i) {
      V v{i, {}};
      for (uint64_t& x : v.b) x = i * 3;
      lv.publish(v);
    }
    done = true;
  });
  uint64_t last = 0, fresh = 0;
  while (!done) {
    V v;
    if (lv.read(v)) ++fresh;
    for (uint64_t x : v.b) ASSERT_EQ(x, v.a * 3);
    ASSERT_GE(v.a, last);
    last = v.a;
  }
  writer.join();
  V v;
  lv.read(v);
  EXPECT_EQ(v.a, 1000000u);
  EXPECT_GT(fresh, 0u);
}

TEST(Histogram, QuantilesAndOverflow) {
  Histogram h(100);
  for (int i = 0; i < 99; ++i) h.add(10.2);
  h.add(5000.0);
  EXPECT_EQ(h.count(), 100u);
  EXPECT_EQ(h.quantile(0.5), 11.0);
  EXPECT_EQ(h.quantile(0.99), 11.0);
  EXPECT_EQ(h.quantile(1.0), 5000.0);
  EXPECT_EQ(h.countAbove(50), 1u);
}

// The progress line reads the haptic thread's period-error histogram while it is
// written: one writer, a reader on another thread (ThreadSanitizer checks the race).
TEST(Histogram, ReadsWhileOneThreadWrites) {
  Histogram h(1000);
  std::atomic<bool> done{false};
  double seen_p99 = 0.0;
  std::thread reader([&] {
    while (!done.load(std::memory_order_acquire)) {
      const double q = h.quantile(0.99);
      EXPECT_LE(q, 1001.0);
      seen_p99 = std::max(seen_p99, q);
    }
  });
  for (int i = 0; i < 200000; ++i) h.add(double(i % 100));
  done.store(true, std::memory_order_release);
  reader.join();
  EXPECT_EQ(h.count(), 200000u);
  EXPECT_EQ(h.quantile(0.99), 99.0);  // 0..99 µs, 2000 each: the 99th percentile's bin ends at 99
  EXPECT_LE(seen_p99, 99.0);
  const Histogram copy = h;  // a copy reads the same counts
  EXPECT_EQ(copy.count(), h.count());
  EXPECT_EQ(copy.quantile(0.5), h.quantile(0.5));
  EXPECT_EQ(copy.bin(42), 2000u);
}

// A clock the test drives: sleeping wakes `late_ns` after the asked time.
class FakeClock final : public ClockSource {
 public:
  int64_t now() noexcept override { return t; }
  void sleepUntil(int64_t until) noexcept override {
    ++sleeps;
    t = std::max(t, until + late_ns);
  }
  int64_t t = 1'000'000'000, late_ns = 0;
  int sleeps = 0;
};

TEST(PeriodicClock, KeepsAbsoluteDeadlinesAndReportsLateness) {
  FakeClock f;
  PeriodicClock c(1000000, 0, f);
  c.start(f.t);
  f.late_ns = 30000;  // every wake-up 30 µs late
  PeriodicClock::Tick prev = c.waitNext();
  EXPECT_EQ(prev.deadline_ns, 1'001'000'000);
  EXPECT_EQ(prev.woke_ns - prev.deadline_ns, 30000);
  for (int i = 0; i < 5; ++i) {
    const PeriodicClock::Tick t = c.waitNext();
    EXPECT_EQ(t.deadline_ns - prev.deadline_ns, 1000000);  // lateness does not accumulate
    EXPECT_EQ(t.dt_ns, 1000000);
    EXPECT_EQ(t.skipped, 0u);
    prev = t;
  }
  EXPECT_EQ(f.sleeps, 6);
}

TEST(PeriodicClock, SkipsAheadInsteadOfBursting) {
  FakeClock f;
  PeriodicClock c(1000000, 0, f);
  c.start(f.t);
  const PeriodicClock::Tick first = c.waitNext();
  f.t += 5'500'000;  // the tick's work took 5.5 ms
  const PeriodicClock::Tick t = c.waitNext();
  // The four deadlines more than a period past are skipped and counted; the fifth,
  // half a period past, runs at once (late) instead of waiting for the sixth.
  EXPECT_EQ(t.skipped, 4u);
  EXPECT_EQ(c.overruns(), 4u);
  EXPECT_EQ(t.deadline_ns, first.deadline_ns + 5 * 1000000);
  EXPECT_EQ(t.woke_ns - t.deadline_ns, 500000);
  // The next tick is a full period later, not immediately.
  const PeriodicClock::Tick u = c.waitNext();
  EXPECT_EQ(u.deadline_ns - t.deadline_ns, 1000000);
  EXPECT_EQ(u.skipped, 0u);
}

TEST(PeriodicClock, SpinsTheLastPartOfTheWait) {
  FakeClock f;
  struct Spy final : ClockSource {
    FakeClock& inner;
    int64_t slept_to = 0;
    explicit Spy(FakeClock& i) : inner(i) {}
    int64_t now() noexcept override { return inner.t += 1000; }  // each read costs 1 µs
    void sleepUntil(int64_t until) noexcept override {
      slept_to = until;
      inner.sleepUntil(until);
    }
  } spy(f);
  PeriodicClock s(1000000, 200000, spy);  // sleep to 200 µs before the deadline, then spin
  s.start(f.t);
  const PeriodicClock::Tick t = s.waitNext();
  EXPECT_EQ(spy.slept_to, t.deadline_ns - 200000);
  EXPECT_GE(t.woke_ns, t.deadline_ns);
  EXPECT_LT(t.woke_ns - t.deadline_ns, 2000);  // spun up to the deadline, not past it by much
}

TEST(PeriodicClock, SaysWhereALateTickLostItsTime) {
  // A sleep that returns 400 µs late is the sleep's fault.
  FakeClock f;
  PeriodicClock c(1000000, 0, f);
  c.start(f.t);
  f.late_ns = 400000;
  const PeriodicClock::Tick slept = c.waitNext();
  EXPECT_EQ(slept.sleep_late_ns, 400000);
  LateTicks late;
  late.count(slept.deadline_ns, slept.woke_ns, slept.sleep_late_ns, slept.max_spin_gap_ns);
  EXPECT_EQ(late.in_sleep, 1u);
  // A thread that wakes in time to spin but whose clock then jumps 600 µs between two
  // reads lost its CPU while running.
  struct Jumpy final : ClockSource {
    int64_t t = 1'000'000'000;
    int reads = 0;
    int64_t now() noexcept override { return t += (++reads == 3 ? 600000 : 1000); }
    void sleepUntil(int64_t until) noexcept override { t = std::max(t, until); }
  } jumpy;
  PeriodicClock s(1000000, 200000, jumpy);
  s.start(jumpy.t);
  const PeriodicClock::Tick spun = s.waitNext();
  EXPECT_EQ(spun.sleep_late_ns, 0);
  EXPECT_EQ(spun.max_spin_gap_ns, 600000);
  EXPECT_GT(spun.woke_ns - spun.deadline_ns, LateTicks::kLateNs);
  late.count(spun.deadline_ns, spun.woke_ns, spun.sleep_late_ns, spun.max_spin_gap_ns);
  EXPECT_EQ(late.in_spin, 1u);
  EXPECT_EQ(late.max_spin_gap_ns, 600000);
  // On time is not counted.
  late.count(0, 1000, 0, 1000);
  EXPECT_EQ(late.in_sleep + late.in_spin + late.other, 2u);
}

TEST(SpscRingDeathTest, ASecondProducerThreadAborts) {
  // Re-run the binary for the child rather than fork a process with threads (which
  // ThreadSanitizer refuses).
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  SpscRing<int, /*kCheckThreads=*/true> r(8);
  ASSERT_TRUE(r.tryPush(1));  // this thread is the producer now
  EXPECT_DEATH(
      {
        std::thread other([&] { (void)r.tryPush(2); });
        other.join();
      },
      "a second thread used the producer side");
}

TEST(BlackBox, FreezesOnRequestAndKeepsTheLastTicks) {
  BlackBox bb(8);
  for (uint64_t i = 0; i < 20; ++i) {
    bb.pollRequest();
    TickRecord r;
    r.tick = i;
    bb.record(r);
    if (i == 14) bb.requestDump();
  }
  ASSERT_TRUE(bb.frozen());
  std::vector<TickRecord> snap;
  ASSERT_TRUE(bb.takeSnapshot(snap));
  ASSERT_EQ(snap.size(), 8u);
  EXPECT_EQ(snap.front().tick, 7u);  // frozen at tick 15, before recording it
  EXPECT_EQ(snap.back().tick, 14u);
  EXPECT_FALSE(bb.frozen());
}

}  // namespace
}  // namespace microsim
