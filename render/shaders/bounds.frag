in vec3 v_world;
flat in int v_front;
layout(location = 0) out vec2 o_bounds;
void main() {
  float t = u_perspective != 0 ? length(v_world - u_eye) : dot(v_world - u_eye, u_forward);
  o_bounds = v_front != 0 ? vec2(t, 1e30) : vec2(1e30, -t);
}
