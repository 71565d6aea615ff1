// The dense octant renderer (Proxies::kDense): each pixel marches the dense scan between
// its ray bounds, front to back, stopping once opaque. No branch in the loop but the
// lighting's (compiled in only for lit programs); labels are fetched only in the
// MS_LABELS variant.
layout(binding = MS_UNIT_SAMPLES) uniform sampler3D u_volume;
layout(binding = MS_UNIT_LABELS) uniform usampler3D u_volume_labels;
layout(binding = MS_UNIT_BOUNDS) uniform sampler2D u_bounds;    // r: nearest entry, g: minus the farthest exit
// The operating field (render/fluid_volume.h): R fill, G blood share, B char, over the
// same texels; u_has_fluid 0 until there is any.
layout(binding = MS_UNIT_FLUID) uniform sampler3D u_fluid;
#if MS_LOD
// Level of detail (render/level_of_detail.h): each ray samples one mip level, with
// steps of that level's voxel (u_voxel_mm, u_min_lod, u_max_lod, u_level_rows: VolumeBlock).
float rayLevel(float t) {
  float px = u_perspective != 0 ? max(t, 0.0) * 2.0 * u_tan_half_fov / u_viewport.y : 2.0 * u_ortho_half_h / u_viewport.y;
  return clamp(floor(log2(max(px, 1e-9) / (2.0 * u_voxel_mm))), u_min_lod, u_max_lod);
}
#endif
// The ray's level, its step [mm] and the level's texel scale (1: level 0).
float g_lod = 0.0, g_step, g_scale = 1.0;
int g_ilod = 0;
#if MS_SHADING
// RGB: 512 + the difference of each voxel's two neighbours per axis (RGB10_A2,
// render/dense_volume.h), which filters into the interpolated field's central
// difference at any point.
layout(binding = MS_UNIT_GRADIENTS) uniform sampler3D u_gradients;
vec3 fieldGradient(vec3 p, vec3 inv_texels) {
  return (textureLod(u_gradients, p * inv_texels, g_lod).rgb * 1023.0 - 512.0) / (2.0 * kGradientStep * u_spacing);
}
#endif
// One ray's march: where it is (voxels), and with pre-integration the sample before.
vec3 g_ov, g_dv, g_inv_dims;
float g_phase, g_row0 = 0.0;
#if MS_LABELS
uint volumeLabelAt(vec3 pv) {
  ivec3 last = (ivec3(u_texels) >> g_ilod) - 1;
  return texelFetch(u_volume_labels, clamp(ivec3(floor(pv)) >> g_ilod, ivec3(0), last), g_ilod).r;
}
#endif
#if MS_PREINT
vec3 g_dstep, g_p_prev;
float g_v_prev, g_r_prev;
uint g_l_prev = 0u;
#endif
// Sample k classified: its colour and opacity (pre-integrated: of the segment ending
// there), the label and the point it is shaded with.
struct March {
  vec4 c;
  vec4 f;   // the fluid in front of the tissue at this sample: straight colour, opacity
  vec3 fp;  // where the fluid is sampled [voxels]
  uint shade_label;
  vec3 pg;
  vec3 pv;
  float v, row;
  uint label;
};
March marchSample(float k) {
  March m;
  m.pv = g_ov + g_dv * ((k + g_phase) * g_step);
  m.v = textureLod(u_volume, m.pv * g_inv_dims, g_lod).r * 255.0;
#if MS_LABELS
  m.label = volumeLabelAt(m.pv);
#else
  m.label = 0u;
#endif
#if MS_PREINT
  m.row = preintRow(m.label) + g_row0;
  Segment sg = preintSegment(g_v_prev, m.v, g_l_prev, m.label, g_r_prev, m.row, g_p_prev, g_dstep);
  m.c = sg.c;
  m.shade_label = sg.label;
  m.pg = g_p_prev + g_dstep * sg.depth;  // shaded where it turns opaque
#else
  m.row = 0.0;
  m.c = classify(m.v, m.label);
#if MS_LOD
  m.c.a = 1.0 - pow(1.0 - m.c.a, g_scale);  // the LUT is corrected for u_step; the ray steps g_scale times that
#endif
  m.shade_label = m.label;
  m.pg = m.pv;
#endif
  m.f = vec4(0.0);
  m.fp = m.pv;
  if (u_has_fluid != 0) {
    vec4 fl = textureLod(u_fluid, m.pv * g_inv_dims, 0.0);
    // Coagulated tissue: browned and blackened where the bipolar sealed it.
    m.c.rgb = mix(m.c.rgb, vec3(0.16, 0.07, 0.03), 0.85 * fl.b);
    // Blood is nearly opaque (4 per mm: a millimetre hides what lies under it); rinse
    // is clear; a diluted pool lies between. Its surface is where the fill passes half.
    float fill = smoothstep(0.25, 0.55, fl.r);
    if (fill > 0.0) {
      float sigma = mix(0.08, 4.0, fl.g * fl.g) * fill;
      m.f = vec4(mix(vec3(0.80, 0.62, 0.56), vec3(0.40, 0.015, 0.025), fl.g), 1.0 - exp(-sigma * g_step));
    }
  }
  return m;
}
// The fluid's surface lit: the fill's gradient for its normal (six fetches, only where it
// shows, a voxel and a half apart so that the voxels' steps do not sparkle), a soft
// diffuse term and a tight, bright highlight: a wet, glossy surface.
vec3 shadeFluid(vec3 rgb, vec3 p, vec3 L, vec3 V, vec3 H) {
  vec3 g;
  for (int a = 0; a < 3; ++a) {
    vec3 h = vec3(0.0);
    h[a] = 1.5;
    g[a] = textureLod(u_fluid, (p + h) * g_inv_dims, 0.0).r - textureLod(u_fluid, (p - h) * g_inv_dims, 0.0).r;
  }
  g /= u_spacing;
  float len = length(g);
  if (len < 1e-3) return rgb * 0.7;
  vec3 n = -g / len;
  if (dot(n, V) < 0.0) n = -n;
  float diff = max(dot(n, L), 0.0);
  float spec = 0.7 * pow(max(dot(n, H), 0.0), 60.0);
  return min(rgb * (0.3 + 0.7 * diff) + vec3(spec), vec3(1.0));
}
// Composites sample m (its tissue colour c, shaded or not) behind its fluid.
void over(inout vec3 acc, inout float alpha, vec4 fluid, vec4 c) {
  acc += (1.0 - alpha) * fluid.a * fluid.rgb;
  alpha += (1.0 - alpha) * fluid.a;
  acc += (1.0 - alpha) * c.a * c.rgb;
  alpha += (1.0 - alpha) * c.a;
}
// After sample m is composited: it is the next segment's start.
void marchPast(March m) {
#if MS_PREINT
  g_v_prev = m.v;
  g_p_prev = m.pv;
  g_r_prev = m.row;
#if MS_LABELS
  g_l_prev = m.label;
#endif
#endif
}

void main() {
  vec3 o, d;
  pixelRay(o, d);
  vec2 b = texelFetch(u_bounds, ivec2(gl_FragCoord.xy), 0).rg;
  float t0, t1;
  if (b.g >= 1e29 || !segment(o, d, vec3(0.0), u_dims * u_spacing, t0, t1)) discard;
  if (u_from_near == 0) t0 = max(t0, b.r);
  t1 = min(t1, -b.g);
  g_phase = samplePhase();
#if MS_LOD
  g_lod = rayLevel(t0);
  g_ilod = int(g_lod);
  g_scale = exp2(g_lod);
  g_row0 = g_lod * u_level_rows;
#endif
  g_step = u_step * g_scale;
  float k = ceil(t0 / g_step - g_phase), k1 = ceil(t1 / g_step - g_phase);
  g_ov = o / u_spacing;
  g_dv = d / u_spacing;  // the ray in voxels
  g_inv_dims = 1.0 / u_texels;
  vec3 acc = vec3(0.0);
  float alpha = 0.0;
#if MS_PREINT
  // The segment ending at each sample starts at the one before it.
  g_dstep = g_dv * g_step;
  g_p_prev = g_ov + g_dv * ((k - 1.0 + g_phase) * g_step);
  g_v_prev = textureLod(u_volume, g_p_prev * g_inv_dims, g_lod).r * 255.0;
#if MS_LABELS
  g_l_prev = volumeLabelAt(g_p_prev);
#endif
  g_r_prev = preintRow(g_l_prev) + g_row0;
#endif
#if MS_SHADING
  vec3 L = lightFor(d), H = normalize(L - d);  // the light and the half vector: fixed along a ray
  // Lit, the march runs in two loops: the first composites without shading up to the
  // first sample whose weight asks for shading, the second shades from there on. Per
  // sample it is the same march and the same picture, but a SIMD group of pixels
  // (llvmpipe's lanes, a GPU's warp) pays for shading only from its rays' surfaces on,
  // rather than wherever any one of its rays is shading.
  while (k < k1 && alpha < 0.996) {
    March m = marchSample(k);
    if ((1.0 - alpha) * max(m.c.a, m.f.a) >= kMinShadeWeight) break;
    marchPast(m);
    over(acc, alpha, m.f, m.c);
    k += 1.0;
  }
#endif
  while (k < k1 && alpha < 0.996) {
    March m = marchSample(k);
    marchPast(m);
    vec4 c = m.c, f = m.f;
#if MS_SHADING
    if ((1.0 - alpha) * f.a >= kMinShadeWeight) f.rgb = shadeFluid(f.rgb, m.fp, L, -d, H);
    if ((1.0 - alpha) * (1.0 - f.a) * c.a >= kMinShadeWeight)
      c.rgb = shadeSample(c.rgb, fieldGradient(m.pg, g_inv_dims), m.shade_label, L, -d, H);
#endif
    over(acc, alpha, f, c);
    k += 1.0;
  }
  if (alpha <= 0.0) discard;
  o_color = vec4(acc, alpha);
}
