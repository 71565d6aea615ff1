// The field's thread (rt/field_loop.h): fed through the scene buffer while it runs (as
// the haptic thread feeds it), it ends where a field fed the same records in order on
// one thread does. Also built under ThreadSanitizer.
#include <gtest/gtest.h>

#include <thread>

#include "rt/field_loop.h"
#include "scene/volume.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

TEST(FieldLoop, FollowsTheRecordsWhileTheyComeAndEndsWhereOneThreadWould) {
  // Brain below z = 40 mm, with a vessel along x at z = 30.
  const Llo start = test::labelPhantom([](glm::dvec3 p) -> uint8_t {
    if (p.z >= 40.0) return 0;
    if (std::abs(p.y - 32.0) < 1.5 && std::abs(p.z - 30.0) < 1.5) return kLabelVessel;
    return kLabelBrain;
  });
  const TissueTable tissues;
  FieldConfig cfg;
  cfg.tools[1] = {1.5, 3.0, 0.0};
  SceneBuffer buffer;
  FieldLoop loop(buffer, start, tissues, cfg, 1024);
  OperatingField alone(start, tissues, cfg, 1024);
  std::vector<CutRecord> sent;
  uint64_t tick = 0;
  uint32_t seq = 0;
  const auto send = [&](CutRecord r) {
    r.tick = tick;
    r.time_ns = int64_t(tick) * 1000000;
    if (r.kind == CutRecord::kField) {
      r.sequence = seq;
      ASSERT_TRUE(buffer.publishFieldFromHaptic(r));
    } else {
      r.sequence = seq++;
      ASSERT_TRUE(buffer.publishEditFromHaptic(r));
    }
    sent.push_back(r);
  };
  loop.start();
  for (int k = 0; k < 600; ++k, ++tick) {
    if (k < 60) {
      CutRecord c;
      c.law = CutRecord::kRemoveAll;
      c.centre_mm[0] = 32.0f;
      c.centre_mm[1] = 32.0f;
      c.centre_mm[2] = float(44.0 - 0.25 * k);  // down through the vessel
      c.radius_mm = 3.0f;
      send(c);
    }
    if (k % 20 == 0) {
      CutRecord f;
      f.kind = CutRecord::kField;
      f.tool = k > 400 ? 1 : 0;  // the aspirator at the end
      f.law = k > 400 ? kFieldSwitchOn : 0;
      f.centre_mm[0] = 32.0f;
      f.centre_mm[1] = 32.0f;
      f.centre_mm[2] = 31.0f;
      send(f);
    }
    CutRecord drop;
    while (buffer.consumeEditFromRender(drop)) {
    }
    if (k % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  loop.stop();
  for (const CutRecord& r : sent) alone.apply(r);
  EXPECT_EQ(loop.records(), sent.size());
  EXPECT_EQ(buffer.fieldLost(), 0u);
  EXPECT_GT(loop.field().metrics().blood_loss_ml, 0.0);
  EXPECT_EQ(loop.field().checksum(), alone.checksum());
  EXPECT_EQ(loop.field().metrics().steps, 30u);
}

}  // namespace
}  // namespace microsim
