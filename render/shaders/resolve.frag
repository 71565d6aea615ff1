layout(binding = MS_UNIT_FRAME_VOLUME) uniform sampler2D u_volume;
layout(binding = MS_UNIT_FRAME_INSTRUMENTS) uniform sampler2D u_instruments;
layout(location = 0) out vec4 o_color;
void main() {
  vec4 v = texelFetch(u_volume, ivec2(gl_FragCoord.xy), 0);
  vec4 i = texelFetch(u_instruments, ivec2(gl_FragCoord.xy), 0);
  o_color = v + (1.0 - v.a) * i;
}
