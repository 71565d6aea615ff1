// What both kinds of proxy cube share: the box, the atlas, and the samples a pixel's
// ray owns inside the box.
layout(early_fragment_tests) in;  // the saturation mask rejects before shading
flat in vec4 v_box;
layout(binding = MS_UNIT_SAMPLES) uniform sampler3D u_atlas;
layout(binding = MS_UNIT_LABELS) uniform usampler3D u_atlas_labels;
layout(binding = MS_UNIT_CELLS) uniform usamplerBuffer u_cells;  // see render/cell_table.h

uint cellEntry(ivec3 c) { return texelFetch(u_cells, (c.z * u_cells_axis + c.y) * u_cells_axis + c.x).r; }
#if MS_PAGED
// A paged atlas (render/brick_atlas.h): the cells the rays enter are reported, so that
// their bricks are made resident (or kept so) after the draw.
// Each cell keeps the nearest ray distance that entered it (1/16 mm), so that the
// nearest bricks go up first; 0xffffffff: not entered.
layout(std430, binding = 0) buffer Usage { uint u_usage[]; };
float g_mark_t = 0.0;  // the ray distance [mm] of what the caller is sampling
void markUsed(ivec3 c) {
  atomicMin(u_usage[(c.z * u_cells_axis + c.y) * u_cells_axis + c.x], uint(clamp(g_mark_t, 0.0, 1.0e8) * 16.0));
}
#else
void markUsed(ivec3 c) {}
#endif
// The atlas texel of a slot's voxel 0, past its border (entry: render/cell_table.h).
vec3 slotVoxel0(uint e) {
  ivec3 s = ivec3(int((e >> 3) & 511u), int((e >> 12) & 511u), int((e >> 21) & 511u));
  return vec3(s * u_slot_edge + MS_BORDER);
}

// The trilinear sample (0-255) at local position l [voxels] of cell c, whose slot's
// voxel 0 is atlas texel v0.
float volumeSample(ivec3 c, vec3 v0, vec3 l, vec3 inv_atlas) {
#if MS_BORDER == 0
  // Without borders: within half a voxel of a face, lc is l clamped to the voxel
  // centres and w the weight of the neighbour's face layer on each such (near) axis.
  // The own cell is sampled at lc and each neighbour cell met on its face layer (a
  // texel centre on the near axes, so the hardware filter blends only the others);
  // blending them by w gives the trilinear sample. Away from faces w is 0 and the
  // loop has no pass: one fetch, as with copied borders.
  float be = float(u_brick_edge);
  vec3 lc = clamp(l, vec3(0.5), vec3(be - 0.5));
  vec3 w = abs(l - lc);
  ivec3 off = ivec3(sign(l - lc));
  // No neighbour beyond the cube: the edge layer repeats, as the reference clamps.
  bvec3 outside = greaterThan(uvec3(c + off), uvec3(u_cells_axis - 1));
  w = mix(w, vec3(0.0), outside);
  off = mix(off, ivec3(0), outside);
  ivec3 near = ivec3(notEqual(off, ivec3(0)));
  vec3 ln = lc - vec3(off) * (be - 1.0);  // the neighbour's face layer, in its own cell
  float v = (1.0 - w.x) * (1.0 - w.y) * (1.0 - w.z) * textureLod(u_atlas, (v0 + lc) * inv_atlas, 0.0).r;
  // Corner m's bits go to the near axes in order: one pass per neighbour cell met.
  int corners = 1 << (near.x + near.y + near.z);
  for (int m = 1; m < corners; ++m) {
    int j = near.x;
    ivec3 b = ivec3(m & near.x, (m >> j) & near.y, 0);
    j += near.y;
    b.z = (m >> j) & near.z;
    vec3 wt = mix(1.0 - w, w, vec3(b));
    uint e = cellEntry(c + off * b);
    uint kind = e & 3u;
    if (kind != 0u) markUsed(c + off * b);  // its face layer is read
    float s = kind == 2u ? textureLod(u_atlas, (slotVoxel0(e) + mix(lc, ln, vec3(b))) * inv_atlas, 0.0).r
                         : (kind == 1u ? float((e >> 8) & 255u) / 255.0 : 0.0);
    v += wt.x * wt.y * wt.z * s;
  }
  return v * 255.0;
#else
  return textureLod(u_atlas, (v0 + l) * inv_atlas, 0.0).r * 255.0;
#endif
}

#if MS_SHADING
// The field's gradient [intensity per mm] at local position l of cell c: the
// symmetric four-sample (tetrahedral) central difference, samples at l + h * (+-1,
// +-1, +-1) on alternate corners, through volumeSample, so that they read across
// brick faces exactly as the samples do, in both atlas layouts. Four fetches, not
// six, and exact for a linear field (render/lighting.h).
vec3 gradientAt(ivec3 c, vec3 v0, vec3 l, vec3 inv_atlas) {
  float a = volumeSample(c, v0, l + vec3(kHalfStep, -kHalfStep, -kHalfStep), inv_atlas);
  float b = volumeSample(c, v0, l + vec3(-kHalfStep, -kHalfStep, kHalfStep), inv_atlas);
  float e = volumeSample(c, v0, l + vec3(-kHalfStep, kHalfStep, -kHalfStep), inv_atlas);
  float f = volumeSample(c, v0, l + vec3(kHalfStep, kHalfStep, kHalfStep), inv_atlas);
  return vec3(a - b - e + f, -a - b + e + f, -a + b - e + f) / (4.0 * kHalfStep * u_spacing);
}
#endif

// The label at local position l of the cell whose slot's voxel 0 is v0 (nearest).
uint volumeLabel(vec3 v0, vec3 l) {
#if MS_LABELS
  return texelFetch(u_atlas_labels, ivec3(v0) + clamp(ivec3(floor(l)), ivec3(0), ivec3(u_brick_edge - 1)), 0).r;
#else
  return 0u;  // a scan without labels: every label is 0, no fetch
#endif
}

// The pixel's ray and the global sample indices it owns in this box: samples lie at
// t = (k + phase) * step, and the box owns k in [k0, k1). False when there are none.
bool proxySamples(out vec3 o, out vec3 d, out float phase, out float k0, out float k1) {
  pixelRay(o, d);
  vec3 lo = v_box.xyz * u_spacing, hi = (v_box.xyz + v_box.w) * u_spacing;
  float t0, t1;
  if (!segment(o, d, lo, hi, t0, t1)) return false;
  phase = samplePhase();
  k0 = ceil(t0 / u_step - phase);
  k1 = ceil(t1 / u_step - phase);
  return k1 > k0;
}
