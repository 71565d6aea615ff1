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
#include "render/atlas_borders.h"
#include "render/camera.h"
#include "render/image.h"
#include "render/instruments.h"
#include "render/transfer_function.h"
#include "rt/blackbox.h"
#include "rt/scene_buffer.h"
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
  MouseInput* mouse = nullptr;  // window mode: the pointer drives this probe input
  std::atomic<int64_t>* stall_until_ns = nullptr;  // tests: the loop sleeps until then
  // Redraw only the damage rectangle (edited octants, the tool's old and new place)
  // of the microscope view while its camera and transfer function stay put.
  bool incremental = true;
  AtlasBorders atlas_borders = AtlasBorders::kCopied;  // render/brick_atlas.h
  BlackBox* blackbox = nullptr;  // window: the B key asks it for a dump
  std::atomic<bool>* paused = nullptr;  // window: the P key toggles it (the session's pause)
};

struct RenderStats {
  std::vector<double> frame_ms;       // draw + upload + finish, per frame
  std::vector<double> cut_to_photon_ms;
  uint64_t frames = 0, edits_applied = 0, frames_with_cuts = 0;
  uint64_t bytes_uploaded_for_cuts = 0;
  uint64_t late_frames = 0;
  uint64_t incremental_frames = 0;     // microscope frames redrawn in part
  double redrawn_pixel_fraction = 0;   // mean over all microscope frames (1: all full)
  RemovalCounts removed;
  ToolState last_tool;
};

// Keys a caller of run() may read between frames (a window's; never down headless).
enum class LoopKey { kSpace, kLeft, kRight, kHome, kN, kPlus, kMinus };

class RenderLoop {
 public:
  RenderLoop(Llo& llo, const TissueTable& tissues, SceneBuffer& buffer, RenderLoopConfig cfg);
  ~RenderLoop();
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

 private:
  void ensureGl();
  void makeRenderer();  // the octant renderer over llo_, with the view's TF and light
  void applyEdits(std::vector<int64_t>* made_ns);
  std::vector<Instrument> instruments() const;
  void frame(std::vector<int64_t>& made_ns);

  Llo& llo_;
  const TissueTable& tissues_;
  SceneBuffer& buffer_;
  RenderLoopConfig cfg_;
  RenderStats stats_;
  Mesh tool_mesh_;
  std::unique_ptr<GlContext> ctx_;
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
  std::vector<CutRecord> frame_cuts_;  // the cuts applied this frame
  double redrawn_sum_ = 0.0;
  void drawEye(int eye, const Camera& cam, const std::vector<Instrument>& inst, FrameTarget& target);
  double mouse_depth_mm_ = 0.0;
  bool dump_key_was_down_ = false, pause_key_was_down_ = false;
};

}  // namespace microsim
