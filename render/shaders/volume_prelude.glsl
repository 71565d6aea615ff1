layout(binding = MS_UNIT_LUT) uniform sampler2D u_lut;   // 256 x labels (256, or 1 for a volume without labels): intensity x label, straight RGB, opacity corrected for u_step
layout(binding = MS_UNIT_TMAX) uniform sampler2D u_tmax;  // per pixel: distance to the nearest instrument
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
layout(binding = MS_UNIT_PREINT) uniform sampler2DArray u_preint;
layout(binding = MS_UNIT_PREINT_ROWS) uniform usampler2D u_preint_rows;
layout(binding = MS_UNIT_PREINT_DEPTH) uniform sampler2DArray u_preint_depth;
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
layout(binding = MS_UNIT_MATERIAL) uniform sampler2D u_material;  // 256 x 1: ambient, diffuse, specular, shininess per label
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

