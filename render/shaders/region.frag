// Region proxies: one cube stands for a region of leaves (an octree node of the
// region edge, or a bigger leaf). The fragment walks the cells its segment crosses,
// front to back: nothing visible is skipped, a mean-only cell composites in closed
// form, a brick cell samples its atlas slot; the ray stops once it is opaque.
// The ray's walk through the region's cells (constant along the ray).
vec3 g_ov, g_dv, g_inv_dv;
float g_phase, g_kend, g_be, g_inv_be, g_inv_step;
ivec3 g_cmin, g_cmax, g_ahead;
bvec3 g_moving;
// Where the walk is: the current cell c owns samples [.., kc); v0 is the atlas texel of
// its voxel 0 and cell0 that voxel in the volume.
float g_kc;
ivec3 g_c = ivec3(0);
vec3 g_v0 = vec3(0), g_cell0 = vec3(0);

// At sample k on entering a cell: looks it up and, where there is nothing to sample,
// composites a visible mean-only cell in closed form and moves k past the cell
// (returning false); true where the cell's brick is to be sampled.
bool enterCell(inout float k, inout vec3 acc, inout float alpha) {
  vec3 p = g_ov + g_dv * ((k + g_phase) * u_step);
  g_c = clamp(ivec3(floor(p * g_inv_be)), g_cmin, g_cmax);
  vec3 te = (vec3(g_c + g_ahead) * g_be - g_ov) * g_inv_dv;
  te = mix(vec3(1e30), te, vec3(g_moving));
  g_kc = clamp(ceil(min(min(te.x, te.y), te.z) * g_inv_step - g_phase), k + 1.0, g_kend);
  uint e = cellEntry(g_c);
  uint kind = e & 3u;
#if MS_PAGED
  g_mark_t = (k + g_phase) * u_step;
  if ((e & 4u) != 0u) markUsed(g_c);
#endif
  if (kind != 2u || (e & 4u) == 0u) {
    // Nothing to sample: skip the cell's samples or, for a visible mean-only cell,
    // composite them in closed form.
    if (kind == 1u && (e & 4u) != 0u) {
      vec4 col = texelFetch(u_lut, ivec2(int((e >> 8) & 255u), int((e >> 16) & 255u)), 0);
      float a = 1.0 - pow(1.0 - col.a, g_kc - k);
      acc += (1.0 - alpha) * a * col.rgb;
      alpha += (1.0 - alpha) * a;
    }
    k = g_kc;
    return false;
  }
  g_v0 = slotVoxel0(e);
  g_cell0 = vec3(g_c * u_brick_edge);
  return true;
}

void main() {
  vec3 o, d;
  float k;
  if (!proxySamples(o, d, g_phase, k, g_kend)) discard;
  g_ov = o / u_spacing;
  g_dv = d / u_spacing;  // the ray in voxels
  g_be = float(u_brick_edge);
  g_inv_be = 1.0 / g_be;
  g_cmin = ivec3(v_box.xyz) / u_brick_edge;
  g_cmax = (ivec3(v_box.xyz) + int(v_box.w)) / u_brick_edge - 1;
  // Per axis: the ray parameter per voxel, and which cell face it leaves through.
  g_moving = notEqual(g_dv, vec3(0.0));
  g_inv_dv = vec3(g_moving.x ? 1.0 / g_dv.x : 0.0, g_moving.y ? 1.0 / g_dv.y : 0.0, g_moving.z ? 1.0 / g_dv.z : 0.0);
  g_ahead = ivec3(greaterThan(g_dv, vec3(0.0)));
  g_inv_step = 1.0 / u_step;
  vec3 inv_atlas = 1.0 / u_atlas_size;
  vec3 acc = vec3(0.0);
  float alpha = 0.0;
  // One flat loop, one sample or one cell per pass, so that neighbouring pixels'
  // lanes stay in step. The cell is looked up only when the ray enters it.
  g_kc = k;
#if MS_SHADING
  vec3 L = lightFor(d), H = normalize(L - d);  // the light and the half vector: fixed along a ray
  // Lit, as the dense renderer does (kDenseFs): unshaded up to the first sample whose
  // weight asks for shading, then a second loop that shades; the same samples.
  while (k < g_kend && alpha < 0.996) {
    if (k >= g_kc && !enterCell(k, acc, alpha)) continue;
    vec3 l = g_ov + g_dv * ((k + g_phase) * u_step) - g_cell0;
    vec4 col = classify(volumeSample(g_c, g_v0, l, inv_atlas), volumeLabel(g_v0, l));
    if ((1.0 - alpha) * col.a >= kMinShadeWeight) break;
    acc += (1.0 - alpha) * col.a * col.rgb;
    alpha += (1.0 - alpha) * col.a;
    k += 1.0;
  }
#endif
  while (k < g_kend && alpha < 0.996) {
    if (k >= g_kc && !enterCell(k, acc, alpha)) continue;
    vec3 l = g_ov + g_dv * ((k + g_phase) * u_step) - g_cell0;
    uint label = volumeLabel(g_v0, l);
    vec4 col = classify(volumeSample(g_c, g_v0, l, inv_atlas), label);
#if MS_SHADING
    if ((1.0 - alpha) * col.a >= kMinShadeWeight)
      col.rgb = shadeSample(col.rgb, gradientAt(g_c, g_v0, l, inv_atlas), label, L, -d, H);
#endif
    acc += (1.0 - alpha) * col.a * col.rgb;
    alpha += (1.0 - alpha) * col.a;
    k += 1.0;
  }
  if (alpha <= 0.0) discard;
  o_color = vec4(acc, alpha);
}
