#include "render/screen_compose.h"

#include "render/shader_programs.h"
#include "render/shaders/bindings.h"

namespace microsim {

EyeCompositor::EyeCompositor() : prog_(gl::program(shaders::composeRecipe())) {
  GLuint v = 0;
  glCreateVertexArrays(1, &v);
  vao_ = gl::VertexArray(v);
  u_mode_ = prog_.uniform("u_mode");
}

void EyeCompositor::clearWindow(glm::ivec2 window, bool) {
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glDisable(GL_SCISSOR_TEST);
  glViewport(0, 0, window.x, window.y);
  glClearColor(0.05f, 0.05f, 0.06f, 1.0f);
  glDrawBuffer(GL_BACK);  // both back buffers of a stereo visual
  glClear(GL_COLOR_BUFFER_BIT);
}

void EyeCompositor::quad(GLuint left, GLuint right, int mode, const WindowRect& r, glm::ivec2 window) {
  // Window rectangles count from the top left; GL viewports from the bottom left.
  glViewport(r.at.x, window.y - r.at.y - r.size.y, r.size.x, r.size.y);
  glBindTextureUnit(MS_UNIT_EYE_LEFT, left);
  glBindTextureUnit(MS_UNIT_EYE_RIGHT, right ? right : left);
  glUniform1i(u_mode_, mode);
  glDrawArrays(GL_TRIANGLES, 0, 3);
}

void EyeCompositor::draw(StereoMode mode, GLuint left, GLuint right, const WindowRect& area, glm::ivec2 window,
                         bool quad_window) {
  glDisable(GL_BLEND);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glDisable(GL_SCISSOR_TEST);
  glUseProgram(prog_.get());
  glBindVertexArray(vao_.get());
  switch (mode) {
    case StereoMode::kSideBySide: {
      const int half = area.size.x / 2;
      quad(left, 0, 0, {area.at, {half, area.size.y}}, window);
      quad(right, 0, 0, {{area.at.x + half, area.at.y}, {area.size.x - half, area.size.y}}, window);
      break;
    }
    case StereoMode::kAnaglyph: quad(left, right, 1, area, window); break;
    case StereoMode::kQuad:
      if (quad_window) {
        glDrawBuffer(GL_BACK_LEFT);
        quad(left, 0, 0, area, window);
        glDrawBuffer(GL_BACK_RIGHT);
        quad(right, 0, 0, area, window);
        glDrawBuffer(GL_BACK);
      } else {
        quad(left, 0, 0, area, window);
      }
      break;
    case StereoMode::kMono: quad(left, 0, 0, area, window); break;
  }
  glBindTextureUnit(MS_UNIT_EYE_LEFT, 0);
  glBindTextureUnit(MS_UNIT_EYE_RIGHT, 0);
  gl::check("EyeCompositor::draw");
}

DisplayTexture::DisplayTexture(int width, int height) : size_(width, height) {
  tex_ = gl::createTexture(GL_TEXTURE_2D);
  glTextureStorage2D(tex_.get(), 1, GL_RGBA8, width, height);
  glTextureParameteri(tex_.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTextureParameteri(tex_.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  GLuint f = 0;
  glCreateFramebuffers(1, &f);
  fbo_ = gl::Framebuffer(f);
  glNamedFramebufferTexture(f, GL_COLOR_ATTACHMENT0, tex_.get(), 0);
}

void DisplayTexture::copyFrom(GLuint source_texture) {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_.get());
  glDisable(GL_BLEND);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_SCISSOR_TEST);
  copy_.draw(StereoMode::kMono, source_texture, 0, {{0, 0}, size_}, size_, false);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

}  // namespace microsim
