in vec3 v_world;
in vec3 v_normal;
uniform vec3 u_color;
uniform vec3 u_eye;
uniform vec3 u_forward;
uniform int u_perspective;
layout(location = 0) out vec4 o_color;
layout(location = 1) out float o_t;
void main() {
  vec3 d = u_perspective != 0 ? normalize(v_world - u_eye) : u_forward;
  float lit = 0.25 + 0.75 * abs(dot(normalize(v_normal), d));
  o_color = vec4(u_color * lit, 1.0);
  o_t = u_perspective != 0 ? length(v_world - u_eye) : dot(v_world - u_eye, u_forward);
}
