// Modes as separate constants the compiler folds per draw: 0 one texture, 1 anaglyph.
in vec2 v_uv;
layout(binding = MS_UNIT_EYE_LEFT) uniform sampler2D u_left;
layout(binding = MS_UNIT_EYE_RIGHT) uniform sampler2D u_right;
uniform int u_mode;
layout(location = 0) out vec4 o_color;
void main() {
  vec3 l = texture(u_left, v_uv).rgb;
  if (u_mode == 1) {
    vec3 r = texture(u_right, v_uv).rgb;
    o_color = vec4(dot(l, vec3(0.299, 0.587, 0.114)), r.g, r.b, 1.0);
  } else {
    o_color = vec4(l, 1.0);
  }
}
