flat in uvec4 v_data;
void main() {
  vec3 o, d;
  float phase, k0, k1;
  if (!proxySamples(o, d, phase, k0, k1)) discard;
  int n = int(k1 - k0);
#if MS_PAGED
  g_mark_t = (k0 + phase) * u_step;
  if (v_box.w == float(u_brick_edge)) markUsed(ivec3(v_box.xyz) / u_brick_edge);
#endif
  if (v_data.x == 2u) {
    // Mean-only leaf: n equal samples composite in closed form.
    vec4 c = texelFetch(u_lut, ivec2(int(v_data.z), int(v_data.w)), 0);
    float a = 1.0 - pow(1.0 - c.a, float(n));
    if (a <= 0.0) discard;
    o_color = vec4(c.rgb * a, a);
    return;
  }
  ivec3 slot = ivec3(int(v_data.y & 1023u), int((v_data.y >> 10) & 1023u), int((v_data.y >> 20) & 1023u));
  vec3 v0 = vec3(slot * u_slot_edge + MS_BORDER);
  ivec3 c = ivec3(v_box.xyz) / u_brick_edge;
  vec3 inv_atlas = 1.0 / u_atlas_size;
  vec3 acc = vec3(0.0);
  float alpha = 0.0;
#if MS_SHADING
  vec3 L = lightFor(d), H = normalize(L - d);  // the light and the half vector: fixed along a ray
#endif
  for (int i = 0; i < n; ++i) {
    float t = (k0 + float(i) + phase) * u_step;
    vec3 pv = (o + d * t) / u_spacing - v_box.xyz;  // voxels inside the brick
    uint label = volumeLabel(v0, pv);
    vec4 col = classify(volumeSample(c, v0, pv, inv_atlas), label);
#if MS_SHADING
    if ((1.0 - alpha) * col.a >= kMinShadeWeight) col.rgb = shadeSample(col.rgb, gradientAt(c, v0, pv, inv_atlas), label, L, -d, H);
#endif
    float a = col.a;
    acc += (1.0 - alpha) * a * col.rgb;
    alpha += (1.0 - alpha) * a;
  }
  if (alpha <= 0.0) discard;
  o_color = vec4(acc, alpha);
}
