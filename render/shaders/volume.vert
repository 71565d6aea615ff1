// Proxy cubes: one instance per octant, box in voxels, scaled to mm.
layout(location = 0) in vec3 a_corner;
layout(location = 1) in vec4 i_box;    // xyz: low corner [voxels], w: edge [voxels]
layout(location = 2) in uvec4 i_data;  // x: kind (2 mean, 3 brick), y: atlas slot x | y << 10 | z << 20, z: mean, w: label
flat out vec4 v_box;
flat out uvec4 v_data;
void main() {
  vec3 p = (i_box.xyz + a_corner * i_box.w) * u_spacing;
  v_box = i_box;
  v_data = i_data;
  gl_Position = u_view_proj * vec4(p, 1.0);
}
