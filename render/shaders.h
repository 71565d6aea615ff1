#pragma once
// GLSL 4.50 sources. The volume shaders share one prelude (rays, classification,
// opacity correction) so the octant and naive renderers sample identically; it
// mirrors ReferenceRenderer on the CPU.

namespace microsim::shaders {

inline constexpr const char* kInstrumentVs = R"(#version 450 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_view_proj;
uniform mat4 u_model;
out vec3 v_world;
out vec3 v_normal;
void main() {
  vec4 w = u_model * vec4(a_pos, 1.0);
  v_world = w.xyz;
  v_normal = mat3(u_model) * a_normal;
  gl_Position = u_view_proj * w;
}
)";

inline constexpr const char* kInstrumentFs = R"(#version 450 core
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
)";

// Proxy cubes: one instance per octant, box in voxels, scaled to mm.
inline constexpr const char* kVolumeVs = R"(#version 450 core
layout(location = 0) in vec3 a_corner;
layout(location = 1) in vec4 i_box;    // xyz: low corner [voxels], w: edge [voxels]
layout(location = 2) in uvec4 i_data;  // x: kind (2 mean, 3 brick), y: atlas slot x | y << 10 | z << 20, z: mean, w: label
uniform mat4 u_view_proj;
uniform vec3 u_spacing;
flat out vec4 v_box;
flat out uvec4 v_data;
void main() {
  vec3 p = (i_box.xyz + a_corner * i_box.w) * u_spacing;
  v_box = i_box;
  v_data = i_data;
  gl_Position = u_view_proj * vec4(p, 1.0);
}
)";

inline constexpr const char* kVolumePrelude = R"(#version 450 core
uniform vec2 u_viewport;
uniform vec3 u_eye, u_right, u_up, u_forward;
uniform int u_perspective;
uniform float u_tan_half_fov, u_aspect, u_ortho_half_h, u_near;
uniform float u_step;
uniform vec3 u_spacing;
uniform sampler2D u_lut;   // 256 x labels (256, or 1 for a volume without labels): intensity x label, straight RGB, opacity corrected for u_step
uniform sampler2D u_tmax;  // per pixel: distance to the nearest instrument
layout(location = 0) out vec4 o_color;

void pixelRay(out vec3 o, out vec3 d) {
  float nx = 2.0 * gl_FragCoord.x / u_viewport.x - 1.0;
  float ny = 2.0 * gl_FragCoord.y / u_viewport.y - 1.0;
  if (u_perspective != 0) {
    o = u_eye;
    d = normalize(u_forward + u_right * (nx * u_tan_half_fov * u_aspect) + u_up * (ny * u_tan_half_fov));
  } else {
    o = u_eye + u_right * (nx * u_ortho_half_h * u_aspect) + u_up * (ny * u_ortho_half_h);
    d = u_forward;
  }
}

// Ray parameter interval inside the box [lo, hi] (mm), clipped to the near plane and
// the instruments. Returns false when empty.
bool segment(vec3 o, vec3 d, vec3 lo, vec3 hi, out float t0, out float t1) {
  vec3 inv = 1.0 / d;
  vec3 ta = (lo - o) * inv, tb = (hi - o) * inv;
  vec3 tn = min(ta, tb), tf = max(ta, tb);
  t0 = max(max(tn.x, tn.y), tn.z);
  t1 = min(min(tf.x, tf.y), tf.z);
  float tnear = u_perspective != 0 ? u_near / dot(d, u_forward) : 0.0;
  t0 = max(t0, tnear);
  t1 = min(t1, texelFetch(u_tmax, ivec2(gl_FragCoord.xy), 0).r);
  return t1 > t0;
}

// Per-pixel sample phase in [0, 1): the same for every octant of a pixel, different
// between pixels, so that sampling rings become fine noise. Mirrors samplePhase() in
// render/sample_phase.h bit for bit.
float samplePhase() {
  uint h = uint(gl_FragCoord.x) * 747796405u + uint(gl_FragCoord.y) * 2891336453u;
  h = ((h >> ((h >> 28u) + 4u)) ^ h) * 277803737u;
  h = (h >> 22u) ^ h;
  return float(h & 0xffffu) / 65536.0;
}

vec4 classify(float v, uint label) {
  v = clamp(v, 0.0, 255.0);
  int i0 = min(int(v), 254);
  float f = v - float(i0);
  vec4 a = texelFetch(u_lut, ivec2(i0, int(label)), 0);
  vec4 b = texelFetch(u_lut, ivec2(i0 + 1, int(label)), 0);
  return a + (b - a) * f;
}

#if MS_PREINT
// Pre-integrated classification (render/preintegration.h): the premultiplied colour and
// opacity of the segment from front value sf to back value sb (0-255), in the row of
// the back sample's label.
uniform sampler2DArray u_preint;
uniform usampler2D u_preint_rows;
uniform sampler2DArray u_preint_depth;
float preintRow(uint label) {
#if MS_LABELS
  return float(texelFetch(u_preint_rows, ivec2(int(label), 0), 0).r);
#else
  return 0.0;
#endif
}
vec4 preintegrated(float sf, float sb, float row) {
  return textureLod(u_preint, vec3((vec2(sf, sb) + 0.5) / 256.0, row), 0.0);
}
// Where the segment deposits its opacity: 0 at the front sample, 1 at the back.
float preintDepth(float sf, float sb, float row) {
  return textureLod(u_preint_depth, vec3((vec2(sf, sb) + 0.5) / 256.0, row), 0.0).r;
}
// The segment from the front sample (value sf, label lf, at pf [voxels]) to the back
// one (sb, lb), dstep the step [voxels]: straight colour and opacity, where it deposits
// its opacity (0 front, 1 back) and the label that gives most of it. Labels are
// nearest-voxel: where lf and lb differ, the segment splits where the ray leaves the
// front sample's voxel, each part in its own label over its share of the step (the
// ramp split there too). Mirrors PreintegrationTable::segment().
struct Segment {
  vec4 c;
  float depth;
  uint label;
};
// rf and rb: the labels' table rows (preintRow()), which the caller carries along.
Segment preintSegment(float sf, float sb, uint lf, uint lb, float rf, float rb, vec3 pf, vec3 dstep) {
  Segment s;
#if MS_LABELS
  bvec3 still = equal(dstep, vec3(0.0));
  vec3 face = floor(pf) + vec3(greaterThan(dstep, vec3(0.0)));
  vec3 tt = mix((face - pf) / mix(dstep, vec3(1.0), vec3(still)), vec3(2.0), vec3(still));
  float w = lf == lb ? 1.0 : clamp(min(min(tt.x, tt.y), tt.z), 0.0, 1.0);
  float vm = mix(sf, sb, w);
  vec4 a = preintegrated(sf, vm, rf), b = preintegrated(vm, sb, rb);
  float aa = 1.0 - pow(max(1.0 - a.a, 1e-7), w), ba = 1.0 - pow(max(1.0 - b.a, 1e-7), 1.0 - w);
  float wb = (1.0 - aa) * ba;
  s.c.a = aa + wb;
  float inv = 1.0 / max(s.c.a, 1e-30);
  s.c.rgb = (a.rgb / max(a.a, 1e-30) * aa + b.rgb / max(b.a, 1e-30) * wb) * inv;
#if MS_SHADING
  s.depth = (aa * w * preintDepth(sf, vm, rf) + wb * (w + (1.0 - w) * preintDepth(vm, sb, rb))) * inv;
#endif
  s.label = aa >= wb ? lf : lb;
#else
  vec4 a = preintegrated(sf, sb, rb);
  s.c = vec4(a.rgb / max(a.a, 1e-30), a.a);
#if MS_SHADING
  s.depth = preintDepth(sf, sb, rb);
#endif
  s.label = lb;
#endif
  return s;
}
#endif

#if MS_SHADING
// Blinn-Phong on the gradient, mirroring shadeSample() in render/lighting.h (which
// explains the constants). Compiled in only for lit programs: no uniform branch in
// an unlit frame's loop.
uniform sampler2D u_material;  // 256 x 1: ambient, diffuse, specular, shininess per label
uniform vec3 u_light;          // towards a directional light (world)
uniform int u_coaxial;         // 1: the light sits at the eye and shines along each ray
const float kMinGradient = 6.0, kMinShadeWeight = 1.0 / 4096.0, kGradientStep = 1.0, kHalfStep = 0.5;
vec3 lightFor(vec3 d) { return u_coaxial != 0 ? -d : u_light; }
vec3 shadeSample(vec3 rgb, vec3 g, uint label, vec3 L, vec3 V, vec3 h) {  // h: the half vector of L and V
  float len = length(g);
  float w = smoothstep(kMinGradient, 2.0 * kMinGradient, len);
  if (w <= 0.0) return rgb;
  vec3 n = -g / len;
  if (dot(n, V) < 0.0) n = -n;
  vec4 m = texelFetch(u_material, ivec2(int(label), 0), 0);
  float diff = max(dot(n, L), 0.0);
  float spec = m.z * pow(max(dot(n, h), 0.0), m.w);
  vec3 lit = min(rgb * (m.x + m.y * diff) + spec, vec3(1.0));
  return mix(rgb, lit, w);
}
// The central difference at +-1 voxel on each axis of the interpolated field of a dense
// scan texture `vol`, at p [voxels] (inv_texels: the size of a texel in texture
// coordinates), in intensity per mm: the naive renderer's gradient, six fetches (the
// dense renderer reads the same from its gradient texture in one).
vec3 denseGradient(sampler3D vol, vec3 p, vec3 inv_texels) {
  vec3 g;
  for (int a = 0; a < 3; ++a) {
    vec3 h = vec3(0.0);
    h[a] = kGradientStep;
    g[a] = textureLod(vol, (p + h) * inv_texels, 0.0).r - textureLod(vol, (p - h) * inv_texels, 0.0).r;
  }
  return g * 255.0 / (2.0 * kGradientStep * u_spacing);
}
#endif

)";

// What both kinds of proxy cube share: the box, the atlas, and the samples a pixel's
// ray owns inside the box.
inline constexpr const char* kProxyPrelude = R"(
layout(early_fragment_tests) in;  // the saturation mask rejects before shading
flat in vec4 v_box;
uniform sampler3D u_atlas;
uniform usampler3D u_atlas_labels;
uniform int u_slot_edge;      // brick edge + 2 * MS_BORDER
uniform vec3 u_atlas_size;    // texels
uniform int u_has_labels;     // 0: every label is 0, skip the label fetch
uniform usamplerBuffer u_cells;  // see render/cell_table.h
uniform int u_cells_axis;
uniform int u_brick_edge;        // cell edge [voxels]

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
  if (u_has_labels == 0) return 0u;
  return texelFetch(u_atlas_labels, ivec3(v0) + clamp(ivec3(floor(l)), ivec3(0), ivec3(u_brick_edge - 1)), 0).r;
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
)";

inline constexpr const char* kOctantFs = R"(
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
)";

// Region proxies: one cube stands for a region of leaves (an octree node of the
// region edge, or a bigger leaf). The fragment walks the cells its segment crosses,
// front to back: nothing visible is skipped, a mean-only cell composites in closed
// form, a brick cell samples its atlas slot; the ray stops once it is opaque.
inline constexpr const char* kRegionFs = R"(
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
)";

// Ray bounds (render/ray_bounds.h): one quad per outer face of a visible block, on the
// block's box grown by a voxel; each fragment gives its ray parameter to the nearest
// entry (a face seen from outside) or, negated, to the farthest exit, under GL_MIN.
inline constexpr const char* kBoundsVs = R"(#version 450 core
layout(location = 1) in vec4 i_box;    // xyz: low corner [voxels], w: edge [voxels]
layout(location = 2) in uvec4 i_face;  // x: axis * 2 + side (1: the high face)
uniform mat4 u_view_proj;
uniform vec3 u_spacing;
uniform vec3 u_eye, u_forward;
uniform int u_perspective;
out vec3 v_world;
flat out int v_front;
void main() {
  const ivec2 quad[6] = ivec2[](ivec2(0, 0), ivec2(1, 0), ivec2(1, 1), ivec2(0, 0), ivec2(1, 1), ivec2(0, 1));
  int axis = int(i_face.x >> 1u);
  float side = float(i_face.x & 1u);
  ivec2 q = quad[gl_VertexID];
  vec3 c;
  c[axis] = side;
  c[(axis + 1) % 3] = float(q.x);
  c[(axis + 2) % 3] = float(q.y);
  vec3 p = (i_box.xyz + c * i_box.w) * u_spacing;
  // Seen from outside: the eye (or, for parallel rays, the view direction) lies on the
  // face's outward side.
  vec3 n = vec3(0.0);
  n[axis] = side * 2.0 - 1.0;
  v_front = (u_perspective != 0 ? dot(n, u_eye - p) : -dot(n, u_forward)) > 0.0 ? 1 : 0;
  v_world = p;
  gl_Position = u_view_proj * vec4(p, 1.0);
}
)";

inline constexpr const char* kBoundsFs = R"(#version 450 core
in vec3 v_world;
flat in int v_front;
uniform vec3 u_eye, u_forward;
uniform int u_perspective;
layout(location = 0) out vec2 o_bounds;
void main() {
  float t = u_perspective != 0 ? length(v_world - u_eye) : dot(v_world - u_eye, u_forward);
  o_bounds = v_front != 0 ? vec2(t, 1e30) : vec2(1e30, -t);
}
)";

// The dense octant renderer (Proxies::kDense): each pixel marches the dense scan between
// its ray bounds, front to back, stopping once opaque. No branch in the loop but the
// lighting's (compiled in only for lit programs); labels are fetched only in the
// MS_LABELS variant.
inline constexpr const char* kDenseFs = R"(
uniform sampler3D u_volume;
uniform usampler3D u_volume_labels;
uniform sampler2D u_bounds;    // r: nearest entry, g: minus the farthest exit
uniform vec3 u_dims;           // the scan's extent [voxels]
uniform vec3 u_texels;         // the texture's: the scan and a layer of padding
uniform int u_from_near;       // 1: a visible block crosses the near plane; start there
// The operating field (render/fluid_volume.h): R fill, G blood share, B char, over the
// same texels; u_has_fluid 0 until there is any.
uniform sampler3D u_fluid;
uniform int u_has_fluid;
#if MS_LOD
// Level of detail (render/level_of_detail.h): each ray samples one mip level, with
// steps of that level's voxel.
uniform float u_voxel_mm;      // level 0's voxel: its widest side [mm]
uniform float u_min_lod;       // the coarsest level that holds the scan's detail
uniform float u_max_lod;       // the coarsest level this view samples
uniform float u_level_rows;    // pre-integration rows per level (levels stack)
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
uniform sampler3D u_gradients;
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
)";

inline constexpr const char* kNaiveFs = R"(
uniform sampler3D u_volume;
uniform usampler3D u_volume_labels;
uniform vec3 u_dims;           // the scan's extent [voxels]
uniform int u_has_labels;      // 0: every label is 0, skip the label fetch
uniform int u_early_termination;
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
  if (u_has_labels != 0) l_prev = texelFetch(u_volume_labels, clamp(ivec3(floor(p_prev)), ivec3(0), last), 0).r;
  float r_prev = preintRow(l_prev);
#endif
  for (int i = 0; i < n; ++i) {
    float t = (k0 + float(i) + phase) * u_step;
    vec3 pv = (o + d * t) / u_spacing;
    float v = texture(u_volume, pv / u_dims).r * 255.0;
    uint label = 0u;
    if (u_has_labels != 0) label = texelFetch(u_volume_labels, clamp(ivec3(floor(pv)), ivec3(0), last), 0).r;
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
)";

}  // namespace microsim::shaders
