layout(binding = MS_UNIT_FRAME_VOLUME) uniform sampler2D u_volume;
void main() {
  if (texelFetch(u_volume, ivec2(gl_FragCoord.xy), 0).a < 0.996) discard;
  gl_FragDepth = 0.0;
}
