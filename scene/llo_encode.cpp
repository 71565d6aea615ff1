#include "scene/llo_encode.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "scene/error.h"

namespace microsim {
namespace {

// Statistics of one octant, merged bottom-up from brick-sized cells.
struct Stats {
  uint64_t sum = 0, sumsq = 0;
  uint32_t label_mask = 0;
  uint8_t min = 255, max = 0, lmin = 255, lmax = 0;
  void merge(const Stats& o) noexcept {
    sum += o.sum;
    sumsq += o.sumsq;
    label_mask |= o.label_mask;
    min = std::min(min, o.min);
    max = std::max(max, o.max);
    lmin = std::min(lmin, o.lmin);
    lmax = std::max(lmax, o.lmax);
  }
};

class Encoder {
 public:
  Encoder(const Volume& v, const LloParams& p, int n, int l, const std::function<void(double)>& on_progress)
      : v_(v), p_(p), n_(n), l_(l), on_progress_(on_progress) {}

  // The share of the work each pass takes, for the progress fraction: reading the
  // voxels into the pyramid's base is half, counting a tenth, building the rest.
  static constexpr double kBaseShare = 0.5, kCountShare = 0.1;
  void progress(double fraction) {
    if (!on_progress_) return;
    const int pct = int(fraction * 100.0);
    if (pct == last_pct_) return;
    last_pct_ = pct;
    on_progress_(std::min(fraction, 1.0));
  }
  // Builds from the root, reporting the share of the cube covered as it goes.
  uint32_t build(Llo& llo, EncodeCounts& counts) {
    covered_ = 0.0;
    building_ = true;
    const uint32_t root = visit(CodeKey::root(), true, &llo, counts);
    building_ = false;
    progress(1.0);
    return root;
  }

  void buildPyramid() {
    const int cl = n_ - l_;  // level of brick-sized cells
    levels_.resize(size_t(cl) + 1);
    const int c = 1 << cl;
    levels_[size_t(cl)].assign(size_t(c) * size_t(c) * size_t(c), Stats{});
    cellStats(levels_[size_t(cl)], c);
    for (int lev = cl - 1; lev >= 0; --lev) {
      const int e = 1 << lev;
      std::vector<Stats>& dst = levels_[size_t(lev)];
      const std::vector<Stats>& src = levels_[size_t(lev) + 1];
      dst.assign(size_t(e) * size_t(e) * size_t(e), Stats{});
      const size_t se = size_t(e) * 2;
      for (int z = 0; z < e; ++z)
        for (int y = 0; y < e; ++y)
          for (int x = 0; x < e; ++x) {
            Stats& s = dst[(size_t(z) * size_t(e) + size_t(y)) * size_t(e) + size_t(x)];
            for (int k = 0; k < 8; ++k) {
              const size_t cx = size_t(2 * x + (k & 1)), cy = size_t(2 * y + ((k >> 1) & 1)),
                           cz = size_t(2 * z + ((k >> 2) & 1));
              s.merge(src[(cz * se + cy) * se + cx]);
            }
          }
    }
  }

  // Counts (build == false) or builds (build == true) the subtree of key k.
  // Returns the node index when building (kNoNode for white).
  uint32_t visit(CodeKey k, bool build, Llo* llo, EncodeCounts& counts) {
    const Stats& s = stats(k);
    const int edge = int(k.edge(n_));
    if (isWhite(s)) {
      counts.white_dropped++;
      covered(edge);
      return kNoNode;
    }
    const bool homogeneous = s.lmin == s.lmax && mse(s, edge) <= maxMse();
    const bool leaf = homogeneous || edge == (1 << l_);
    uint32_t idx = kNoNode;
    counts.nodes++;
    if (build) {
      idx = k.level() == 0 ? 0 : llo->allocNode();
      LloNode& nd = llo->node(idx);
      nd.key = k;
      nd.min = s.min;
      nd.max = s.max;
      nd.mean = mean(s, edge);
      nd.label_mask = s.label_mask;
      nd.label = s.lmin;
      nd.brick = kNoBrick;
    }
    if (leaf) {
      if (homogeneous) {
        counts.mean_leaves++;
        if (build) {
          llo->node(idx).kind = NodeKind::kMean;
          llo->mapCells(idx);
        }
      } else {
        counts.voxel_leaves++;
        if (build) {
          LloNode& nd = llo->node(idx);
          nd.kind = NodeKind::kBrick;
          nd.brick = llo->allocBrick();
          copyBrick(*llo, nd);
          llo->mapCells(idx);
        }
      }
      covered(edge);
      return idx;
    }
    if (build) llo->node(idx).kind = NodeKind::kInterior;
    for (int c = 0; c < 8; ++c) {
      const uint32_t child = visit(k.child(c), build, llo, counts);
      if (build) llo->node(idx).children[c] = child;
    }
    return idx;
  }

 private:
  void covered(int edge) {
    if (!building_ || !on_progress_) return;
    covered_ += double(edge) * edge * edge;
    const double cube = std::ldexp(1.0, 3 * n_);
    progress(kBaseShare + kCountShare + (1.0 - kBaseShare - kCountShare) * covered_ / cube);
  }
  const Stats& stats(CodeKey k) const {
    const size_t e = size_t(1) << k.level();
    return levels_[size_t(k.level())][(size_t(k.z()) * e + k.y()) * e + k.x()];
  }
  bool isWhite(const Stats& s) const noexcept { return int(s.max) <= p_.threshold && s.lmax == 0; }
  static uint8_t mean(const Stats& s, int edge) noexcept {
    const double n = double(edge) * edge * edge;
    return uint8_t(std::lround(double(s.sum) / n));
  }
  // Mean squared error of reconstructing the octant from its rounded mean.
  static double mse(const Stats& s, int edge) noexcept {
    const double n = double(edge) * edge * edge;
    const double m = mean(s, edge);
    // sum((x - m)^2) = sumsq - 2 m sum + n m^2, exact in integers when m is an integer.
    const double e = double(s.sumsq) - 2.0 * m * double(s.sum) + n * m * m;
    return std::max(0.0, e) / n;
  }
  double maxMse() const noexcept {
    // ν = 0 keeps only exact octants; otherwise strictly below ν.
    return p_.variance <= 0.0 ? 0.0 : std::nextafter(p_.variance, 0.0);
  }

  void cellStats(std::vector<Stats>& cells, int c) {
    const int b = 1 << l_;
    const glm::ivec3 d = v_.dims;
    const bool labels = v_.hasLabels();
    // Rows of the real extent: accumulate each brick-wide run into its cell.
    for (int z = 0; z < d.z; ++z) {
      progress(kBaseShare * double(z) / double(d.z));
      for (int y = 0; y < d.y; ++y) {
        const uint8_t* row = v_.samples.data() + v_.index(0, y, z);
        const uint8_t* lrow = labels ? v_.labels.data() + v_.index(0, y, z) : nullptr;
        Stats* crow = cells.data() + ((size_t(z >> l_) * size_t(c)) + size_t(y >> l_)) * size_t(c);
        for (int x0 = 0; x0 < d.x; x0 += b) {
          const int len = std::min(b, d.x - x0);
          uint32_t sum = 0, sumsq = 0;
          uint8_t mn = 255, mx = 0;
          for (int i = 0; i < len; ++i) {
            const uint32_t s = row[x0 + i];
            sum += s;
            sumsq += s * s;
            mn = std::min<uint8_t>(mn, uint8_t(s));
            mx = std::max<uint8_t>(mx, uint8_t(s));
          }
          Stats& cs = crow[x0 >> l_];
          cs.sum += sum;
          cs.sumsq += sumsq;
          cs.min = std::min(cs.min, mn);
          cs.max = std::max(cs.max, mx);
          if (labels) {
            uint8_t lmn = 255, lmx = 0;
            uint32_t mask = 0;
            for (int i = 0; i < len; ++i) {
              const uint8_t lb = lrow[x0 + i];
              lmn = std::min(lmn, lb);
              lmx = std::max(lmx, lb);
              mask |= labelBit(lb);
            }
            cs.lmin = std::min(cs.lmin, lmn);
            cs.lmax = std::max(cs.lmax, lmx);
            cs.label_mask |= mask;
          }
        }
      }
    }
    // Padding voxels (outside the real extent) are zero with label 0.
    const size_t per_cell = size_t(b) * size_t(b) * size_t(b);
    for (int cz = 0; cz < c; ++cz)
      for (int cy = 0; cy < c; ++cy)
        for (int cx = 0; cx < c; ++cx) {
          const glm::ivec3 o = glm::ivec3(cx, cy, cz) * b;
          const glm::ivec3 in = glm::clamp(d - o, glm::ivec3(0), glm::ivec3(b));
          const size_t inside = size_t(in.x) * size_t(in.y) * size_t(in.z);
          Stats& cs = cells[(size_t(cz) * size_t(c) + size_t(cy)) * size_t(c) + size_t(cx)];
          if (!labels && inside > 0) {
            cs.lmin = cs.lmax = 0;
            cs.label_mask |= labelBit(0);
          }
          if (inside < per_cell) {
            cs.min = 0;
            cs.lmin = 0;
            cs.label_mask |= labelBit(0);
          }
        }
  }

  void copyBrick(Llo& llo, const LloNode& nd) const {
    const int b = 1 << l_;
    const glm::ivec3 o = llo.nodeOrigin(nd);
    uint8_t* dst = llo.brickSamples(nd.brick);
    uint8_t* ldst = llo.brickLabels(nd.brick);
    std::memset(dst, 0, llo.brickVoxels());
    std::memset(ldst, 0, llo.brickVoxels());
    const glm::ivec3 d = v_.dims;
    const int len = std::clamp(d.x - o.x, 0, b);
    for (int z = 0; z < b && o.z + z < d.z; ++z)
      for (int y = 0; y < b && o.y + y < d.y; ++y) {
        const size_t src = v_.index(o.x, o.y + y, o.z + z);
        const size_t off = (size_t(z) * size_t(b) + size_t(y)) * size_t(b);
        std::memcpy(dst + off, v_.samples.data() + src, size_t(len));
        if (v_.hasLabels()) std::memcpy(ldst + off, v_.labels.data() + src, size_t(len));
      }
  }

  const Volume& v_;
  const LloParams& p_;
  int n_, l_;
  std::vector<std::vector<Stats>> levels_;
  const std::function<void(double)>& on_progress_;
  int last_pct_ = -1;
  double covered_ = 0.0;
  bool building_ = false;
};

}  // namespace

Llo encodeLlo(const Volume& v, const LloParams& params, EncodeCounts* counts_out, size_t spare_nodes,
              size_t spare_bricks, const std::function<void(double)>& on_progress) {
  validateVolume(v);
  const int b = params.min_edge;
  if (b < 1 || b > 64 || (b & (b - 1)) != 0)
    throw InputError(v.source, "--min-edge " + std::to_string(b) + " must be a power of two in 1..64");
  if (!(params.variance >= 0.0) || !std::isfinite(params.variance))
    throw InputError(v.source, "--variance must be a finite number >= 0");
  if (params.threshold < -1 || params.threshold > 255)
    throw InputError(v.source, "--threshold must be in -1..255");
  int l = 0;
  while ((1 << l) < b) ++l;
  const int n = std::max(paddedLog2(v.dims), l);

  Encoder enc(v, params, n, l, on_progress);
  enc.buildPyramid();
  EncodeCounts counts;
  enc.visit(CodeKey::root(), false, nullptr, counts);
  enc.progress(Encoder::kBaseShare + Encoder::kCountShare);

  Llo::Meta meta;
  meta.dims = v.dims;
  meta.spacing_mm = v.spacing_mm;
  meta.voxel_to_world = v.voxel_to_world;
  meta.window = v.window;
  meta.params = params;
  meta.tree_log2 = n;
  meta.brick_log2 = l;
  meta.has_labels = v.hasLabels();
  Llo llo(meta, std::max<size_t>(counts.nodes, 1) + spare_nodes, counts.voxel_leaves + spare_bricks);
  EncodeCounts built;
  enc.build(llo, built);
  if (counts_out) *counts_out = built;
  return llo;
}

}  // namespace microsim
