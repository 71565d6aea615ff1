#include "tests/gl_test_support.h"

#include "rt/sim/view_setup.h"

#include <filesystem>
#include <set>

namespace microsim::test {

GlContext& glContext() {
  static std::unique_ptr<GlContext> ctx = GlContext::createHeadless();
  ctx->makeCurrent();  // another context (a simulator's) may have been current
  return *ctx;
}

std::string artifactDir() {
  const char* env = std::getenv("MICROSIM_TEST_ARTIFACTS");
  std::string d = env ? env : (std::filesystem::temp_directory_path() / "microsim-test-artifacts").string();
  std::filesystem::create_directories(d);
  return d;
}

void expectSimilar(const Image& actual, const Image& expected, double min_db, const std::string& name) {
  ASSERT_EQ(actual.width, expected.width);
  ASSERT_EQ(actual.height, expected.height);
  const double db = psnr(actual, expected);
  if (db >= min_db) return;
  const std::string base = artifactDir() + "/" + name;
  writePng(base + "_actual.png", actual);
  writePng(base + "_expected.png", expected);
  writePng(base + "_diff.png", diffImage(actual, expected));
  ADD_FAILURE() << name << ": PSNR " << db << " dB < " << min_db << " dB; pictures in " << base << "_*.png";
}

void expectSlotsHoldTheirBricks(const Llo& llo, const BrickAtlas& atlas) {
  const int se = atlas.slotEdge();
  const size_t sv = size_t(se) * size_t(se) * size_t(se);
  std::vector<uint8_t> want_s(sv), want_l(sv), got_s(sv), got_l(sv);
  std::set<uint32_t> slots;
  glPixelStorei(GL_PACK_ALIGNMENT, 1);  // slot rows are slotEdge() bytes
  for (uint32_t i = 0; i < llo.nodeSlots(); ++i) {
    const LloNode& n = llo.node(i);
    if (n.kind != NodeKind::kBrick) continue;
    ASSERT_NE(atlas.slotOf(n.brick), BrickAtlas::kNoSlot) << "node " << i;
    ASSERT_TRUE(slots.insert(atlas.slotOf(n.brick)).second) << "two bricks share slot " << atlas.slotOf(n.brick);
    llo.copyBoxClamped(llo.nodeOrigin(n) - atlas.border(), glm::ivec3(se), want_s.data(), want_l.data());
    const glm::ivec3 at = atlas.brickCell(n.brick) * se;
    glGetTextureSubImage(atlas.samples(), 0, at.x, at.y, at.z, se, se, se, GL_RED, GL_UNSIGNED_BYTE, GLsizei(sv),
                         got_s.data());
    glGetTextureSubImage(atlas.labels(), 0, at.x, at.y, at.z, se, se, se, GL_RED_INTEGER, GL_UNSIGNED_BYTE, GLsizei(sv),
                         got_l.data());
    ASSERT_EQ(got_s, want_s) << "samples of the brick at node " << i;
    ASSERT_EQ(got_l, want_l) << "labels of the brick at node " << i;
  }
}

Camera orbitView(const Llo& llo, const std::string& projection, double az, double el, double dist_mm, int size,
                 double fov_deg) {
  ViewArgs a;
  a.projection = projection;
  a.azimuth_deg = az;
  a.elevation_deg = el;
  a.distance_mm = dist_mm;
  a.fov_deg = fov_deg;
  a.size = std::to_string(size) + "x" + std::to_string(size);
  return makeCamera(a, llo.meta());
}

}  // namespace microsim::test
