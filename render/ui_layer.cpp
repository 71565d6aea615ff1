#include "render/ui_layer.h"

#include <cstdint>

#include "render/gl_util.h"

#include "imgui.h"
#include "imgui_impl_glfw.h"
#include "imgui_impl_opengl3.h"

namespace microsim {

class UiLayer::Current {
 public:
  explicit Current(ImGuiContext* c) : prev_(ImGui::GetCurrentContext()) { ImGui::SetCurrentContext(c); }
  ~Current() { ImGui::SetCurrentContext(prev_); }

 private:
  ImGuiContext* prev_;
};

UiLayer::UiLayer(GlContext& window) : window_(window) {
  IMGUI_CHECKVERSION();
  ImGuiContext* prev = ImGui::GetCurrentContext();
  ctx_ = ImGui::CreateContext();
  ImGui::SetCurrentContext(ctx_);
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // no imgui.ini beside the user's files
  io.LogFilename = nullptr;
  ImGui::StyleColorsDark();
  ImGui::GetStyle().WindowRounding = 3.0f;
  ImGui::GetStyle().Alpha = 0.92f;
  // The window's events come through GlContext (install_callbacks false), one context each.
  const bool ok = ImGui_ImplGlfw_InitForOpenGL(window_.window(), false) && ImGui_ImplOpenGL3_Init("#version 450");
  ImGui::SetCurrentContext(prev);
  if (!ok) throw GlError("Dear ImGui cannot initialise its GLFW / OpenGL 3 backends");
  window_.setListener(this);
}

UiLayer::~UiLayer() {
  window_.setListener(nullptr);
  window_.makeCurrent();
  // Whatever was current goes back, unless it was this layer's own context: ImGui's
  // global would then point at freed memory, and the next CreateContext counts its
  // allocations there (a write into whatever the heap had put in its place: Mesa's
  // objects, which crashed in glfwDestroyWindow a session later).
  ImGuiContext* prev = ImGui::GetCurrentContext();
  ImGui::SetCurrentContext(ctx_);
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext(ctx_);
  ImGui::SetCurrentContext(prev == ctx_ ? nullptr : prev);
}

void UiLayer::beginFrame() {
  ImGui::SetCurrentContext(ctx_);
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
}

void UiLayer::endFrame() {
  ImGui::SetCurrentContext(ctx_);
  ImGui::Render();
  const glm::ivec2 fb = window_.framebufferSize();
  glViewport(0, 0, fb.x, fb.y);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

void* UiLayer::textureId(unsigned gl_texture) noexcept {
  return reinterpret_cast<void*>(static_cast<intptr_t>(gl_texture));
}

void UiLayer::onKey(int key, int scancode, int action, int mods) {
  Current c(ctx_);
  ImGui_ImplGlfw_KeyCallback(window_.window(), key, scancode, action, mods);
}
void UiLayer::onChar(unsigned cp) {
  Current c(ctx_);
  ImGui_ImplGlfw_CharCallback(window_.window(), cp);
}
void UiLayer::onMouseButton(int button, int action, int mods) {
  Current c(ctx_);
  ImGui_ImplGlfw_MouseButtonCallback(window_.window(), button, action, mods);
}
void UiLayer::onScroll(double dx, double dy) {
  Current c(ctx_);
  ImGui_ImplGlfw_ScrollCallback(window_.window(), dx, dy);
}
void UiLayer::onCursorEnter(bool entered) {
  Current c(ctx_);
  ImGui_ImplGlfw_CursorEnterCallback(window_.window(), entered ? 1 : 0);
}
void UiLayer::onFocus(bool focused) {
  Current c(ctx_);
  ImGui_ImplGlfw_WindowFocusCallback(window_.window(), focused ? 1 : 0);
}
bool UiLayer::wantsKeyboard() const {
  Current c(ctx_);
  return ImGui::GetIO().WantTextInput;
}
bool UiLayer::wantsMouse() const {
  Current c(ctx_);
  return ImGui::GetIO().WantCaptureMouse;
}

}  // namespace microsim
