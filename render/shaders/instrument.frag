in vec3 v_world;
in vec3 v_normal;
uniform vec3 u_color;  // this instrument's (u_eye, u_forward, u_perspective: the view block)
layout(location = 0) out vec4 o_color;
layout(location = 1) out float o_t;
void main() {
  vec3 d = u_perspective != 0 ? normalize(v_world - u_eye) : u_forward;
  float lit = 0.25 + 0.75 * abs(dot(normalize(v_normal), d));
  o_color = vec4(u_color * lit, 1.0);
  o_t = u_perspective != 0 ? length(v_world - u_eye) : dot(v_world - u_eye, u_forward);
}
