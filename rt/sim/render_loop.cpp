#include "rt/sim/render_loop.h"

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <thread>

#include "render/gl_util.h"
#include "render/octant_renderer.h"
#include "render/screen_region.h"
#include "rt/periodic.h"

namespace microsim {
namespace {
constexpr double kMmPerWheelStep = 1.0;  // the mouse probe's depth per wheel step
constexpr int kSuperBands = 4;           // the supervisor view is redrawn in this many bands

bool sameInstruments(const std::vector<Instrument>& a, const std::vector<Instrument>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].mesh != b[i].mesh || a[i].model != b[i].model || a[i].color != b[i].color) return false;
  return true;
}
}  // namespace

RenderLoop::RenderLoop(Llo& llo, const TissueTable& tissues, SceneBuffer& buffer, RenderLoopConfig cfg)
    : llo_(llo), tissues_(tissues), buffer_(buffer), cfg_(std::move(cfg)),
      material_(std::make_unique<MaterialField>(llo, cfg_.worn_bricks)),
      tool_mesh_(makeInstrumentMesh(cfg_.tool, cfg_.tool_size)) {
  changes_.leaves.reserve(4096);
  changes_.split_roots.reserve(1024);
  changes_.converted.reserve(4096);
  frame_cuts_.reserve(4096);
  for (const RenderLoopConfig::OtherTool& t : cfg_.other_tools) other_meshes_.push_back(makeInstrumentMesh(t.kind, t.size));
}

RenderLoop::~RenderLoop() {
  // GL objects go before the context that owns them.
  if (gl_) gl_->makeCurrent();
  renderer_.reset();
  micro_.reset();
  micro_right_.reset();
  super_.reset();
  screens_.reset();
  ctx_.reset();
}

void RenderLoop::ensureGl() {
  if (gl_) return;
  home_ = cfg_.microscope;
  if (cfg_.headless) {
    ctx_ = GlContext::createHeadless();
    gl_ = ctx_.get();
  } else {
    screens_ = std::make_unique<Screens>(cfg_.display, glm::ivec2(cfg_.supervisor.width, cfg_.supervisor.height));
    gl_ = &screens_->gl();
  }
  makeRenderer();
  const bool two_eyes = !cfg_.headless && screens_->stereo() && cfg_.stereo_base_mm > 0;
  // The display's fixed scale (render_scale, or 0.5 on llvmpipe and 1 on a GPU): the
  // supervisor's, and the eyes' with the governor off. On, the governor starts the eyes
  // at its ceiling (render_scale when given, else full) and takes them down as it must.
  const double fixed_scale = screens_ ? screens_->renderScale() : 1.0;
  if (screens_) {
    GovernorConfig g = cfg_.governor;
    g.max_scale = !g.enabled ? fixed_scale : cfg_.display.render_scale > 0.0 ? cfg_.display.render_scale : 1.0;
    g.min_scale = std::min(g.min_scale, g.max_scale);
    governor_ = FrameGovernor(g);
    screens_->setRenderScale(governor_.scale());
    stats_.governed = g.enabled;
  }
  const glm::ivec2 eye = cfg_.headless ? glm::ivec2(cfg_.microscope.width, cfg_.microscope.height) : screens_->eyeRenderSize();
  if (!two_eyes) cfg_.stereo_base_mm = 0.0;
  resizeEyes(eye);
  home_.width = eye.x;
  home_.height = eye.y;
  if (screens_) {
    // The console's view at the display's fixed scale; the console scales it up.
    const double k = fixed_scale;
    cfg_.supervisor.width = std::max(16, int(std::lround(cfg_.supervisor.width * k)));
    cfg_.supervisor.height = std::max(16, int(std::lround(cfg_.supervisor.height * k)));
  }
  super_ = std::make_unique<FrameTarget>(cfg_.supervisor.width, cfg_.supervisor.height);
}

void RenderLoop::resizeEyes(glm::ivec2 eye) {
  cfg_.microscope.width = eye.x;
  cfg_.microscope.height = eye.y;
  micro_ = std::make_unique<FrameTarget>(eye.x, eye.y);
  micro_right_.reset();
  if (cfg_.stereo_base_mm > 0) micro_right_ = std::make_unique<FrameTarget>(eye.x, eye.y);
  invalidateEyes();
}

void RenderLoop::invalidateEyes() {
  for (EyeState& e : eyes_) {
    e.valid = false;
    e.drawn_tool.clear();
  }
  changed_ = true;
}

void RenderLoop::governFrame(double frame_ms) {
  if (!screens_) return;
  const double drawn = screens_->renderScale();
  stats_.render_scale = drawn;
  governor_.frameDone(frame_ms, drawn, changed_);
  changed_ = false;
  stats_.governor = governor_.stats();
  if (governor_.takeFloorWarning()) {
    stats_.floor_warning = true;
    std::fprintf(stderr,
                 "microsim: the microscope view cannot hold %.0f frames a second on this machine even at render "
                 "scale %.2f (--min-render-scale)\n",
                 1000.0 / governor_.config().budget_ms, governor_.config().min_scale);
  }
  const double next = governor_.scale();
  if (next == drawn) return;
  // A new scale: the eyes' targets at the new size, redrawn whole. The governor's own
  // change is not a change in the scene.
  screens_->setRenderScale(next);
  resizeEyes(screens_->eyeRenderSize());
  changed_ = false;
}

void RenderLoop::makeRenderer() {
  field_version_ = 0;  // a new renderer takes the field's picture afresh
  renderer_ =
      std::make_unique<OctantRenderer>(llo_, Proxies::kAuto, 0, cfg_.atlas_borders,
                                       cfg_.texture_budget ? cfg_.texture_budget : kDefaultTextureBudget);
  renderer_->setTransferFunction(llo_, cfg_.tf);
  renderer_->setLighting(cfg_.lighting);
  renderer_->prepareLighting(llo_);  // before the session starts, not in its first frame
  if (renderer_->proxies() == Proxies::kDense) renderer_->setClassification(cfg_.classification);
}

size_t RenderLoop::textureBytes() const { return renderer_ ? renderer_->textureBytes() : 0; }
size_t RenderLoop::textureBudget() const { return renderer_ ? renderer_->textureBudget() : 0; }
bool RenderLoop::paged() const { return renderer_ && renderer_->paged(); }
size_t RenderLoop::bricksPagedIn() const { return renderer_ ? renderer_->bricksPagedIn() : 0; }
size_t RenderLoop::bricksEvicted() const { return renderer_ ? renderer_->bricksEvicted() : 0; }
int RenderLoop::lodLevels() const { return renderer_ ? renderer_->levelsHeld() : 0; }
int RenderLoop::detailLevel() const { return renderer_ ? renderer_->detailLevel() : 0; }
std::string RenderLoop::proxiesName() const { return renderer_ ? microsim::proxiesName(renderer_->proxies()) : ""; }
std::string RenderLoop::classificationName() const {
  return renderer_ ? microsim::classificationName(renderer_->classification()) : "";
}

void RenderLoop::applyEdits(std::vector<int64_t>* made_ns) {
  changes_.leaves.clear();
  changes_.split_roots.clear();
  changes_.converted.clear();
  frame_cuts_.clear();
  CutRecord r;
  size_t n = 0;
  while (buffer_.consumeEditFromRender(r)) {
    if (r.kind == CutRecord::kReset) {
      // The session's reset, at its place in the stream: the scene before it is gone, but
      // what was removed stays counted, as the haptic thread counts it.
      if (cfg_.reset_llo) {
        const RemovalCounts removed = stats_.removed;
        resetTo(*cfg_.reset_llo);
        stats_.removed = removed;
      }
      stats_.resets++;
      ledger_.onRecord(r, EditStatus::kOk);
      ++n;
      continue;
    }
    // Replaying the haptic thread's record on this copy reproduces its edit exactly; one
    // that does not fit this copy's pools, or one that never came, is an edit lost.
    ledger_.onRecord(r, applyCut(llo_, material_.get(), tissues_, r, stats_.removed, &changes_));
    frame_cuts_.push_back(r);
    if (made_ns) made_ns->push_back(r.time_ns);
    ++n;
  }
  stats_.edits_applied += n;
  stats_.edits_lost = ledger_.lost();
  if (n > 0 && renderer_) {
    const size_t calls = renderer_->uploadCallsTotal();
    stats_.bytes_uploaded_for_cuts += renderer_->applyChanges(llo_, changes_.leaves, changes_.split_roots);
    stats_.upload_calls_for_cuts += renderer_->uploadCallsTotal() - calls;
    stats_.frames_with_cuts++;
  }
}

void RenderLoop::applyField() {
  field_damage_.clear();
  if (!cfg_.field || !renderer_) return;
  uint64_t version = 0;
  const std::vector<FieldVoxel>& pic = cfg_.field->take(&version);
  if (version == field_version_) return;
  field_version_ = version;
  size_t bytes = 0;
  if (!renderer_->setField(pic, &bytes)) return;
  stats_.field_pictures++;
  stats_.bytes_uploaded_for_field += bytes;
  // Each block that changed is damage, as a cut's sphere is.
  const FluidVolume* f = renderer_->fluid();
  const glm::dvec3 sp = llo_.meta().spacing_mm;
  const double edge = double(f->blockEdge());
  for (const glm::ivec3& lo : f->changedBlocks()) {
    CutRecord r;
    const glm::dvec3 c = (glm::dvec3(lo) + 0.5 * edge) * sp;
    for (int a = 0; a < 3; ++a) r.centre_mm[a] = float(c[a]);
    r.radius_mm = float(0.8660254 * edge * std::max({sp.x, sp.y, sp.z}) + std::max({sp.x, sp.y, sp.z}));
    r.kind = CutRecord::kField;
    field_damage_.push_back(r);
  }
}

void RenderLoop::resetTo(const Llo& llo) {
  llo_ = llo;
  material_->clear();
  stats_.removed = RemovalCounts{};
  stats_.last_tool = ToolState{};
  changes_.leaves.clear();
  changes_.split_roots.clear();
  changes_.converted.clear();
  frame_cuts_.clear();
  invalidateEyes();
  if (gl_) makeRenderer();
}

void RenderLoop::applyView(const ControlCommand& c) {
  Camera& m = cfg_.microscope;
  const glm::dvec3 f = m.forward();
  const glm::dvec3 right = glm::normalize(glm::cross(f, m.up));
  const glm::dvec3 up = glm::cross(right, f);
  switch (c.what) {
    case Command::kZoom:
      m.fov_deg = std::clamp(m.fov_deg * c.amount, 1.0, 90.0);
      m.ortho_height_mm = std::clamp(m.ortho_height_mm * c.amount, 5.0, 2000.0);
      break;
    case Command::kFocus:
      m.eye += f * c.amount;
      m.target += f * c.amount;
      break;
    case Command::kMove:
      m.eye += right * c.amount + up * c.amount2;
      m.target += right * c.amount + up * c.amount2;
      break;
    case Command::kToggleProjection: {
      // Parallel shows the height the perspective view shows at its target.
      const double d = glm::length(m.target - m.eye);
      if (m.projection == Projection::kPerspective) {
        m.projection = Projection::kParallel;
        m.ortho_height_mm = 2.0 * d * std::tan(glm::radians(m.fov_deg) * 0.5);
      } else {
        m.projection = Projection::kPerspective;
        m.fov_deg = std::clamp(glm::degrees(2.0 * std::atan(m.ortho_height_mm * 0.5 / d)), 1.0, 90.0);
      }
      break;
    }
    case Command::kViewHome: {
      const int w = m.width, h = m.height;
      m = home_;
      m.width = w;
      m.height = h;
      break;
    }
    default: return;
  }
  invalidateEyes();
}

void RenderLoop::setLabelVisible(uint8_t label, bool visible) {
  if (cfg_.tf.visible(label) == visible) return;
  cfg_.tf.setVisible(label, visible);
  if (renderer_) renderer_->setTransferFunction(llo_, cfg_.tf);
  invalidateEyes();
}

void RenderLoop::screenshotNow(const std::string& prefix) {
  if (cfg_.headless) return;
  ensureGl();
  requestScreenshot(prefix);
  std::vector<int64_t> made_ns;
  frame(made_ns);
}

void RenderLoop::setTitle(const std::string& title) {
  if (screens_) screens_->setTitles(title, "microsim: supervisor console | " + title.substr(title.find(':') + 1));
}

bool RenderLoop::keyDown(LoopKey k) const {
  if (!screens_) return false;
  GlContext& w = screens_->microscopeWindow();
  switch (k) {
    case LoopKey::kSpace: return w.keyDown(GlContext::Key::kSpace);
    case LoopKey::kLeft: return w.keyDown(GlContext::Key::kLeft);
    case LoopKey::kRight: return w.keyDown(GlContext::Key::kRight);
    case LoopKey::kHome: return w.keyDown(GlContext::Key::kHome);
    case LoopKey::kN: return w.keyDown(GlContext::Key::kN);
    case LoopKey::kPlus: return w.keyDown(GlContext::Key::kPlus);
    case LoopKey::kMinus: return w.keyDown(GlContext::Key::kMinus);
  }
  return false;
}

void RenderLoop::drain() {
  ensureGl();
  applyEdits(nullptr);
  applyField();
}

std::vector<Instrument> RenderLoop::instruments() const {
  const ToolState& t = stats_.last_tool;
  const glm::dvec3 tip(t.tool_scene_mm[0], t.tool_scene_mm[1], t.tool_scene_mm[2]);
  if (t.tick == 0 && tip == glm::dvec3(0.0)) return {};
  // The shaft drawn is the shaft that touches: along the axis the haptic thread's contact
  // uses (the device's, or up the microscope's axis for a device without orientation).
  glm::dvec3 axis(t.axis_scene[0], t.axis_scene[1], t.axis_scene[2]);
  axis = glm::length(axis) > 0.5 ? glm::normalize(axis) : glm::dvec3(0.0, 0.0, 1.0);
  const glm::vec3 colour = t.safe ? glm::vec3(0.9f, 0.3f, 0.2f) : glm::vec3(0.78f, 0.8f, 0.85f);
  const Mesh* mesh = t.tool > 0 && size_t(t.tool) <= other_meshes_.size() ? &other_meshes_[t.tool - 1] : &tool_mesh_;
  return {{mesh, instrumentPose(tip, axis), colour}};
}

void RenderLoop::drawEye(int eye, const Camera& cam, const std::vector<Instrument>& inst, FrameTarget& target) {
  EyeState& e = eyes_[eye];
  Damage d;
  if (!cfg_.incremental || !e.valid) d.addFull();
  for (const std::vector<CutRecord>* list : {&frame_cuts_, &field_damage_})
    for (const CutRecord& c : *list) {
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
    stats_.eyes_max_level = renderer_->maxLevelDrawn();
    target.resolve();
    target.setRegions({});
    missing_this_frame_ += renderer_->bricksMissing();
  }
  if (eye == 0) {
    redrawn_sum_ += whole ? 1.0 : double(d.area()) / all;
    if (!whole) stats_.incremental_frames++;
  }
  // A paged atlas drew some bricks this view reached as their means: the next frame
  // redraws the view whole, with them resident.
  const bool missing = (whole || !d.empty()) && renderer_->bricksMissing() > 0;
  if (missing && eye == 0) stats_.frames_with_missing_bricks++;
  e.valid = !missing;
  e.drawn_tool = inst;
}

void RenderLoop::frame(std::vector<int64_t>& made_ns) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  // Phase timing (cfg_.phase_timing): finish the GL work of each phase before timing
  // it. lap() gives the milliseconds since the last lap.
  auto last = t0;
  auto lap = [&] {
    if (!cfg_.phase_timing) return 0.0;
    gl::finish();
    const auto now = Clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - last).count();
    last = now;
    return ms;
  };
  auto mark = [&](std::vector<double>& into) {
    if (cfg_.phase_timing) into.push_back(lap());
  };
  made_ns.clear();
  applyEdits(&made_ns);
  applyField();
  renderer_->beginFrame();  // the eyes and the supervisor's band: one frame of a paged atlas
  missing_this_frame_ = 0;
  ToolState t;
  if (buffer_.consumeToolFromRender(t)) stats_.last_tool = t;
  const std::vector<Instrument> inst = instruments();
  if (!frame_cuts_.empty() || !sameInstruments(inst, last_inst_)) changed_ = true;
  last_inst_ = inst;
  mark(stats_.phase_edits_ms);
  drawEye(0, eyeCamera(0), inst, *micro_);
  if (micro_right_) drawEye(1, eyeCamera(1), inst, *micro_right_);
  mark(stats_.phase_eyes_ms);
  // The supervisor's wider view, a quarter of its rows each time it is drawn, so that
  // its cost (translucent, the whole head) is spread evenly instead of stalling every
  // third frame; it is whole again every kSuperBands draws (0.4 s at the console's 10 Hz).
  const bool console_window = screens_ && !screens_->singleWindow();
  const int console_every = console_window ? std::max(1, int(std::lround(cfg_.hz / std::max(1.0, cfg_.console_hz)))) : 1;
  auto supervisorBand = [&] {
    // A paged atlas: the other bands' bricks and the eyes' stay.
    renderer_->setEvictionAge(kSuperBands * console_every);
    const int band = int(super_bands_drawn_++ % kSuperBands);
    const int h = cfg_.supervisor.height, y0 = h * band / kSuperBands, y1 = h * (band + 1) / kSuperBands;
    const ScreenRect rect{0, y0, cfg_.supervisor.width, y1};
    if (stats_.frames > 0) super_->setRegions(std::span<const ScreenRect>(&rect, 1));  // the first frame: all of it
    renderer_->draw(llo_, cfg_.supervisor, inst, cfg_.step_mm, *super_);
    stats_.supervisor_max_level = renderer_->maxLevelDrawn();
    missing_this_frame_ += renderer_->bricksMissing();
    super_->resolve();
    super_->setRegions({});
    renderer_->setEvictionAge(1);
    if (band == kSuperBands - 1) stats_.supervisor_frames++;
    mark(stats_.phase_supervisor_ms);
  };
  // In windows the trainee's view goes to the screen first, and its swap is the
  // photon; then the supervisor's band is drawn and the console shown. (In the single
  // layout the console is in the microscope window, so its band comes first.)
  const std::string shot = std::exchange(shot_prefix_, {});
  double present_ms = 0.0;
  if (screens_) {
    if (screens_->singleWindow()) supervisorBand();
    const std::vector<std::string> files =
        screens_->presentMicroscope(micro_->resultTexture(), micro_right_ ? micro_right_->resultTexture() : 0,
                                    super_->resultTexture(), cfg_.content, shot);
    shot_files_.insert(shot_files_.end(), files.begin(), files.end());
    present_ms += lap();
  }
  gl::finish();
  const int64_t photon = monotonicNs();
  for (int64_t made : made_ns) stats_.cut_to_photon_ms.push_back(double(photon - made) * 1e-6);
  // The instructor's console costs less than the trainee's view: its band and panels at
  // console_hz (10 by default), after the microscope's swap (and on a screenshot's frame).
  if (console_window && (stats_.frames % uint64_t(console_every) == 0 || !shot.empty())) {
    supervisorBand();
    const std::vector<std::string> files = screens_->presentConsole(super_->resultTexture(), cfg_.content, shot);
    shot_files_.insert(shot_files_.end(), files.begin(), files.end());
    present_ms += lap();
  }
  if (screens_ && cfg_.phase_timing) stats_.phase_present_ms.push_back(present_ms);
  stats_.bricks_missing_last_frame = missing_this_frame_;
  stats_.frame_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  stats_.frames++;
  stats_.redrawn_pixel_fraction = redrawn_sum_ / double(stats_.frames);
}

void RenderLoop::handleInput() {
  GlContext& w = screens_->microscopeWindow();
  for (const GlContext::KeyPress& k : screens_->takeKeyPresses())
    if (const std::optional<ControlCommand> c = commandForKey(k); c && cfg_.controls) cfg_.controls->push(*c);
  // The wheel: Ctrl zooms, Shift focuses; alone it is the mouse probe's depth, or zoom.
  const double wheel = w.takeScroll();
  if (wheel != 0.0 && cfg_.controls) {
    if (w.shiftDown()) cfg_.controls->push({Command::kFocus, 0, -wheel * kFocusStepMm});
    else if (w.ctrlDown() || !cfg_.mouse) cfg_.controls->push({Command::kZoom, 0, std::pow(kZoomStep, -wheel)});
    else mouse_depth_mm_ += wheel * kMmPerWheelStep;
  } else if (wheel != 0.0) {
    mouse_depth_mm_ += wheel * kMmPerWheelStep;
  }
  // A right drag moves the microscope: the field follows the pointer.
  const glm::dvec2 pos = screens_->cursorInEye();
  if (w.rightButtonDown() && cfg_.controls) {
    if (drag_from_.x >= 0.0 && pos != drag_from_) {
      const Camera& m = cfg_.microscope;
      const double field_mm = m.projection == Projection::kParallel
                                  ? m.ortho_height_mm
                                  : 2.0 * glm::length(m.target - m.eye) * std::tan(glm::radians(m.fov_deg) * 0.5);
      const double mm_per_px = field_mm / double(m.height);
      const glm::dvec2 d = (pos - drag_from_) * mm_per_px;
      cfg_.controls->push({Command::kMove, 0, -d.x, d.y});
    }
    drag_from_ = pos;
  } else {
    drag_from_ = glm::dvec2(-1.0);
  }
  if (cfg_.mouse) {
    // The pointer over the microscope view picks a point at the wheel's depth around
    // the microscope target; the left button cuts.
    glm::dvec3 o, d;
    cfg_.microscope.ray(pos.x, pos.y, o, d);
    const double depth = glm::length(cfg_.microscope.target - cfg_.microscope.eye) + mouse_depth_mm_;
    const glm::dvec3 p = o + d * depth;
    cfg_.mouse->x_mm.store(p.x);
    cfg_.mouse->y_mm.store(p.y);
    cfg_.mouse->z_mm.store(p.z);
    cfg_.mouse->buttons.store(w.leftButtonDown() ? kButtonCut : 0u);
  }
  // The window resized: the eyes follow.
  const glm::ivec2 eye = screens_->eyeRenderSize();
  if (eye.x != cfg_.microscope.width || eye.y != cfg_.microscope.height) resizeEyes(eye);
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
    if (screens_) {
      if (!screens_->poll()) break;
      handleInput();
    }
    frame(made_ns);
    governFrame(stats_.frame_ms.back());
    const PeriodicClock::Tick k = clock.waitNext();
    stats_.late_frames += k.skipped;
  }
}

Camera RenderLoop::eyeCamera(int eye) const {
  if (!micro_right_) return cfg_.microscope;
  // Stereo pair: the eyes a base apart, converging on the focal point.
  const Camera& m = cfg_.microscope;
  const glm::dvec3 f = m.forward();
  const glm::dvec3 right = glm::normalize(glm::cross(f, m.up));
  Camera c = m;
  c.eye += right * (cfg_.stereo_base_mm * (eye == 0 ? -0.5 : 0.5));
  if (cfg_.convergence_mm > 0.0) c.target = m.eye + f * cfg_.convergence_mm;
  return c;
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
  renderer_->drawSettled(llo_, cam, instruments(), cfg_.step_mm, target);
  return target.read();
}

}  // namespace microsim
