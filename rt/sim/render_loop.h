#pragma once
// The 30 Hz render thread (the main thread, which owns GL and any window): applies
// every edit from the scene buffer to its own LLO copy by replaying the haptic
// thread's CutRecords, re-uploads only the bricks they dirtied, draws the tool as an
// opaque instrument and the microscope view (a stereo pair in a window), and the
// supervisor's wider view. It may allocate and block; the haptic thread never waits
// for it.
#include <atomic>
#include <functional>
#include <memory>
#include <vector>

#include "devices/mouse_probe.h"
#include "rt/edit_ledger.h"
#include "render/atlas_borders.h"
#include "render/preintegration.h"
#include "render/camera.h"
#include "render/image.h"
#include "render/instruments.h"
#include "render/transfer_function.h"
#include "rt/blackbox.h"
#include "rt/latest_picture.h"
#include "rt/scene_buffer.h"
#include "rt/sim/controls.h"
#include "render/frame_governor.h"
#include "rt/sim/screens.h"
#include "scene/fluid/operating_field.h"
#include "scene/instruments/wear.h"
#include "scene/tissue.h"

namespace microsim {

class GlContext;
class OctantRenderer;
class FrameTarget;

struct RenderLoopConfig {
  double hz = 30.0;
  bool headless = true;
  Camera microscope;           // the trainee's magnified view
  Camera supervisor;           // the instructor's wider view
  double stereo_base_mm = 0.0; // > 0 in a window: left/right eyes this far apart
  double step_mm = 1.0;
  TransferFunction tf;
  Lighting lighting;           // both views (render/lighting.h)
  InstrumentKind tool = InstrumentKind::kProbe;
  InstrumentSize tool_size;  // [mm]
  struct OtherTool {
    InstrumentKind kind;
    InstrumentSize size;
  };
  std::vector<OtherTool> other_tools;  // tools 1.. (ToolState::tool picks the one drawn)
  size_t worn_bricks = 8192;  // MaterialField room: the haptic loop's (HapticConfig::worn_bricks), the same
  MouseInput* mouse = nullptr;  // window mode: the pointer drives this probe input
  std::atomic<int64_t>* stall_until_ns = nullptr;  // tests: the loop sleeps until then
  // Redraw only the damage rectangle (edited octants, the tool's old and new place)
  // of the microscope view while its camera and transfer function stay put.
  bool incremental = true;
  AtlasBorders atlas_borders = AtlasBorders::kCopied;  // render/brick_atlas.h
  Classification classification = Classification::kPre;  // the dense renderer's (render/preintegration.h)
  size_t texture_budget = 0;  // [bytes]; 0: kDefaultTextureBudget (render/octant_renderer.h)
  // Windows: the layout, stereo mode, sizes and monitors (rt/sim/screens.h). The eyes'
  // size replaces the microscope camera's in a window.
  DisplayConfig display;
  double convergence_mm = 0.0;     // stereo: the eyes converge this far along the view; 0: at its target
  const Llo* reset_llo = nullptr;  // a kReset record puts the view back to this (the session's start)
  // The operating field's newest picture (rt/field_loop.h), drawn in both views; nullptr: none.
  LatestPicture<FieldVoxel>* field = nullptr;
  ControlQueue* controls = nullptr;  // window: keys and the mouse's view gestures become commands here
  ScreenContent* content = nullptr;  // window: the HUD and console panels; nullptr: the views alone
  bool phase_timing = false;         // time each phase of a frame (a GL finish after each): timing runs
  // Windows: the frame-time governor (render/frame_governor.h) picks the eyes' render
  // scale. Its ceiling is the display's render_scale when given, else 1; off, the eyes
  // keep the display's fixed scale (0.5 on llvmpipe, 1 on a GPU, or render_scale).
  GovernorConfig governor;
  double console_hz = 10.0;  // windows: the console's band and panels refresh at this rate (the eyes at hz)
};

struct RenderStats {
  std::vector<double> frame_ms;       // draw + upload + finish, per frame
  std::vector<double> cut_to_photon_ms;
  uint64_t frames = 0, edits_applied = 0, frames_with_cuts = 0;
  uint64_t edits_lost = 0;  // records that never came or did not fit this copy (rt/edit_ledger.h)
  uint64_t bytes_uploaded_for_cuts = 0;
  uint64_t upload_calls_for_cuts = 0;  // the texture and buffer updates those bytes took (glTexSubImage3D, buffer writes)
  uint64_t field_pictures = 0, bytes_uploaded_for_field = 0;  // the operating field's pictures taken, and their uploads
  uint64_t late_frames = 0;
  uint64_t incremental_frames = 0;     // microscope frames redrawn in part
  uint64_t supervisor_frames = 0;      // frames that redrew the supervisor's view
  uint64_t resets = 0;                 // kReset records applied
  // With RenderLoopConfig::phase_timing, per frame [ms]: applying the edits and the
  // uploads, the microscope's eyes, the supervisor's band, and showing the windows
  // (composition, HUD and console, swaps).
  std::vector<double> phase_edits_ms, phase_eyes_ms, phase_supervisor_ms, phase_present_ms;
  double redrawn_pixel_fraction = 0;   // mean over all microscope frames (1: all full)
  // A paged brick atlas (render/octant_renderer.h): eye frames that drew some bricks as
  // their means (each is redrawn whole the next frame), and the bricks the last frame
  // showed so, over all its views.
  uint64_t frames_with_missing_bricks = 0;
  uint64_t bricks_missing_last_frame = 0;
  // Level of detail (render/level_of_detail.h): the coarsest level the eyes' and the
  // supervisor's last draws could sample (0: full detail).
  int eyes_max_level = 0, supervisor_max_level = 0;
  RemovalCounts removed;
  ToolState last_tool;
  // The frame-time governor (windows): the scale the eyes were last drawn at, and its
  // record (FrameGovernor::Stats); headless, neither is used.
  double render_scale = 1.0;
  bool governed = false;
  FrameGovernor::Stats governor;
  bool floor_warning = false;  // once: even the floor could not hold the frame rate
};

// Keys a caller of run() may read between frames (a window's; never down headless).
enum class LoopKey { kSpace, kLeft, kRight, kHome, kN, kPlus, kMinus };

class RenderLoop {
 public:
  RenderLoop(Llo& llo, const TissueTable& tissues, SceneBuffer& buffer, RenderLoopConfig cfg);
  ~RenderLoop();
  // Creates the GL context, or opens the windows (GlError when they cannot be had: no
  // display, no such monitor, no stereo visual). run() does it when not done before.
  void open() { ensureGl(); }
  // Runs frames until keep_going() is false (checked once per frame) or the window
  // closes. Creates the GL context on the calling thread.
  void run(const std::function<bool()>& keep_going);
  // Applies whatever edits are still queued (after the haptic thread stopped).
  void drain();
  // Draws one more frame as run() does (incremental when it can) and returns the
  // microscope view as the trainee sees it (left eye in stereo).
  Image finishFrame();
  // Draws `cam` with the current state into an image (after run()).
  Image snapshot(const Camera& cam);
  const RenderStats& stats() const noexcept { return stats_; }
  // Between frames (from keep_going): puts the view back to `llo` (a copy, same pools),
  // uploading it whole; edits still queued must have been drained first. The replay's
  // backward scrub.
  void resetTo(const Llo& llo);
  bool keyDown(LoopKey k) const;
  void setTitle(const std::string& title);  // a window's; nothing headless
  size_t textureBytes() const;
  // The renderer's texture budget [bytes], whether its atlas pages, and the bricks it
  // sent into slots and evicted from them (0 unless paged).
  size_t textureBudget() const;
  bool paged() const;
  size_t bricksPagedIn() const;
  size_t bricksEvicted() const;
  // The renderer's kind and classification ("dense", "pre", ...); "" before open().
  std::string proxiesName() const;
  std::string classificationName() const;
  // The dense scan's mip levels and the coarsest that holds its detail (1 and 0 for the
  // atlas kinds); 0 before open().
  int lodLevels() const;
  int detailLevel() const;

  // The trainee's microscope, between frames (main thread; the next frame redraws in
  // full). Zoom, focus, move, projection and home (ControlCommand's view commands).
  void applyView(const ControlCommand& c);
  const Camera& microscope() const noexcept { return cfg_.microscope; }
  // Planning mode: a label hidden or shown in both views from the next frame.
  void setLabelVisible(uint8_t label, bool visible);
  bool labelVisible(uint8_t label) const noexcept { return cfg_.tf.visible(label); }
  const TransferFunction& transferFunction() const noexcept { return cfg_.tf; }
  // Windows: the next frame also writes PREFIXmicroscope.png and PREFIXconsole.png;
  // the files written so far are in screenshotFiles().
  void requestScreenshot(const std::string& prefix) { shot_prefix_ = prefix; }
  const std::vector<std::string>& screenshotFiles() const noexcept { return shot_files_; }
  // Draws and shows one more frame, writing the screenshots (windows; nothing headless).
  void screenshotNow(const std::string& prefix);
  Screens* screens() noexcept { return screens_.get(); }
  // A window full screen or back (windows only); the eyes follow from the next frame.
  void toggleFullscreen(int window) {
    if (screens_) screens_->toggleFullscreen(window);
  }

 private:
  void ensureGl();
  void makeRenderer();  // the octant renderer over llo_, with the view's TF and light
  void applyEdits(std::vector<int64_t>* made_ns);
  void applyField();  // the field's newest picture to the renderer, its blocks as damage
  std::vector<Instrument> instruments() const;
  void frame(std::vector<int64_t>& made_ns);
  void handleInput();
  void resizeEyes(glm::ivec2 eye);
  void invalidateEyes();
  // After a frame in a window: tells the governor what it cost, and resizes the eyes
  // when it picks another scale.
  void governFrame(double frame_ms);
  Camera eyeCamera(int eye) const;

  Llo& llo_;
  const TissueTable& tissues_;
  SceneBuffer& buffer_;
  RenderLoopConfig cfg_;
  RenderStats stats_;
  EditLedger ledger_;
  // The partly worn voxels of this copy, kept as the haptic thread's are (wear.h).
  std::unique_ptr<MaterialField> material_;
  Mesh tool_mesh_;
  std::vector<Mesh> other_meshes_;
  std::unique_ptr<GlContext> ctx_;   // headless
  std::unique_ptr<Screens> screens_; // windows
  GlContext* gl_ = nullptr;          // whichever of the two
  Camera home_;                      // the scenario's microscope view
  std::string shot_prefix_;
  std::vector<std::string> shot_files_;
  glm::dvec2 drag_from_{-1.0};
  uint64_t missing_this_frame_ = 0;  // bricks drawn as their means, all views of this frame
  std::unique_ptr<OctantRenderer> renderer_;
  std::unique_ptr<FrameTarget> micro_, micro_right_, super_;
  CutChanges changes_;
  // Incremental microscope frames: per eye, whether the target holds a complete
  // frame of the current view, and where the tool was drawn in it.
  struct EyeState {
    bool valid = false;
    std::vector<Instrument> drawn_tool;
  };
  EyeState eyes_[2];
  FrameGovernor governor_;
  bool changed_ = true;  // this frame: a cut, the tool, the view or the window changed the picture
  std::vector<Instrument> last_inst_;  // the tools as the last frame had them
  uint64_t super_bands_drawn_ = 0;     // the supervisor's bands, one each time it is drawn
  std::vector<CutRecord> frame_cuts_;  // the cuts applied this frame
  // The field's blocks that changed this frame, as spheres: redrawn where they show,
  // but not a change for the governor (a pool rising slowly is drawn at full scale).
  std::vector<CutRecord> field_damage_;
  uint64_t field_version_ = 0;         // the field's picture the renderer holds
  double redrawn_sum_ = 0.0;
  void drawEye(int eye, const Camera& cam, const std::vector<Instrument>& inst, FrameTarget& target);
  double mouse_depth_mm_ = 0.0;

};

}  // namespace microsim
