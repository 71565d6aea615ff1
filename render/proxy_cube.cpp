#include "render/proxy_cube.h"

#include <vector>

#include <glm/glm.hpp>

#include "render/frame.h"

namespace microsim {

void setupProxyVao(gl::VertexArray& vao, gl::Buffer& cube, gl::Buffer& inst) {
  const std::vector<glm::vec3>& c = unitCube();
  cube = gl::createBuffer();
  glNamedBufferStorage(cube.get(), GLsizeiptr(c.size() * sizeof(glm::vec3)), c.data(), 0);
  inst = gl::createBuffer();
  GLuint v;
  glCreateVertexArrays(1, &v);
  vao = gl::VertexArray(v);
  glVertexArrayVertexBuffer(v, 0, cube.get(), 0, sizeof(glm::vec3));
  glEnableVertexArrayAttrib(v, 0);
  glVertexArrayAttribFormat(v, 0, 3, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribBinding(v, 0, 0);
  setupInstanceAttributes(v);
}

void setupInstanceAttributes(GLuint v) {
  glEnableVertexArrayAttrib(v, 1);
  glVertexArrayAttribFormat(v, 1, 4, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribBinding(v, 1, 1);
  glEnableVertexArrayAttrib(v, 2);
  glVertexArrayAttribIFormat(v, 2, 4, GL_UNSIGNED_INT, 16);
  glVertexArrayAttribBinding(v, 2, 1);
  glVertexArrayBindingDivisor(v, 1, 1);
}

}  // namespace microsim
