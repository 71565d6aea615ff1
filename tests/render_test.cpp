#include <gtest/gtest.h>

#include <array>
#include <set>

#include "render/cell_table.h"
#include "render/dense_volume.h"
#include "render/octant_renderer.h"
#include "render/preintegration.h"
#include "render/reference_renderer.h"
#include "render/screen_region.h"
#include "rt/sim/scenario.h"
#include "rt/sim/view_setup.h"
#include "scene/cutting.h"
#include "scene/error.h"
#include "scene/llo_encode.h"
#include "scene/nifti_io.h"
#include "scene/phantom.h"
#include "scene/volume_source.h"
#include "tests/gl_test_support.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

constexpr double kMinPsnr = 35.0;

TransferFunction defaultTf() { return TransferFunction::load(std::string(MICROSIM_SOURCE_DIR) + "/config/tf/default.json"); }
TransferFunction opaqueTf() { return TransferFunction::load(std::string(MICROSIM_SOURCE_DIR) + "/config/tf/opaque.json"); }

Lighting coaxial() {
  Lighting l;
  l.on = true;
  return l;
}

Image renderNaive(const Llo& llo, const Camera& cam, const TransferFunction& tf, double step, const Lighting& light,
                  Classification cl = Classification::kPost) {
  test::glContext();
  NaiveRenderer r(llo);
  r.setTransferFunction(tf);
  r.setLighting(light);
  r.setClassification(cl);
  FrameTarget target(cam.width, cam.height);
  r.draw(cam, {}, step, target);
  return target.read();
}

// Both kinds of atlas proxy over both atlas layouts, and the dense renderer; regions
// (and the dense renderer's ray-bound blocks) of 16 voxels, so that the 64^3 phantom has
// 64 of them.
struct Variant {
  Proxies proxies = Proxies::kRegions;
  AtlasBorders borders = AtlasBorders::kCopied;
};
constexpr Variant kVariants[] = {{Proxies::kRegions, AtlasBorders::kCopied},
                                 {Proxies::kLeaves, AtlasBorders::kCopied},
                                 {Proxies::kRegions, AtlasBorders::kNone},
                                 {Proxies::kLeaves, AtlasBorders::kNone},
                                 {Proxies::kDense, AtlasBorders::kCopied}};
constexpr AtlasBorders kBothBorders[] = {AtlasBorders::kCopied, AtlasBorders::kNone};
std::string name(AtlasBorders b) { return b == AtlasBorders::kNone ? "_borderless" : ""; }
std::string name(Variant v) {
  if (v.proxies == Proxies::kDense) return "_dense";
  return (v.proxies == Proxies::kLeaves ? "_leaves" : "_regions") + name(v.borders);
}

// The reference's pictures for both gradient stencils (render/lighting.h): the dense
// renderer's and the atlas kinds'; unlit they are the same picture.
struct Reference {
  Image central, tetrahedral;
  const Image& operator()(Variant v) const { return v.proxies == Proxies::kDense ? central : tetrahedral; }
};
Reference reference(const ReferenceRenderer& ref, const Camera& cam, const TransferFunction& tf, double step,
                    const Lighting& light, const std::vector<Instrument>& inst = {}) {
  Reference r{ref.render(cam, tf, inst, step, light), {}};
  r.tetrahedral = light.on ? ref.render(cam, tf, inst, step, light, Classification::kPost, GradientStencil::kTetrahedral)
                           : r.central;
  return r;
}

// The variants classify each sample, as the reference does by default; the dense
// renderer's own default, pre-integration, has tests of its own below.
Image renderGl(const Llo& llo, const Camera& cam, const TransferFunction& tf, double step,
               const std::vector<Instrument>& inst = {}, Variant v = {}, int region_edge = 16,
               const Lighting& light = {}, Classification cl = Classification::kPost) {
  test::glContext();
  OctantRenderer r(llo, v.proxies, region_edge, v.borders);
  r.setTransferFunction(llo, tf);
  r.setLighting(light);
  if (v.proxies == Proxies::kDense) r.setClassification(cl);
  FrameTarget target(cam.width, cam.height);
  r.draw(llo, cam, inst, step, target);
  return target.read();
}

// A cut sphere at (x, y, z) [mm], radius [mm].
CutRecord sphere(float x, float y, float z, float radius_mm) {
  CutRecord c;
  c.centre_mm[0] = x;
  c.centre_mm[1] = y;
  c.centre_mm[2] = z;
  c.radius_mm = radius_mm;
  return c;
}

Camera view(const Llo& llo, const std::string& proj, double az, double el, double dist = 0.0, int size = 128) {
  return test::orbitView(llo, proj, az, el, dist, size);
}

class PhantomRender : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    llo_ = new Llo(encodeLlo(makeCraniotomyPhantom(64), {8, 4.0, 0}, nullptr, 4096, 1024));
  }
  static void TearDownTestSuite() { delete llo_; }
  static Llo* llo_;
};
Llo* PhantomRender::llo_ = nullptr;

TEST_F(PhantomRender, ParallelViewsOfAllEightClassesMatchTheReference) {
  const TransferFunction tf = defaultTf();
  const double step = stepMm({}, llo_->meta());
  ReferenceRenderer ref(*llo_);
  int classes = 0;
  for (int c = 0; c < 8; ++c) {
    // A direction in the octant of class c: the eye sits on the opposite side.
    const glm::dvec3 d((c & 1) ? 1 : -1, (c & 2) ? 1 : -1, (c & 4) ? 0.8 : -0.8);
    const double az = glm::degrees(std::atan2(-d.y, -d.x)), el = glm::degrees(std::asin(-d.z / glm::length(d)));
    const Camera cam = view(*llo_, "parallel", az, el);
    ASSERT_EQ(DisplayOrder::viewClass(cam.forward()), c);
    classes |= 1 << c;
    const Image want = ref.render(cam, tf, {}, step);
    for (Variant p : kVariants)
      test::expectSimilar(renderGl(*llo_, cam, tf, step, {}, p), want, kMinPsnr,
                          "phantom_parallel_class" + std::to_string(c) + name(p));
  }
  EXPECT_EQ(classes, 0xff);
}

TEST_F(PhantomRender, PerspectiveFromOutsideMatchesTheReference) {
  const TransferFunction tf = defaultTf();
  const double step = stepMm({}, llo_->meta());
  const Camera cam = view(*llo_, "perspective", 40, 30);
  const Image want = ReferenceRenderer(*llo_).render(cam, tf, {}, step);
  for (Variant p : kVariants)
    test::expectSimilar(renderGl(*llo_, cam, tf, step, {}, p), want, kMinPsnr, "phantom_perspective_outside" + name(p));
}

TEST_F(PhantomRender, PerspectiveWithTheEyeInsideMatchesTheReference) {
  const TransferFunction tf = defaultTf();
  const double step = stepMm({}, llo_->meta());
  // A microscope close-up: the eye 30 mm from the centre, inside the head.
  Camera cam = view(*llo_, "perspective", 60, 20, 30.0);
  cam.fov_deg = 60;
  const glm::dvec3 ext = glm::dvec3(llo_->meta().dims) * llo_->meta().spacing_mm;
  ASSERT_TRUE(glm::all(glm::greaterThan(cam.eye, glm::dvec3(0))) && glm::all(glm::lessThan(cam.eye, ext)));
  const Image want = ReferenceRenderer(*llo_).render(cam, tf, {}, step);
  for (Variant p : kVariants)
    test::expectSimilar(renderGl(*llo_, cam, tf, step, {}, p), want, kMinPsnr, "phantom_perspective_inside" + name(p));
}

// Lit pictures: every view kind, both proxy kinds, both atlas layouts, the naive
// renderer, a translucent and an opaque transfer function.
TEST_F(PhantomRender, LitViewsMatchTheLitReference) {
  const double step = stepMm({}, llo_->meta());
  ReferenceRenderer ref(*llo_);
  Camera inside = view(*llo_, "perspective", 60, 20, 30.0);
  inside.fov_deg = 60;
  const std::pair<const char*, Camera> views[] = {{"parallel", view(*llo_, "parallel", 35, 40)},
                                                  {"parallel_below", view(*llo_, "parallel", -120, -30)},
                                                  {"perspective_outside", view(*llo_, "perspective", 40, 30)},
                                                  {"perspective_inside", inside}};
  for (const auto& [tf_name, tf] : {std::pair{"default", defaultTf()}, std::pair{"opaque", opaqueTf()}})
    for (const auto& [view_name, cam] : views) {
      const std::string what = std::string("phantom_lit_") + tf_name + "_" + view_name;
      const Reference want = reference(ref, cam, tf, step, coaxial());
      for (Variant p : kVariants)
        test::expectSimilar(renderGl(*llo_, cam, tf, step, {}, p, 16, coaxial()), want(p), kMinPsnr, what + name(p));
      test::expectSimilar(renderNaive(*llo_, cam, tf, step, coaxial()), want.central, kMinPsnr, what + "_naive");
    }
}

TEST_F(PhantomRender, AMovedLightChangesThePictureAndShadingOffIsUnlit) {
  const TransferFunction tf = opaqueTf();
  const double step = stepMm({}, llo_->meta());
  const Camera cam = view(*llo_, "perspective", 40, 30);
  const Image unlit = renderGl(*llo_, cam, tf, step);
  Lighting off = directionalLight("60,0", "test");
  off.on = false;
  const Image off_pic = renderGl(*llo_, cam, tf, step, {}, {}, 16, off);
  EXPECT_EQ(off_pic.rgba, unlit.rgba) << "shading off draws the unlit picture exactly";
  const Image ahead = renderGl(*llo_, cam, tf, step, {}, {}, 16, directionalLight("0,0", "test"));
  const Image moved = renderGl(*llo_, cam, tf, step, {}, {}, 16, directionalLight("60,0", "test"));
  EXPECT_LT(psnr(ahead, unlit), 30.0) << "lighting changes the picture";
  EXPECT_LT(psnr(moved, ahead), 30.0) << "a light moved by 60 degrees changes the picture";
  // ... and the reference agrees on the moved light.
  test::expectSimilar(moved, reference(ReferenceRenderer(*llo_), cam, tf, step, directionalLight("60,0", "test"))(Variant{}),
                      kMinPsnr, "phantom_lit_light60");
  // The picture lit from the right is brighter on the right half than lit from ahead.
  auto half = [](const Image& im, bool right) {
    double s = 0;
    for (int y = 0; y < im.height; ++y)
      for (int x = right ? im.width / 2 : 0; x < (right ? im.width : im.width / 2); ++x) s += im.pixel(x, y)[1];
    return s;
  };
  EXPECT_GT(half(moved, true) / half(moved, false), half(ahead, true) / half(ahead, false));
}

TEST_F(PhantomRender, InstrumentsOccludeTheVolumeAsInTheReference) {
  const TransferFunction tf = defaultTf();
  const double step = stepMm({}, llo_->meta());
  const Camera cam = view(*llo_, "perspective", 10, 35);
  const Mesh probe = makeInstrumentMesh(InstrumentKind::kProbe, 3.0);
  // Just outside the skin on the eye's side, shaft across the view: partly over the
  // head, partly over the background, tip touching tissue.
  const glm::dvec3 centre = cam.target, towards_eye = glm::normalize(cam.eye - centre);
  const glm::dvec3 tip = centre + towards_eye * 78.0 + glm::dvec3(0, 0, 20);
  const glm::dvec3 across = glm::normalize(glm::cross(towards_eye, glm::dvec3(0, 0, 1)));
  const std::vector<Instrument> inst = {{&probe, instrumentPose(tip, across), {0.8f, 0.8f, 0.85f}}};
  const Image with = renderGl(*llo_, cam, tf, step, inst);
  test::expectSimilar(with, ReferenceRenderer(*llo_).render(cam, tf, inst, step), 30.0, "phantom_instrument");
  // A sucker of the scenario's size, its tip in the tissue: the parts inside are hidden
  // as in the reference, lit or not.
  InstrumentSize size;
  size.tip_radius_mm = 2.5;
  size.shaft_radius_mm = 1.5;
  size.shaft_length_mm = 90;
  const Mesh sucker = makeInstrumentMesh(InstrumentKind::kSucker, size);
  const glm::dvec3 deep = centre + towards_eye * 60.0 + glm::dvec3(0, 0, 10);
  const std::vector<Instrument> in_tissue = {
      {&sucker, instrumentPose(deep, glm::normalize(towards_eye + across)), {0.8f, 0.8f, 0.85f}}};
  for (const Lighting& light : {Lighting{}, coaxial()})
    test::expectSimilar(renderGl(*llo_, cam, tf, step, in_tissue, {}, 16, light),
                        reference(ReferenceRenderer(*llo_), cam, tf, step, light, in_tissue)(Variant{}), 30.0,
                        std::string("phantom_sucker_in_tissue") + (light.on ? "_lit" : ""));
  // The instrument changes the picture where it stands.
  const Image without = renderGl(*llo_, cam, tf, step);
  size_t changed = 0;
  for (size_t i = 0; i < with.rgba.size(); i += 4) changed += with.rgba[i] != without.rgba[i];
  EXPECT_GT(changed, 15u);  // a 60 mm shaft at about 3 mm per pixel
}

// Every kind is built to the size asked for: the tip at the origin, the shaft along
// +z to its length, the tip's and the shaft's radii.
TEST(Instruments, EveryKindHasTheSizeAskedFor) {
  InstrumentSize size;
  size.tip_radius_mm = 2.0;
  size.shaft_radius_mm = 1.2;
  size.shaft_length_mm = 75;
  for (const char* name : {"probe", "sucker", "scalpel", "forceps", "needle"}) {
    SCOPED_TRACE(name);
    const Mesh m = makeInstrumentMesh(instrumentKindFromName(name), size);
    ASSERT_FALSE(m.positions.empty());
    ASSERT_EQ(m.positions.size(), m.normals.size());
    float zlo = 1e9f, zhi = -1e9f, top_radius = 0.0f;
    for (const glm::vec3& p : m.positions) {
      zlo = std::min(zlo, p.z);
      zhi = std::max(zhi, p.z);
    }
    for (const glm::vec3& p : m.positions)
      if (p.z > zhi - 1.0f) top_radius = std::max(top_radius, glm::length(glm::vec2(p)));
    EXPECT_NEAR(zlo, name == std::string("probe") ? -2.0f : 0.0f, 1e-4f);  // the ball reaches below its centre
    EXPECT_NEAR(zhi, 75.0f, 1e-4f);
    if (std::string(name) != "forceps") {  // the jaws sit apart
      EXPECT_NEAR(top_radius, 1.2f, 0.01f);
    }
  }
  // The probe's ball and the sucker's mouth have the tip radius.
  for (InstrumentKind k : {InstrumentKind::kProbe, InstrumentKind::kSucker}) {
    float widest = 0.0f;
    for (const glm::vec3& p : makeInstrumentMesh(k, size).positions)
      if (p.z < 3.0f) widest = std::max(widest, glm::length(glm::vec2(p)));
    EXPECT_NEAR(widest, 2.0f, 0.01f);
  }
  EXPECT_THROW(instrumentKindFromName("scissors"), InputError);
}

TEST_F(PhantomRender, HidingALabelRemovesItAndNothingElse) {
  TransferFunction tf = defaultTf();
  const double step = stepMm({}, llo_->meta());
  const Camera cam = view(*llo_, "parallel", 30, 20);
  tf.hide("skin,skull,csf");  // planning mode: look at the brain
  const Image brain = renderGl(*llo_, cam, tf, step);
  TransferFunction no_tumour = tf;
  no_tumour.hide("tumour");
  const Image without = renderGl(*llo_, cam, no_tumour, step);
  // Pixels change only where the tumour projects: compare with a reference of a
  // volume whose tumour voxels are relabelled to nothing-visible.
  Volume v = llo_->decode();
  size_t tumour_voxels = 0;
  for (size_t i = 0; i < v.labels.size(); ++i)
    if (v.labels[i] == kLabelTumour) ++tumour_voxels;
  ASSERT_GT(tumour_voxels, 0u);
  test::expectSimilar(without, ReferenceRenderer(*llo_).render(cam, no_tumour, {}, step), kMinPsnr, "phantom_hide_tumour");
  size_t changed = 0, changed_outside = 0;
  const Image tumour_only = [&] {
    TransferFunction t = tf;
    for (int l = 0; l < 256; ++l)
      if (l != kLabelTumour) t.setVisible(uint8_t(l), false);
    return renderGl(*llo_, cam, t, step);
  }();
  for (int y = 0; y < brain.height; ++y)
    for (int x = 0; x < brain.width; ++x) {
      bool diff = false, tumour_there = false;
      for (int c = 0; c < 3; ++c) {
        diff |= brain.pixel(x, y)[c] != without.pixel(x, y)[c];
        tumour_there |= tumour_only.pixel(x, y)[c] != 0;
      }
      changed += diff;
      changed_outside += diff && !tumour_there;
    }
  EXPECT_GT(changed, 20u);
  EXPECT_EQ(changed_outside, 0u);
}

TEST_F(PhantomRender, ACutChangesPixelsOnlyWhereTheSphereProjects) {
  const TransferFunction tf = defaultTf();
  const double step = stepMm({}, llo_->meta());
  const Camera cam = view(*llo_, "parallel", 0, 0);  // looking along -x
  Llo cut = *llo_;
  const CutRecord r = sphere(170, 100, 100, 12);  // in the skin and skull on the +x side, facing the eye
  RemovalCounts removed;
  ASSERT_EQ(carveSphere(cut, TissueTable(), r, removed), EditStatus::kOk);
  EXPECT_GT(removed.removed[kLabelSkin] + removed.removed[kLabelSkull], 100u);
  const Image want = ReferenceRenderer(cut).render(cam, tf, {}, step);
  for (AtlasBorders b : kBothBorders) {
    SCOPED_TRACE(name(b));
    const Image before = renderGl(*llo_, cam, tf, step, {}, {Proxies::kRegions, b});
    const Image after = renderGl(cut, cam, tf, step, {}, {Proxies::kRegions, b});
    // Parallel projection along x: the sphere covers |y - yc|, |z - zc| <= r (+ one voxel of filtering).
    const double mm_per_px = cam.ortho_height_mm / cam.height;
    const double margin = r.radius_mm + 2.0 * llo_->meta().spacing_mm.x;
    size_t changed = 0;
    for (int py = 0; py < after.height; ++py)
      for (int px = 0; px < after.width; ++px) {
        glm::dvec3 o, d;
        cam.ray(px, py, o, d);
        const double dy = o.y - r.centre_mm[1], dz = o.z - r.centre_mm[2];
        bool diff = false;
        for (int c = 0; c < 3; ++c) diff |= before.pixel(px, py)[c] != after.pixel(px, py)[c];
        changed += diff;
        if (diff) { EXPECT_LT(std::sqrt(dy * dy + dz * dz), margin) << "pixel " << px << "," << py; }
      }
    EXPECT_GT(changed, size_t(3.0 * r.radius_mm * r.radius_mm / (mm_per_px * mm_per_px)) / 4);
    test::expectSimilar(after, want, kMinPsnr, "phantom_cut" + name(b));
  }
}

// The dense renderer's gradients: each texel is the difference of its voxel's two
// neighbours on each axis, exactly, and after a cut the texture holds what a fresh one
// made from the cut scan holds, texel for texel: the differences of every voxel next to
// the changed ones were re-sent too, not only the changed leaves' own.
TEST_F(PhantomRender, DenseGradientsAreExactAndFollowACut) {
  test::glContext();
  Llo cut = *llo_;
  DenseVolume live(cut);
  live.enableGradients(cut);
  const auto read = [](const DenseVolume& d) {
    const glm::ivec3 t = d.texels();
    std::vector<uint32_t> texels(size_t(t.x) * size_t(t.y) * size_t(t.z));
    glGetTextureImage(d.gradients(), 0, GL_RGBA, GL_UNSIGNED_INT_2_10_10_10_REV, GLsizei(texels.size() * 4),
                      texels.data());
    return texels;
  };
  std::vector<uint8_t> cube, labels;
  cut.decodeCube(cube, labels);
  const int e = cut.treeEdge();
  const glm::ivec3 t = live.texels();
  const std::vector<uint32_t> before = read(live);
  size_t edges = 0;
  for (int z = 1; z + 1 < t.z; ++z)
    for (int y = 1; y + 1 < t.y; ++y)
      for (int x = 1; x + 1 < t.x; ++x) {
        const auto v = [&](int i, int j, int k) { return int(cube[(size_t(k) * e + j) * e + i]); };
        const uint32_t g = before[(size_t(z) * t.y + y) * t.x + x];
        ASSERT_EQ(int(g & 1023u) - 512, v(x + 1, y, z) - v(x - 1, y, z)) << x << "," << y << "," << z;
        ASSERT_EQ(int((g >> 10) & 1023u) - 512, v(x, y + 1, z) - v(x, y - 1, z));
        ASSERT_EQ(int((g >> 20) & 1023u) - 512, v(x, y, z + 1) - v(x, y, z - 1));
        edges += (g & 1023u) != 512u;
      }
  EXPECT_GT(edges, 1000u);  // the phantom's tissues have faces
  RemovalCounts removed;
  CutChanges changes;
  ASSERT_EQ(carveSphere(cut, TissueTable(), sphere(168, 100, 100, 7), removed, &changes), EditStatus::kOk);
  live.upload(cut, changes.leaves, changes.split_roots);
  DenseVolume fresh(cut);
  fresh.enableGradients(cut);
  const std::vector<uint32_t> after = read(live), want = read(fresh);
  EXPECT_NE(after, before);
  size_t differ = 0;
  for (size_t i = 0; i < want.size(); ++i) differ += after[i] != want[i];
  EXPECT_EQ(differ, 0u) << "stale gradient texels after the cut";
}

// The simulator's incremental microscope frames: after a cut and a tool move, redrawing
// only the damage rectangle over the last frame gives the picture a full redraw gives.
TEST_F(PhantomRender, AnIncrementalFrameEqualsAFullRedraw) {
  const TransferFunction tf = defaultTf();
  const double step = stepMm({}, llo_->meta());
  const Mesh tool = makeInstrumentMesh(InstrumentKind::kProbe, 2.0);
  for (const Lighting& light : {Lighting{}, coaxial()})
  for (const char* proj : {"parallel", "perspective"}) {
    for (const Classification cl : {Classification::kPost, Classification::kPre})
    for (Variant p : kVariants) {
      if (cl == Classification::kPre && p.proxies != Proxies::kDense) continue;  // the dense renderer's alone
      const std::string lit = std::string(light.on ? "_lit" : "") + (cl == Classification::kPre ? "_pre" : "");
      SCOPED_TRACE(std::string(proj) + name(p) + lit);
      test::glContext();
      const Camera cam = view(*llo_, proj, 0, 10, 0, 160);
      Llo cut = *llo_;
      OctantRenderer r(cut, p.proxies, 16, p.borders);
      r.setTransferFunction(cut, tf);
      r.setLighting(light);
      if (p.proxies == Proxies::kDense) r.setClassification(cl);
      FrameTarget t(cam.width, cam.height);
      // The tool starts up and to the left, its shaft leaving that way, and moves to the
      // cut with its shaft to the lower right: two damage rectangles apart.
      const glm::dvec3 axis1 = glm::normalize(glm::dvec3(1, -0.5, 0.3)), axis2 = glm::normalize(glm::dvec3(1, 0.5, -0.3));
      const std::vector<Instrument> at1 = {{&tool, instrumentPose({172, 45, 150}, axis1), {0.8f, 0.8f, 0.8f}}};
      const std::vector<Instrument> at2 = {{&tool, instrumentPose({168, 100, 100}, axis2), {0.8f, 0.8f, 0.8f}}};
      r.draw(cut, cam, at1, step, t);
      const Image first = t.read();

      const CutRecord c = sphere(168, 100, 100, 5);
      RemovalCounts removed;
      CutChanges changes;
      ASSERT_EQ(carveSphere(cut, TissueTable(), c, removed, &changes), EditStatus::kOk);
      ASSERT_FALSE(changes.leaves.empty() && changes.split_roots.empty());
      r.applyChanges(cut, changes.leaves, changes.split_roots);
      Damage d;
      addCutDamage(d, cam, cut, c);
      addConvertedDamage(d, cam, cut, changes);
      addInstrumentDamage(d, cam, at1);
      addInstrumentDamage(d, cam, at2);
      ASSERT_FALSE(d.full());
      ASSERT_LT(d.area(), (long long)(cam.width) * cam.height / 2);  // a real partial frame
      EXPECT_GE(d.count(), 2);  // the old tool apart from the cut: pixels between them are kept
      t.setRegions(std::span<const ScreenRect>(d.rects(), size_t(d.count())));
      r.draw(cut, cam, at2, step, t);
      t.resolve();
      t.setRegions({});
      EXPECT_GT(r.octantsCulled(), 0u);  // octants outside the rectangles were not drawn
      const Image incremental = t.read();
      const Image full = renderGl(cut, cam, tf, step, at2, p, 16, light, cl);
      int worst = 0;
      size_t changed = 0;
      for (int y = 0; y < full.height; ++y)
        for (int x = 0; x < full.width; ++x)
          for (int k = 0; k < 3; ++k) {
            worst = std::max(worst, std::abs(int(incremental.pixel(x, y)[k]) - int(full.pixel(x, y)[k])));
            changed += first.pixel(x, y)[k] != full.pixel(x, y)[k];
          }
      EXPECT_GT(changed, 50u);  // the cut and the move did change the picture
      // Saturated pixels stop at slightly different octants when fewer are drawn (the
      // mask is refreshed between batches at 99.6 % opacity): a level or two at most.
      EXPECT_LE(worst, 2);
      test::expectSimilar(incremental, full, 50.0, std::string("incremental_") + proj + name(p) + lit);
    }
  }
}

// The region renderer's cell table mirrors the tree: every cell says what its leaf is
// (nothing visible, a mean, a brick at its atlas slot), and after a cut only the
// entries that changed are sent again.
TEST_F(PhantomRender, TheCellTableFollowsTheTreeThroughACut) {
  test::glContext();
  const TransferFunction tf = defaultTf();
  Llo cut = *llo_;
  OctantRenderer r(cut, Proxies::kRegions, 16);
  r.setTransferFunction(cut, tf);
  BrickAtlas atlas(cut);
  atlas.uploadAll(cut);  // gives every brick its slot
  CellTable cells(cut);
  // Every third node hidden, as a transfer function would hide some.
  std::vector<uint8_t> visible(cut.nodeCapacity());
  for (size_t i = 0; i < visible.size(); ++i) visible[i] = i % 3 != 0;
  EXPECT_GT(cells.updateAll(cut, atlas, visible), 0u);
  EXPECT_EQ(cells.updateAll(cut, atlas, visible), 0u);  // nothing changed, nothing sent
  auto check = [&](const Llo& llo) {
    int kinds[3] = {0, 0, 0};
    const int n = llo.cellsPerAxis();
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          const uint32_t e = cells.entry(x, y, z), leaf = llo.leafAtCell(x, y, z);
          ++kinds[e & CellTable::kKindMask];
          if (leaf == kNoNode) {  // white: not stored, nothing to draw
            ASSERT_EQ(e, 0u);
            continue;
          }
          const LloNode& node = llo.node(leaf);
          // Invisible leaves keep their slot or value, for a borderless atlas's neighbours.
          const uint32_t shown = visible[leaf] ? CellTable::kVisible : 0u;
          if (node.kind == NodeKind::kBrick) {
            const glm::ivec3 s = atlas.brickCell(node.brick);
            ASSERT_EQ(e, 2u | shown | uint32_t(s.x) << 3 | uint32_t(s.y) << 12 | uint32_t(s.z) << 21)
                << x << "," << y << "," << z;
          } else {
            ASSERT_EQ(e, 1u | shown | uint32_t(node.mean) << 8 | uint32_t(node.label) << 16) << x << "," << y << "," << z;
          }
        }
    EXPECT_GT(kinds[1], 0);
    EXPECT_GT(kinds[2], 0);
    EXPECT_GT(kinds[0], 0);
  };
  check(cut);
  const CutRecord c = sphere(170, 100, 100, 12);
  RemovalCounts removed;
  CutChanges changes;
  ASSERT_EQ(carveSphere(cut, TissueTable(), c, removed, &changes), EditStatus::kOk);
  atlas.uploadChanged(cut, changes.leaves, changes.split_roots);
  const size_t sent = cells.update(cut, atlas, visible, changes.leaves, changes.split_roots);
  check(cut);
  EXPECT_LT(sent, cells.bytes() / 4);  // runs around the cut, not the table
}

// Brain of one intensity: the root is one mean leaf, and each cut splits it further
// and turns the cells its sphere crosses into bricks.
Volume uniformBlock(int edge) {
  Volume v;
  v.source = "block";
  v.dims = glm::ivec3(edge);
  v.samples.assign(v.voxelCount(), 100);
  v.labels.assign(v.voxelCount(), kLabelBrain);
  return v;
}

// A cut splits mean leaves into children no edit names (the halves of the block that
// the sphere misses): they must stay visible, for either kind of proxy.
TEST(CutRender, TheUntouchedChildrenOfASplitLeafStayVisible) {
  test::glContext();
  const TransferFunction tf = defaultTf();
  for (Variant p : kVariants) {
    Llo cut = encodeLlo(uniformBlock(64), {8, 0.0, 0}, nullptr, 4096, 512);
    ASSERT_EQ(cut.nodeCount(), 1u);
    OctantRenderer r(cut, p.proxies, OctantRenderer::kDefaultRegionEdge, p.borders);
    r.setTransferFunction(cut, tf);
    const float mid = float(32 * cut.meta().spacing_mm.x);
    RemovalCounts removed;
    CutChanges changes;
    ASSERT_EQ(carveSphere(cut, TissueTable(), sphere(mid, mid, mid, float(4 * cut.meta().spacing_mm.x)), removed, &changes),
              EditStatus::kOk);
    r.applyChanges(cut, changes.leaves, changes.split_roots);
    const Camera cam = view(cut, "perspective", 40, 25);
    FrameTarget t(cam.width, cam.height);
    r.draw(cut, cam, {}, 1.0, t);
    const Image incremental = t.read();
    OctantRenderer fresh(cut, p.proxies, OctantRenderer::kDefaultRegionEdge, p.borders);
    fresh.setTransferFunction(cut, tf);
    fresh.draw(cut, cam, {}, 1.0, t);
    test::expectSimilar(incremental, t.read(), 60.0, std::string("split_block") + name(p));
  }
}

// The atlas holds the bricks in use, not the whole pool: cuts that turn spare bricks
// into leaves make it grow, and through that growth every live brick keeps a slot of
// its own holding its voxels and border, and the picture stays that of a fresh
// renderer of the cut tree.
TEST_F(PhantomRender, TheAtlasGrowsAsCutsTakeSpareBricksAndKeepsEverySlot) {
  for (AtlasBorders borders : kBothBorders) {
    SCOPED_TRACE(name(borders));
    test::glContext();
    Llo cut = encodeLlo(uniformBlock(128), {8, 0.0, 0}, nullptr, 65536, 8192);
    ASSERT_EQ(cut.brickCount(), 0u);
    const TransferFunction tf = defaultTf();
    OctantRenderer r(cut, Proxies::kRegions, OctantRenderer::kDefaultRegionEdge, borders);
    r.setTransferFunction(cut, tf);
    BrickAtlas atlas(cut, borders);
    atlas.uploadAll(cut);
    const size_t full_pool = cut.brickCapacity() * atlas.bytesPerSlot();
    EXPECT_LT(atlas.textureBytes() * 8, full_pool);  // the spare pool is not held
    // Cuts all over the head until the atlas has grown twice.
    const glm::dvec3 ext = glm::dvec3(cut.meta().dims) * cut.meta().spacing_mm;
    uint32_t seed = 5;
    auto unit = [&seed] { return double((seed = seed * 1664525u + 1013904223u) >> 8) / double(1u << 24); };
    int cuts = 0;
    for (; cuts < 1000 && atlas.timesGrown() < 2; ++cuts) {
      const CutRecord c = sphere(float(ext.x * (0.2 + 0.6 * unit())), float(ext.y * (0.2 + 0.6 * unit())),
                                 float(ext.z * (0.2 + 0.6 * unit())), float(4.0 * cut.meta().spacing_mm.x));
      RemovalCounts removed;
      CutChanges changes;
      if (carveSphere(cut, TissueTable(), c, removed, &changes) != EditStatus::kOk) break;
      atlas.uploadChanged(cut, changes.leaves, changes.split_roots);
      r.applyChanges(cut, changes.leaves, changes.split_roots);
    }
    ASSERT_GE(atlas.timesGrown(), 2u) << cuts << " cuts, bricks " << cut.brickCount() << ", slots " << atlas.residentBricks()
                                      << ", texture " << atlas.textureBytes() / atlas.bytesPerSlot();
    test::expectSlotsHoldTheirBricks(cut, atlas);
    if (HasFatalFailure()) return;
    EXPECT_LE(atlas.residentBricks() * atlas.bytesPerSlot(), atlas.textureBytes());
    const Camera cam = view(cut, "perspective", 40, 25);
    FrameTarget t(cam.width, cam.height);
    r.draw(cut, cam, {}, 1.0, t);
    const Image grown = t.read();
    OctantRenderer fresh(cut, Proxies::kRegions, OctantRenderer::kDefaultRegionEdge, borders);
    fresh.setTransferFunction(cut, tf);
    fresh.draw(cut, cam, {}, 1.0, t);
    test::expectSimilar(grown, t.read(), 60.0, "atlas_grown" + name(borders));
  }
}
// Region proxies: a region is drawn once, whatever the number of its visible leaves,
// and only regions that hold a visible leaf are drawn.
TEST_F(PhantomRender, EachRegionWithAVisibleLeafIsDrawnOnce) {
  test::glContext();
  const TransferFunction tf = defaultTf();
  for (const char* proj : {"parallel", "perspective"}) {
    SCOPED_TRACE(proj);
    const Camera cam = view(*llo_, proj, 30, 20);
    OctantRenderer regions(*llo_, Proxies::kRegions, 16), leaves(*llo_, Proxies::kLeaves);
    regions.setTransferFunction(*llo_, tf);
    leaves.setTransferFunction(*llo_, tf);
    FrameTarget t(cam.width, cam.height);
    regions.draw(*llo_, cam, {}, 1.0, t);
    leaves.draw(*llo_, cam, {}, 1.0, t);
    std::set<std::array<int, 4>> expected;
    for (uint32_t i = 0; i < llo_->nodeSlots(); ++i) {
      const LloNode& n = llo_->node(i);
      if (n.kind != NodeKind::kBrick && n.kind != NodeKind::kMean) continue;
      const bool visible = n.kind == NodeKind::kMean ? tf.entry(n.mean, n.label).a > 0.0f
                                                     : tf.maxAlpha(n.min, n.max, n.label_mask) > 0.0f;
      if (!visible) continue;
      const glm::ivec3 o = llo_->nodeOrigin(n);
      const int e = llo_->nodeEdge(n);
      if (e >= 16) expected.insert({o.x, o.y, o.z, e});
      else expected.insert({o.x & ~15, o.y & ~15, o.z & ~15, 16});
    }
    EXPECT_EQ(regions.octantsDrawn() + regions.octantsCulled(), expected.size());
    EXPECT_LT(regions.octantsDrawn(), leaves.octantsDrawn());
  }
}

TEST(ScreenDamage, RectanglesMergeWhenTheyTouchAndStayWithinTheLimit) {
  Damage d;
  d.add({0, 0, 10, 10});
  d.add({20, 20, 30, 30});
  EXPECT_EQ(d.count(), 2);
  d.add({9, 9, 21, 21});  // bridges both
  ASSERT_EQ(d.count(), 1);
  EXPECT_EQ(d.rects()[0].x0, 0);
  EXPECT_EQ(d.rects()[0].x1, 30);
  for (int i = 0; i < 20; ++i) d.add({100 + 20 * i, 0, 105 + 20 * i, 5});
  EXPECT_LE(d.count(), Damage::kMax);
  ScreenRect all;
  for (int i = 0; i < d.count(); ++i) all = unite(all, d.rects()[i]);
  EXPECT_EQ(all.x1, 100 + 20 * 19 + 5);  // nothing dropped, only merged
  Camera cam = Camera::orbit(Projection::kPerspective, {0, 0, 0}, 0, 0, 100, 30, 64, 64, 100);
  ScreenRect r;
  EXPECT_FALSE(projectBox(cam, {90, -5, -5}, {110, 5, 5}, 0, r));  // straddles the eye
  EXPECT_TRUE(projectBox(cam, {-5, -5, -5}, {5, 5, 5}, 0, r));
  EXPECT_GT(r.area(), 0);
  EXPECT_LT(r.area(), 64 * 64);
  // Wholly behind the eye, or wholly beside the view: no pixel, not the whole frame (a
  // tool lifted out of the field damages nothing).
  const glm::dvec3 eye = cam.eye, away = glm::normalize(cam.eye - cam.target);
  EXPECT_TRUE(projectBox(cam, eye + away * 50.0 - 5.0, eye + away * 50.0 + 5.0, 0, r));
  EXPECT_TRUE(r.empty());
  const glm::dvec3 side = glm::normalize(glm::cross(away, glm::dvec3(0, 0, 1)));
  EXPECT_TRUE(projectBox(cam, side * 200.0 - 5.0, side * 200.0 + 5.0, 0, r));
  EXPECT_TRUE(r.empty());
  Damage none;
  none.addBox(cam, eye + away * 50.0 - 5.0, eye + away * 50.0 + 5.0, 0);
  EXPECT_TRUE(none.empty());
}

TEST(RenderSeams, ASmoothVolumeRendersWithoutLinesAtBrickBoundaries) {
  // A smooth ramp across many 8^3 bricks, drawn face-on: every row of pixels must
  // change smoothly, with no step at the brick edges. Its gradient, 10 per mm along x
  // and along y (the view), is steep enough to be lit everywhere.
  Volume v;
  v.source = "ramp";
  v.dims = glm::ivec3(64);
  v.spacing_mm = glm::dvec3(0.1);
  v.samples.resize(v.voxelCount());
  for (int z = 0; z < 64; ++z)
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x)
        v.samples[v.index(x, y, z)] = uint8_t(40 + x + y + (z % 2));  // noise keeps every brick a voxel brick
  const Llo llo = encodeLlo(v, {8, 0.0, 0});
  ASSERT_GT(llo.brickCount(), 100u);
  TransferFunction tf =
      TransferFunction::parse(R"({"reference_step_mm": 0.1, "intensity": [[0,0,0,0,0],[255,1,1,1,0.05]]})", "ramp");
  const double step = 0.05;  // half a voxel
  ViewArgs a;
  a.projection = "parallel";
  a.azimuth_deg = -90;  // looking along +y, x runs across the image
  a.elevation_deg = 0;
  a.size = "256x256";
  const Camera cam = makeCamera(a, llo.meta());
  const Image ref_unlit = ReferenceRenderer(llo).render(cam, tf, {}, step);
  // Copied borders, or none (the shader reads across faces): both kinds of proxy.
  // Lit, the ramp's gradient is the same everywhere: a seam in the gradient (a face
  // read wrongly by the central differences) would show as a line of other shade.
  const Reference ref_lit = reference(ReferenceRenderer(llo), cam, tf, step, coaxial());
  for (const Lighting& light : {Lighting{}, coaxial()})
  for (Variant variant : kVariants) {
    SCOPED_TRACE(name(variant) + (light.on ? "_lit" : ""));
    const Image img = renderGl(llo, cam, tf, step, {}, variant, 16, light);
    const Image& ref = light.on ? ref_lit(variant) : ref_unlit;
    // Lit, the gradient of this one-level noise is at the mercy of the GPU's filter
    // precision (llvmpipe blends 8-bit texels with 8-bit weights): the bar is the
    // lit one, and the seam test is the second differences below.
    test::expectSimilar(img, ref, light.on ? kMinPsnr : 45.0, "seams_ramp" + name(variant) + (light.on ? "_lit" : ""));
    // Second differences along each row stay as small as the reference's.
    int worst = 0, worst_ref = 0;
    for (int y = 64; y < 192; ++y)
      for (int x = 1; x < 255; ++x) {
        auto g = [&](const Image& im, int xx) { return int(im.pixel(xx, y)[1]); };
        worst = std::max(worst, std::abs(g(img, x + 1) - 2 * g(img, x) + g(img, x - 1)));
        worst_ref = std::max(worst_ref, std::abs(g(ref, x + 1) - 2 * g(ref, x) + g(ref, x - 1)));
      }
    EXPECT_LE(worst, worst_ref + 1) << "a seam: second difference " << worst << " vs reference " << worst_ref;
  }
  // The ramp has no labels: the transfer function's table holds label 0's row alone,
  // beside one material per label.
  EXPECT_EQ(NaiveRenderer(llo).textureBytes(), NaiveRenderer::denseBytes(llo) + TransferFunction::kIntensities * 16 +
                                                   TransferFunction::kLabels * 16);
}

class HeadRender : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!test::haveFile(MICROSIM_CH2)) return;
    llo_ = new Llo(encodeLlo(readNifti(MICROSIM_CH2), {8, 0.0, 0}));
  }
  static void TearDownTestSuite() { delete llo_; }
  void SetUp() override { MICROSIM_REQUIRE_FILE(MICROSIM_CH2); }
  static Llo* llo_;
};
Llo* HeadRender::llo_ = nullptr;

TEST_F(HeadRender, RealHeadMatchesTheReferenceInEveryViewKind) {
  const TransferFunction tf = defaultTf();
  const double step = 1.0;
  ReferenceRenderer ref(*llo_);
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 d((c & 1) ? 1 : -1, (c & 2) ? 1 : -1, (c & 4) ? 0.7 : -0.7);
    const Camera cam = view(*llo_, "parallel", glm::degrees(std::atan2(-d.y, -d.x)),
                            glm::degrees(std::asin(-d.z / glm::length(d))), 0.0, 96);
    const Image want = ref.render(cam, tf, {}, step);
    for (Variant p : kVariants)
      test::expectSimilar(renderGl(*llo_, cam, tf, step, {}, p, 0), want, kMinPsnr,
                          "ch2_parallel_class" + std::to_string(c) + name(p));
  }
  const Camera outside = view(*llo_, "perspective", 200, 15, 0.0, 128);
  Camera inside = view(*llo_, "perspective", 120, 10, 40.0, 128);
  inside.fov_deg = 60;
  const Image want_outside = ref.render(outside, tf, {}, step), want_inside = ref.render(inside, tf, {}, step);
  for (Variant p : kVariants) {
    const int edge = 0;  // each kind's default
    test::expectSimilar(renderGl(*llo_, outside, tf, step, {}, p, edge), want_outside, kMinPsnr,
                        "ch2_perspective_outside" + name(p));
    test::expectSimilar(renderGl(*llo_, inside, tf, step, {}, p, edge), want_inside, kMinPsnr,
                        "ch2_perspective_inside" + name(p));
  }
}

TEST_F(HeadRender, LitRealHeadMatchesTheLitReference) {
  const TransferFunction tf = opaqueTf();
  const double step = 1.0;
  ReferenceRenderer ref(*llo_);
  const Camera outside = view(*llo_, "perspective", 200, 15, 0.0, 128);
  const Camera above = view(*llo_, "parallel", 20, 70, 0.0, 96);
  Camera inside = view(*llo_, "perspective", 120, 10, 40.0, 128);
  inside.fov_deg = 60;
  const int edge = 0;  // each kind's default
  for (const auto& [what, cam] : {std::pair{"outside", outside}, std::pair{"above", above}, std::pair{"inside", inside}}) {
    const Reference want = reference(ref, cam, tf, step, coaxial());
    for (Variant p : kVariants)
      test::expectSimilar(renderGl(*llo_, cam, tf, step, {}, p, edge, coaxial()), want(p), kMinPsnr,
                          std::string("ch2_lit_") + what + name(p));
  }
}

// Issue 13's sampling goal, in the trainee's own view: the craniotomy scenario's
// microscope view (ch2 with its tissues, the microscope's opaque transfer function),
// drawn at the default 1 mm step by the default renderer (dense, pre-integrated), is
// within 40 dB of the CPU reference at 8x finer steps, lit and unlit; classifying each
// sample alone at 1 mm is not.
TEST_F(HeadRender, TheMicroscopeViewAtOneMillimetreMatchesEightTimesFinerSteps) {
  const Scenario sc = loadScenario(std::string(MICROSIM_SOURCE_DIR) + "/config/scenarios/craniotomy.json");
  const Volume v = loadVolume(sc.volume, sc.source);
  ASSERT_FALSE(v.labels.empty());
  const Llo llo = encodeLlo(v, {8, 0.0, 0});
  const TransferFunction tf = TransferFunction::load(sc.microscope_tf);
  const ViewSpec& m = sc.microscope;
  const Camera cam = frameVolume(Projection::kPerspective, m.has_target ? std::optional(m.target_mm) : std::nullopt,
                                 m.azimuth_deg, m.elevation_deg, m.distance_mm, m.fov_deg, {160, 160}, llo.meta());
  ReferenceRenderer ref(llo);
  for (const Lighting& light : {Lighting{}, coaxial()}) {
    const std::string tag = light.on ? "_lit" : "";
    const Image fine = ref.render(cam, tf, {}, 0.125, light, Classification::kPost);
    test::glContext();
    OctantRenderer r(llo);
    ASSERT_EQ(r.classification(), Classification::kPre);
    r.setTransferFunction(llo, tf);
    r.setLighting(light);
    FrameTarget target(cam.width, cam.height);
    r.draw(llo, cam, {}, 1.0, target);
    const Image pre = target.read();
    test::expectSimilar(pre, fine, 40.0, "microscope_pre_vs_fine" + tag);
    r.setClassification(Classification::kPost);
    r.draw(llo, cam, {}, 1.0, target);
    EXPECT_LT(psnr(target.read(), fine) + 3.0, psnr(pre, fine)) << "pre-integration is not the better" << tag;
  }
}

// And in issue 13's zoomed view (`render ch2 --tf config/tf/opaque.json --projection
// perspective --azimuth 20 --elevation 70 --distance 150 --fov 15`, here at 160x160):
// the default renderer at 1 mm is within 40 dB of the CPU reference at 0.125 mm, lit
// and unlit; classifying each sample alone at 1 mm is not.
TEST_F(HeadRender, TheZoomedViewAtOneMillimetreMatchesEightTimesFinerSteps) {
  const TransferFunction tf = opaqueTf();
  Camera cam = view(*llo_, "perspective", 20, 70, 150, 160);
  cam.fov_deg = 15;
  ReferenceRenderer ref(*llo_);
  for (const Lighting& light : {Lighting{}, coaxial()}) {
    const std::string tag = light.on ? "_lit" : "";
    const Image fine = ref.render(cam, tf, {}, 0.125, light, Classification::kPost);
    test::glContext();
    OctantRenderer r(*llo_);
    ASSERT_EQ(r.proxies(), Proxies::kDense);
    r.setTransferFunction(*llo_, tf);
    r.setLighting(light);
    FrameTarget target(cam.width, cam.height);
    r.draw(*llo_, cam, {}, 1.0, target);
    const Image pre = target.read();
    test::expectSimilar(pre, fine, 40.0, "zoomed_pre_vs_fine" + tag);
    r.setClassification(Classification::kPost);
    r.draw(*llo_, cam, {}, 1.0, target);
    EXPECT_LT(psnr(target.read(), fine) + 3.0, psnr(pre, fine)) << "pre-integration is not the better" << tag;
  }
}

// Pre-integrated classification: the dense renderer and the naive one read the same
// segment table as the CPU reference, lit or not, in every projection, and so draw its
// picture; an atlas renderer refuses it.
TEST_F(PhantomRender, PreintegratedRenderersMatchThePreintegratedReference) {
  const TransferFunction tf = defaultTf();
  const double step = stepMm({}, llo_->meta());
  ASSERT_TRUE(llo_->meta().has_labels);
  const PreintegrationTable table(tf, step, true);
  EXPECT_GT(table.rows(), 1);  // the phantom's tissues classify apart
  EXPECT_LT(table.rows(), 32);  // and the labels no style names share one row
  ReferenceRenderer ref(*llo_);
  Camera inside = view(*llo_, "perspective", 30, 20, 12.0);
  inside.fov_deg = 70;
  for (const auto& [what, cam] : {std::pair{"parallel", view(*llo_, "parallel", 35, 25)},
                                  std::pair{"perspective", view(*llo_, "perspective", 200, 15)},
                                  std::pair{"inside", inside}})
    for (const Lighting& light : {Lighting{}, coaxial()}) {
      const std::string tag = std::string(what) + (light.on ? "_lit" : "");
      const Image want = ref.render(cam, tf, {}, step, light, Classification::kPre);
      const Image post = ref.render(cam, tf, {}, step, light, Classification::kPost);
      const Image dense = renderGl(*llo_, cam, tf, step, {}, {Proxies::kDense}, 16, light, Classification::kPre);
      test::expectSimilar(dense, want, 45.0, "phantom_pre_dense_" + tag);
      test::expectSimilar(renderNaive(*llo_, cam, tf, step, light, Classification::kPre), want, 45.0,
                          "phantom_pre_naive_" + tag);
      EXPECT_LT(psnr(dense, post), 60.0) << tag << ": pre-integration changed nothing";
    }
  test::glContext();
  OctantRenderer regions(*llo_, Proxies::kRegions);
  EXPECT_EQ(regions.classification(), Classification::kPost);
  EXPECT_THROW(regions.setClassification(Classification::kPre), GlError);
  EXPECT_EQ(OctantRenderer(*llo_).classification(), Classification::kPre);  // the dense default
}

// A constant segment gives the point classification corrected for the step (what
// post-classification gives), and a ramp across a sharp opacity edge deposits its
// opacity where the edge lies, whichever way it is crossed.
TEST(Preintegration, ConstantSegmentsArePointSamplesAndRampsFindTheirEdge) {
  const TransferFunction tf = TransferFunction::parse(
      R"({"intensity": [[0,0,0,0,0],[99,0,0,0,0],[101,1,0.5,0.25,0.9],[255,1,0.5,0.25,0.9]]})", "edge");
  for (const double step : {1.0, 0.5}) {
    const PreintegrationTable t(tf, step, false);
    ASSERT_EQ(t.rows(), 1);
    const TransferFunction c = tf.correctedFor(step);
    for (const int v : {0, 50, 100, 101, 180, 255}) {
      const glm::vec4 point = c.entry(v, 0), seg = t.lookup(float(v), float(v), 0);
      EXPECT_NEAR(seg.a, point.a, 1e-4) << v;
      EXPECT_NEAR(seg.r, point.r * point.a, 1e-4) << v;
    }
    // From air (0) to tissue (200): the edge at 100 is half way in, so opacity starts
    // there; the segment is as opaque as half a step of tissue, and more than nothing.
    const glm::vec4 in = t.lookup(0.0f, 200.0f, 0), out = t.lookup(200.0f, 0.0f, 0);
    const float half = 1.0f - std::sqrt(1.0f - c.entry(200, 0).a);
    EXPECT_NEAR(in.a, half, 0.03f);
    EXPECT_NEAR(out.a, half, 0.03f);
    EXPECT_GT(t.lookupDepth(0.0f, 200.0f, 0), 0.5f);  // deposited behind the middle
    EXPECT_LT(t.lookupDepth(200.0f, 0.0f, 0), 0.5f);  // in front of it
    EXPECT_NEAR(in.r / in.a, 1.0f, 0.01f);  // the tissue's colour (the edge's black end weighs little)
  }
}

// Hiding a tissue in planning mode rebuilds the table from the last one: its own row
// turns transparent, the others are copied, nothing is integrated again; showing it
// integrates that row alone.
TEST(Preintegration, HidingATissueCopiesTheOtherRows) {
  TransferFunction tf = defaultTf();
  const PreintegrationTable all(tf, 1.0, true);
  EXPECT_GE(all.rowsIntegrated(), 6);  // unlabelled, skin, skull, csf, brain, vessel, tumour
  tf.hide("skin");
  const PreintegrationTable hidden(tf, 1.0, true, &all);
  EXPECT_EQ(hidden.rowsIntegrated(), 0);
  EXPECT_EQ(hidden.lookup(90.0f, 160.0f, 1).a, 0.0f);
  for (const uint8_t l : {uint8_t(0), uint8_t(2), uint8_t(4), uint8_t(6)}) {
    const glm::vec4 a = all.lookup(90.0f, 160.0f, l), b = hidden.lookup(90.0f, 160.0f, l);
    EXPECT_EQ(a, b) << int(l);
  }
  tf.setVisible(1, true);
  const PreintegrationTable shown(tf, 1.0, true, &hidden);
  EXPECT_EQ(shown.rowsIntegrated(), 1);
  EXPECT_EQ(shown.lookup(90.0f, 160.0f, 1), all.lookup(90.0f, 160.0f, 1));
  // A table for another step integrates afresh.
  EXPECT_GE(PreintegrationTable(tf, 0.5, true, &shown).rowsIntegrated(), 6);
}

}  // namespace
}  // namespace microsim
