#pragma once
// The proxy geometry every volume program draws: the unit cube at vertex binding 0 and
// one ProxyInstance (its box and four words of data) per instance at binding 1.
// Render thread; GL current; allocates the buffers.
#include <cstdint>

#include "render/gl_util.h"

namespace microsim {

struct ProxyInstance {
  float box[4];       // origin x, y, z and edge [voxels]
  uint32_t data[4];   // kind, atlas slot, mean, label (the atlas's proxies; 0 for one box)
};

// The VAO over `cube` (made here) and `instances` (made here, filled by the caller).
void setupProxyVao(gl::VertexArray& vao, gl::Buffer& cube, gl::Buffer& instances);
// A VAO's per-instance attributes at vertex binding 1: four floats at location 1 and
// four unsigned ints 16 bytes in at location 2 (a ProxyInstance's box and data; the
// ray bounds' instances have the same layout).
void setupInstanceAttributes(GLuint vao);

}  // namespace microsim
