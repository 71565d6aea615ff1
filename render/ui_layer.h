#pragma once
// Dear ImGui (Debian's libimgui-dev 1.86) on one window: its own ImGui context, the
// GLFW platform backend fed by the window's events (GlContext forwards them, so that
// two windows each keep their own context), and the OpenGL 3 renderer backend drawing
// into the window's back buffer. Main (render) thread, with the window's GL context
// current; construction allocates, frames allocate inside ImGui.
#include "render/gl_context.h"

struct ImGuiContext;

namespace microsim {

class UiLayer final : public WindowListener {
 public:
  explicit UiLayer(GlContext& window);
  ~UiLayer() override;
  UiLayer(const UiLayer&) = delete;
  UiLayer& operator=(const UiLayer&) = delete;

  // Makes this layer's ImGui context current and starts a frame: ImGui:: calls until
  // endFrame() build this window's panels.
  void beginFrame();
  // Renders the panels into the window's back buffer (over what is there).
  void endFrame();
  // An ImGui texture id for a GL texture of a context shared with this window's.
  static void* textureId(unsigned gl_texture) noexcept;

  void onKey(int key, int scancode, int action, int mods) override;
  void onChar(unsigned codepoint) override;
  void onMouseButton(int button, int action, int mods) override;
  void onScroll(double dx, double dy) override;
  void onCursorEnter(bool entered) override;
  void onFocus(bool focused) override;
  bool wantsKeyboard() const override;
  bool wantsMouse() const override;

 private:
  class Current;  // makes ctx_ current for a scope
  GlContext& window_;
  ImGuiContext* ctx_ = nullptr;
};

}  // namespace microsim
