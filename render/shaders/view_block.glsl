// The per-draw view of the volume programs: one std140 uniform buffer, written once a
// draw (render/view_block.h mirrors it in C++; a test holds the two layouts equal).
layout(std140, binding = MS_BLOCK_VIEW) uniform ViewBlock {
  mat4 u_view_proj;
  vec3 u_eye;
  float u_tan_half_fov;
  vec3 u_right;
  float u_aspect;
  vec3 u_up;
  float u_ortho_half_h;
  vec3 u_forward;
  float u_near;
  vec3 u_spacing;   // [mm per voxel]
  float u_step;     // [mm]
  vec3 u_light;     // towards a directional light (world), when lit
  int u_perspective;
  vec2 u_viewport;  // [pixels]
  int u_coaxial;    // 1: the light sits at the eye and shines along each ray
};
