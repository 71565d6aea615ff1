#include "rt/sim/render_loop.h"

#include <algorithm>
#include <chrono>
#include <thread>

#include "render/gl_util.h"
#include "render/octant_renderer.h"
#include "render/screen_region.h"
#include "rt/periodic.h"

namespace microsim {
namespace {
constexpr double kMmPerWheelStep = 1.0;  // the mouse probe's depth per wheel step
}  // namespace

RenderLoop::RenderLoop(Llo& llo, const TissueTable& tissues, SceneBuffer& buffer, RenderLoopConfig cfg)
    : llo_(llo), tissues_(tissues), buffer_(buffer), cfg_(std::move(cfg)),
      tool_mesh_(makeInstrumentMesh(cfg_.tool, cfg_.tool_size)) {
  changes_.leaves.reserve(4096);
  changes_.split_roots.reserve(1024);
  changes_.converted.reserve(4096);
  frame_cuts_.reserve(4096);
}

RenderLoop::~RenderLoop() {
  // GL objects go before the context that owns them.
  renderer_.reset();
  micro_.reset();
  micro_right_.reset();
  super_.reset();
  ctx_.reset();
}

void RenderLoop::ensureGl() {
  if (ctx_) return;
  if (cfg_.headless) {
    ctx_ = GlContext::createHeadless();
  } else {
    const int w = cfg_.microscope.width * (cfg_.stereo_base_mm > 0 ? 2 : 1) + cfg_.supervisor.width;
    const int h = std::max(cfg_.microscope.height, cfg_.supervisor.height);
    ctx_ = GlContext::createWindow(w, h, "microsim: microscope | supervisor console");
  }
  makeRenderer();
  micro_ = std::make_unique<FrameTarget>(cfg_.microscope.width, cfg_.microscope.height);
  if (!cfg_.headless && cfg_.stereo_base_mm > 0)
    micro_right_ = std::make_unique<FrameTarget>(cfg_.microscope.width, cfg_.microscope.height);
  super_ = std::make_unique<FrameTarget>(cfg_.supervisor.width, cfg_.supervisor.height);
}

void RenderLoop::makeRenderer() {
  renderer_ =
      std::make_unique<OctantRenderer>(llo_, Proxies::kRegions, OctantRenderer::kDefaultRegionEdge, cfg_.atlas_borders);
  renderer_->setTransferFunction(llo_, cfg_.tf);
  renderer_->setLighting(cfg_.lighting);
}

size_t RenderLoop::textureBytes() const { return renderer_ ? renderer_->textureBytes() : 0; }

void RenderLoop::applyEdits(std::vector<int64_t>* made_ns) {
  changes_.leaves.clear();
  changes_.split_roots.clear();
  changes_.converted.clear();
  frame_cuts_.clear();
  CutRecord r;
  size_t n = 0;
  while (buffer_.consumeEditFromRender(r)) {
    // Replaying the haptic thread's record on this copy reproduces its edit exactly.
    (void)carveSphere(llo_, tissues_, r, stats_.removed, &changes_);
    frame_cuts_.push_back(r);
    if (made_ns) made_ns->push_back(r.time_ns);
    ++n;
  }
  stats_.edits_applied += n;
  if (n > 0 && renderer_) {
    stats_.bytes_uploaded_for_cuts += renderer_->applyChanges(llo_, changes_.leaves, changes_.split_roots);
    stats_.frames_with_cuts++;
  }
}

void RenderLoop::resetTo(const Llo& llo) {
  llo_ = llo;
  stats_.removed = RemovalCounts{};
  stats_.last_tool = ToolState{};
  changes_.leaves.clear();
  changes_.split_roots.clear();
  changes_.converted.clear();
  frame_cuts_.clear();
  for (EyeState& e : eyes_) {
    e.valid = false;
    e.drawn_tool.clear();
  }
  if (ctx_) makeRenderer();
}

void RenderLoop::setTitle(const std::string& title) {
  if (ctx_ && !cfg_.headless) ctx_->setTitle(title);
}

bool RenderLoop::keyDown(LoopKey k) const {
  if (!ctx_ || cfg_.headless) return false;
  switch (k) {
    case LoopKey::kSpace: return ctx_->keyDown(GlContext::Key::kSpace);
    case LoopKey::kLeft: return ctx_->keyDown(GlContext::Key::kLeft);
    case LoopKey::kRight: return ctx_->keyDown(GlContext::Key::kRight);
    case LoopKey::kHome: return ctx_->keyDown(GlContext::Key::kHome);
    case LoopKey::kN: return ctx_->keyDown(GlContext::Key::kN);
    case LoopKey::kPlus: return ctx_->keyDown(GlContext::Key::kPlus);
    case LoopKey::kMinus: return ctx_->keyDown(GlContext::Key::kMinus);
  }
  return false;
}

void RenderLoop::drain() {
  ensureGl();
  applyEdits(nullptr);
}

std::vector<Instrument> RenderLoop::instruments() const {
  const ToolState& t = stats_.last_tool;
  const glm::dvec3 tip(t.proxy_mm[0], t.proxy_mm[1], t.proxy_mm[2]);
  if (t.tick == 0 && tip == glm::dvec3(0.0)) return {};
  // The shaft rises towards the microscope but comes in from the side, as a surgeon
  // holds it beside the optics, so that it does not hide the field end-on.
  const glm::dvec3 f = cfg_.microscope.forward();
  const glm::dvec3 right = glm::normalize(glm::cross(f, cfg_.microscope.up));
  const glm::dvec3 axis = glm::normalize(cfg_.microscope.eye + right * 80.0 - tip + glm::dvec3(0, 0, 1e-3));
  const glm::vec3 colour = t.safe ? glm::vec3(0.9f, 0.3f, 0.2f) : glm::vec3(0.78f, 0.8f, 0.85f);
  return {{&tool_mesh_, instrumentPose(tip, axis), colour}};
}

void RenderLoop::drawEye(int eye, const Camera& cam, const std::vector<Instrument>& inst, FrameTarget& target) {
  EyeState& e = eyes_[eye];
  Damage d;
  if (!cfg_.incremental || !e.valid) d.addFull();
  for (const CutRecord& c : frame_cuts_) {
    if (d.full()) break;
    addCutDamage(d, cam, llo_, c);
  }
  addConvertedDamage(d, cam, llo_, changes_);
  addInstrumentDamage(d, cam, e.drawn_tool);  // where the tool was: uncovered now
  addInstrumentDamage(d, cam, inst);          // where it is
  const double all = double(cam.width) * double(cam.height);
  // Past half the frame a partial redraw saves little: draw it all.
  const bool whole = d.full() || double(d.area()) > 0.5 * all;
  if (whole || !d.empty()) {
    target.setRegions(whole ? std::span<const ScreenRect>() : std::span<const ScreenRect>(d.rects(), size_t(d.count())));
    renderer_->draw(llo_, cam, inst, cfg_.step_mm, target);
    target.resolve();
    target.setRegions({});
  }
  if (eye == 0) {
    redrawn_sum_ += whole ? 1.0 : double(d.area()) / all;
    if (!whole) stats_.incremental_frames++;
  }
  e.valid = true;
  e.drawn_tool = inst;
}

void RenderLoop::frame(std::vector<int64_t>& made_ns) {
  const auto t0 = std::chrono::steady_clock::now();
  made_ns.clear();
  applyEdits(&made_ns);
  ToolState t;
  if (buffer_.consumeToolFromRender(t)) stats_.last_tool = t;
  const std::vector<Instrument> inst = instruments();
  if (micro_right_) {
    // Stereo pair: both eyes converge on the microscope target.
    const glm::dvec3 f = cfg_.microscope.forward();
    const glm::dvec3 right = glm::normalize(glm::cross(f, cfg_.microscope.up));
    Camera l = cfg_.microscope, r = cfg_.microscope;
    l.eye -= right * (cfg_.stereo_base_mm * 0.5);
    r.eye += right * (cfg_.stereo_base_mm * 0.5);
    drawEye(0, l, inst, *micro_);
    drawEye(1, r, inst, *micro_right_);
  } else {
    drawEye(0, cfg_.microscope, inst, *micro_);
  }
  if (!cfg_.headless) {
    // The supervisor's wider view, every third frame.
    if (stats_.frames % 3 == 0) {
      renderer_->draw(llo_, cfg_.supervisor, inst, cfg_.step_mm, *super_);
      super_->resolve();
    }
    // The stereo pair (or the one microscope view), then the supervisor's, side by side.
    const glm::ivec2 m(cfg_.microscope.width, cfg_.microscope.height);
    std::vector<GlContext::Tile> tiles{{micro_->resultFramebuffer(), m, {0, 0}}};
    if (micro_right_) tiles.push_back({micro_right_->resultFramebuffer(), m, {m.x, 0}});
    tiles.push_back({super_->resultFramebuffer(), {cfg_.supervisor.width, cfg_.supervisor.height},
                     {m.x * int(tiles.size()), 0}});
    ctx_->present(tiles);
  }
  gl::finish();
  const int64_t photon = monotonicNs();
  for (int64_t made : made_ns) stats_.cut_to_photon_ms.push_back(double(photon - made) * 1e-6);
  stats_.frame_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  stats_.frames++;
  stats_.redrawn_pixel_fraction = redrawn_sum_ / double(stats_.frames);
}

void RenderLoop::run(const std::function<bool()>& keep_going) {
  ensureGl();
  PeriodicClock clock(int64_t(1e9 / cfg_.hz));
  clock.start(monotonicNs());
  std::vector<int64_t> made_ns;
  made_ns.reserve(4096);
  while (keep_going()) {
    if (cfg_.stall_until_ns) {
      const int64_t until = cfg_.stall_until_ns->load();
      while (monotonicNs() < until) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (!cfg_.headless) {
      if (!ctx_->pollEvents()) break;
      mouse_depth_mm_ += ctx_->takeScroll() * kMmPerWheelStep;
      const bool dump_key = ctx_->keyDown(GlContext::Key::kB);
      if (dump_key && !dump_key_was_down_ && cfg_.blackbox) cfg_.blackbox->requestDump();
      dump_key_was_down_ = dump_key;
      const bool pause_key = ctx_->keyDown(GlContext::Key::kP);
      if (pause_key && !pause_key_was_down_ && cfg_.paused) cfg_.paused->store(!cfg_.paused->load());
      pause_key_was_down_ = pause_key;
      if (cfg_.mouse) {
        // The pointer over the microscope view picks a point at the wheel's depth
        // around the microscope target; the left button cuts.
        const glm::dvec2 pos = ctx_->cursorPos();
        glm::dvec3 o, d;
        cfg_.microscope.ray(std::clamp(pos.x, 0.0, double(cfg_.microscope.width - 1)),
                            std::clamp(pos.y, 0.0, double(cfg_.microscope.height - 1)), o, d);
        const double depth = glm::length(cfg_.microscope.target - cfg_.microscope.eye) + mouse_depth_mm_;
        const glm::dvec3 p = o + d * depth;
        cfg_.mouse->x_mm.store(p.x);
        cfg_.mouse->y_mm.store(p.y);
        cfg_.mouse->z_mm.store(p.z);
        cfg_.mouse->buttons.store(ctx_->leftButtonDown() ? kButtonCut : 0u);
      }
    }
    frame(made_ns);
    const PeriodicClock::Tick k = clock.waitNext();
    stats_.late_frames += k.skipped;
  }
}

Image RenderLoop::finishFrame() {
  ensureGl();
  std::vector<int64_t> made_ns;
  frame(made_ns);
  return micro_->read();
}

Image RenderLoop::snapshot(const Camera& cam) {
  ensureGl();
  FrameTarget target(cam.width, cam.height);
  renderer_->draw(llo_, cam, instruments(), cfg_.step_mm, target);
  return target.read();
}

}  // namespace microsim
