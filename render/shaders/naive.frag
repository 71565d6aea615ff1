layout(binding = MS_UNIT_SAMPLES) uniform sampler3D u_volume;
layout(binding = MS_UNIT_LABELS) uniform usampler3D u_volume_labels;
void main() {
  vec3 o, d;
  pixelRay(o, d);
  float t0, t1;
  if (!segment(o, d, vec3(0.0), u_dims * u_spacing, t0, t1)) discard;
  float phase = samplePhase();
  float k0 = ceil(t0 / u_step - phase), k1 = ceil(t1 / u_step - phase);
  int n = int(k1 - k0);
  vec3 acc = vec3(0.0);
  float alpha = 0.0;
  ivec3 last = ivec3(u_dims) - 1;
#if MS_SHADING
  vec3 L = lightFor(d), H = normalize(L - d);  // the light and the half vector: fixed along a ray
  vec3 inv_dims = 1.0 / u_dims;
#endif
#if MS_PREINT
  vec3 dstep = d / u_spacing * u_step;
  vec3 p_prev = (o + d * ((k0 - 1.0 + phase) * u_step)) / u_spacing;
  float v_prev = texture(u_volume, p_prev / u_dims).r * 255.0;
  uint l_prev = 0u;
  if (MS_LABELS != 0) l_prev = texelFetch(u_volume_labels, clamp(ivec3(floor(p_prev)), ivec3(0), last), 0).r;
  float r_prev = preintRow(l_prev);
#endif
  for (int i = 0; i < n; ++i) {
    float t = (k0 + float(i) + phase) * u_step;
    vec3 pv = (o + d * t) / u_spacing;
    float v = texture(u_volume, pv / u_dims).r * 255.0;
    uint label = 0u;
    if (MS_LABELS != 0) label = texelFetch(u_volume_labels, clamp(ivec3(floor(pv)), ivec3(0), last), 0).r;
#if MS_PREINT
    float row = preintRow(label);
    Segment sg = preintSegment(v_prev, v, l_prev, label, r_prev, row, p_prev, dstep);
    vec4 c = sg.c;
    uint shade_label = sg.label;
    vec3 pg = p_prev + dstep * sg.depth;
    v_prev = v;
    p_prev = pv;
    r_prev = row;
    l_prev = label;
#else
    vec4 c = classify(v, label);
    uint shade_label = label;
    vec3 pg = pv;
#endif
#if MS_SHADING
    if ((1.0 - alpha) * c.a >= kMinShadeWeight) c.rgb = shadeSample(c.rgb, denseGradient(u_volume, pg, inv_dims), shade_label, L, -d, H);
#endif
    float a = c.a;
    acc += (1.0 - alpha) * a * c.rgb;
    alpha += (1.0 - alpha) * a;
    if (u_early_termination != 0 && alpha > 0.995) break;
  }
  if (alpha <= 0.0) discard;
  o_color = vec4(acc, alpha);
}
