// Ray bounds (render/ray_bounds.h): one quad per outer face of a visible block, on the
// block's box grown by a voxel; each fragment gives its ray parameter to the nearest
// entry (a face seen from outside) or, negated, to the farthest exit, under GL_MIN.
layout(location = 1) in vec4 i_box;    // xyz: low corner [voxels], w: edge [voxels]
layout(location = 2) in uvec4 i_face;  // x: axis * 2 + side (1: the high face)
// u_view_proj, u_spacing, u_eye, u_forward, u_perspective: the view block.
out vec3 v_world;
flat out int v_front;
void main() {
  const ivec2 quad[6] = ivec2[](ivec2(0, 0), ivec2(1, 0), ivec2(1, 1), ivec2(0, 0), ivec2(1, 1), ivec2(0, 1));
  int axis = int(i_face.x >> 1u);
  float side = float(i_face.x & 1u);
  ivec2 q = quad[gl_VertexID];
  vec3 c;
  c[axis] = side;
  c[(axis + 1) % 3] = float(q.x);
  c[(axis + 2) % 3] = float(q.y);
  vec3 p = (i_box.xyz + c * i_box.w) * u_spacing;
  // Seen from outside: the eye (or, for parallel rays, the view direction) lies on the
  // face's outward side.
  vec3 n = vec3(0.0);
  n[axis] = side * 2.0 - 1.0;
  v_front = (u_perspective != 0 ? dot(n, u_eye - p) : -dot(n, u_forward)) > 0.0 ? 1 : 0;
  v_world = p;
  gl_Position = u_view_proj * vec4(p, 1.0);
}
