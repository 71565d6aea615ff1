#include <gtest/gtest.h>

#include "render/dllo_player.h"
#include "rt/render_setup.h"
#include "scene/dllo_encode.h"
#include "tests/gl_test_support.h"

namespace microsim {
namespace {

TEST(DlloPlayback, EveryFrameLooksLikeItsOwnLlo) {
  test::glContext();
  const Volume4D v = makeBolusPhantom(64, 8);
  const LloParams p{8, 0.0, 0};
  const DlloSeries s = encode4d(v, p, 0);
  TransferFunction tf = TransferFunction::parse(
      R"({"intensity": [[0,0,0,0,0],[60,0.6,0.5,0.5,0.02],[120,0.9,0.8,0.8,0.1],[255,1,0.3,0.2,0.9]]})", "tf");
  ViewArgs a;
  a.size = "128x128";
  const Camera cam = makeCamera(a, s.first.meta());
  const double step = stepMm(a, s.first.meta());
  DlloPlayer player(s, tf);
  FrameTarget target(cam.width, cam.height);
  size_t full = 0;
  for (int k = 1; k <= s.frames(); ++k) {
    if (k > 1) {
      const StepStats st = player.step(false);
      EXPECT_GT(st.bytes_uploaded, 0u);
      full = std::max(full, st.bytes_uploaded);
    }
    ASSERT_EQ(player.frame(), k);
    player.draw(cam, step, target);
    const Image played = target.read();
    const Llo own = encodeLlo(v.frame(k - 1), p);
    OctantRenderer fresh(own);
    fresh.setTransferFunction(own, tf);
    fresh.draw(own, cam, {}, step, target);
    test::expectSimilar(played, target.read(), 35.0, "dllo_frame" + std::to_string(k));
  }
  // Each step uploaded far less than the whole volume.
  EXPECT_LT(full * 4, size_t(64 * 64 * 64 * 2));
  // Seeking back rebuilds from LLO1 and shows that frame again.
  player.seek(3);
  player.draw(cam, step, target);
  const Image again = target.read();
  const Llo own3 = encodeLlo(v.frame(2), p);
  OctantRenderer fresh3(own3);
  fresh3.setTransferFunction(own3, tf);
  fresh3.draw(own3, cam, {}, step, target);
  test::expectSimilar(again, target.read(), 35.0, "dllo_seek3");
  // Looping wraps to the first frame.
  player.seek(s.frames());
  player.step(true);
  EXPECT_EQ(player.frame(), 1);
}

}  // namespace
}  // namespace microsim
