#include "scene/llo.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "scene/input_limits.h"

namespace microsim {

bool Llo::sameShape(const Llo& o) const noexcept {
  return meta_.dims == o.meta_.dims && meta_.tree_log2 == o.meta_.tree_log2 && meta_.brick_log2 == o.meta_.brick_log2 &&
         nodes_.size() == o.nodes_.size() && samples_.size() == o.samples_.size() &&
         labels_.size() == o.labels_.size() && cell_leaf_.size() == o.cell_leaf_.size() &&
         brick_capacity_ == o.brick_capacity_ && free_nodes_.capacity() >= o.nodes_.size() &&
         free_bricks_.capacity() >= o.brick_capacity_;
}

void Llo::restoreFrom(const Llo& o) noexcept {
  std::copy(o.nodes_.begin(), o.nodes_.end(), nodes_.begin());
  std::copy(o.samples_.begin(), o.samples_.end(), samples_.begin());
  std::copy(o.labels_.begin(), o.labels_.end(), labels_.begin());
  std::copy(o.cell_leaf_.begin(), o.cell_leaf_.end(), cell_leaf_.begin());
  // Within the reserved capacity (sameShape): assign() does not reallocate.
  free_nodes_.assign(o.free_nodes_.begin(), o.free_nodes_.end());
  free_bricks_.assign(o.free_bricks_.begin(), o.free_bricks_.end());
  node_used_ = o.node_used_;
  brick_used_ = o.brick_used_;
  meta_ = o.meta_;
}

Llo::Llo(const Meta& meta, size_t node_capacity, size_t brick_capacity) : meta_(meta) {
  if (meta.tree_log2 < meta.brick_log2 || meta.tree_log2 > 12 || meta.brick_log2 < 0 || meta.brick_log2 > 6)
    throw std::length_error("LLO geometry out of range");
  node_capacity = std::max<size_t>(node_capacity, 1);
  nodes_.assign(node_capacity, LloNode{});
  free_nodes_.reserve(node_capacity);
  brick_capacity_ = brick_capacity;
  samples_.assign(brick_capacity * brickVoxels(), 0);
  labels_.assign(brick_capacity * brickVoxels(), 0);
  free_bricks_.reserve(brick_capacity);
  const size_t cells = size_t(cellsPerAxis()) * size_t(cellsPerAxis()) * size_t(cellsPerAxis());
  cell_leaf_.assign(cells, kNoNode);
  node_used_ = 1;
  LloNode& r = nodes_[0];
  r = LloNode{};
  r.key = CodeKey::root();
  r.kind = NodeKind::kEmpty;
  r.brick = kNoBrick;
  std::fill(std::begin(r.children), std::end(r.children), kNoNode);
}

uint64_t Llo::bytesFor(const Meta& meta, uint64_t node_capacity, uint64_t brick_capacity) noexcept {
  const int cell_log2 = std::max(0, meta.tree_log2 - meta.brick_log2);
  const uint64_t cells = uint64_t(1) << std::min(60, 3 * cell_log2);
  const uint64_t brick_voxels = uint64_t(1) << std::min(60, 3 * std::max(0, meta.brick_log2));
  const uint64_t nodes = mulSat(std::max<uint64_t>(node_capacity, 1), sizeof(LloNode) + sizeof(uint32_t));
  const uint64_t bricks = mulSat(brick_capacity, addSat(mulSat(brick_voxels, 2), sizeof(uint32_t)));
  return addSat(addSat(nodes, bricks), mulSat(cells, sizeof(uint32_t)));
}

void Llo::reserveSpare(size_t extra_nodes, size_t extra_bricks) {
  nodes_.resize(nodes_.size() + extra_nodes, LloNode{});
  free_nodes_.reserve(nodes_.size());
  brick_capacity_ += extra_bricks;
  samples_.resize(brick_capacity_ * brickVoxels(), 0);
  labels_.resize(brick_capacity_ * brickVoxels(), 0);
  free_bricks_.reserve(brick_capacity_);
}

uint32_t Llo::allocNode() noexcept {
  uint32_t i;
  if (!free_nodes_.empty()) {
    i = free_nodes_.back();
    free_nodes_.pop_back();
  } else if (node_used_ < nodes_.size()) {
    i = uint32_t(node_used_++);
  } else {
    return kNoNode;
  }
  LloNode& n = nodes_[i];
  n = LloNode{};
  n.brick = kNoBrick;
  std::fill(std::begin(n.children), std::end(n.children), kNoNode);
  return i;
}

uint32_t Llo::allocBrick() noexcept {
  if (!free_bricks_.empty()) {
    const uint32_t b = free_bricks_.back();
    free_bricks_.pop_back();
    return b;
  }
  if (brick_used_ < brick_capacity_) return uint32_t(brick_used_++);
  return kNoBrick;
}

void Llo::freeNode(uint32_t i) noexcept {
  nodes_[i].kind = NodeKind::kEmpty;
  free_nodes_.push_back(i);  // capacity reserved at construction
}

void Llo::freeBrick(uint32_t b) noexcept { free_bricks_.push_back(b); }

void Llo::mapCells(uint32_t i, bool clear) noexcept {
  const LloNode& n = nodes_[i];
  const int shift = meta_.brick_log2;
  const glm::ivec3 o = nodeOrigin(n) >> shift;
  const int e = std::max(1, nodeEdge(n) >> shift);
  const size_t c = size_t(cellsPerAxis());
  const uint32_t v = clear ? kNoNode : i;
  for (int z = o.z; z < o.z + e; ++z)
    for (int y = o.y; y < o.y + e; ++y) {
      uint32_t* row = cell_leaf_.data() + (size_t(z) * c + size_t(y)) * c + size_t(o.x);
      std::fill(row, row + e, v);
    }
}

uint32_t Llo::find(CodeKey k) const noexcept {
  if (!k.valid() || k.level() > meta_.tree_log2) return kNoNode;
  uint32_t i = 0;
  for (int l = 0; l < k.level(); ++l) {
    const LloNode& n = nodes_[i];
    if (n.kind != NodeKind::kInterior) return kNoNode;
    const int shift = k.level() - l - 1;
    const int c = int(((k.x() >> shift) & 1) | (((k.y() >> shift) & 1) << 1) | (((k.z() >> shift) & 1) << 2));
    i = n.children[c];
    if (i == kNoNode) return kNoNode;
  }
  return nodes_[i].kind == NodeKind::kEmpty ? kNoNode : i;
}

template <bool kLabel>
uint8_t Llo::voxelAt(int x, int y, int z) const noexcept {
  const int e = treeEdge();
  if (unsigned(x) >= unsigned(e) || unsigned(y) >= unsigned(e) || unsigned(z) >= unsigned(e)) return 0;
  const int s = meta_.brick_log2;
  const uint32_t leaf = leafAtCell(x >> s, y >> s, z >> s);
  if (leaf == kNoNode) return 0;
  const LloNode& n = nodes_[leaf];
  if (n.kind == NodeKind::kMean) return kLabel ? n.label : n.mean;
  const int m = brickEdge() - 1;
  const size_t i = ((size_t(z & m) << s) + size_t(y & m)) << s | size_t(x & m);
  return kLabel ? brickLabels(n.brick)[i] : brickSamples(n.brick)[i];
}

uint8_t Llo::sampleAt(int x, int y, int z) const noexcept { return voxelAt<false>(x, y, z); }
uint8_t Llo::labelAt(int x, int y, int z) const noexcept { return voxelAt<true>(x, y, z); }

namespace {
// Runs inside a brick row are short (one voxel of border, or a brick's edge); a call
// to memcpy per run costs more than the copy. Constant sizes inline as one move.
inline void copyRun(uint8_t* d, const uint8_t* src, int len) noexcept {
  if (len == 8) std::memcpy(d, src, 8);
  else if (len < 8) for (int i = 0; i < len; ++i) d[i] = src[i];
  else std::memcpy(d, src, size_t(len));
}
inline void fillRun(uint8_t* d, uint8_t v, int len) noexcept {
  if (len < 16) for (int i = 0; i < len; ++i) d[i] = v;
  else std::memset(d, v, size_t(len));
}
}  // namespace

void Llo::copyRowClamped(int x0, int y, int z, int len, uint8_t* out_s, uint8_t* out_l) const noexcept {
  const int e = treeEdge(), s = meta_.brick_log2, b = brickEdge(), m = b - 1;
  y = std::clamp(y, 0, e - 1);
  z = std::clamp(z, 0, e - 1);
  int i = 0;
  while (i < len) {
    const int x = std::clamp(x0 + i, 0, e - 1);
    // Voxels left of or right of the cube repeat the edge one by one; inside, whole
    // runs to the end of the current cell.
    int run = 1;
    if (x0 + i >= 0 && x0 + i < e) run = std::min(len - i, b - (x & m));
    const uint32_t leaf = leafAtCell(x >> s, y >> s, z >> s);
    if (leaf == kNoNode) {
      fillRun(out_s + i, 0, run);
      if (out_l) fillRun(out_l + i, 0, run);
    } else {
      const LloNode& n = nodes_[leaf];
      if (n.kind == NodeKind::kMean) {
        fillRun(out_s + i, n.mean, run);
        if (out_l) fillRun(out_l + i, n.label, run);
      } else {
        const size_t off = ((size_t(z & m) << s) + size_t(y & m)) << s | size_t(x & m);
        copyRun(out_s + i, brickSamples(n.brick) + off, run);
        if (out_l) copyRun(out_l + i, brickLabels(n.brick) + off, run);
      }
    }
    i += run;
  }
}

namespace {
// Along one axis: runs of destination voxels whose clamped source coordinates are
// consecutive and inside one brick cell.
struct AxisRuns {
  struct Run {
    int dst, src, len;
  };
  Run run[2 * Llo::kMaxCopyEdge];
  int count = 0;
  AxisRuns(int lo, int size, int edge, int brick) noexcept {
    for (int i = 0; i < size;) {
      const int v = lo + i;
      if (v < 0 || v >= edge) {  // clamped: repeats the edge voxel, one at a time
        run[count++] = {i, std::clamp(v, 0, edge - 1), 1};
        ++i;
        continue;
      }
      const int len = std::min({size - i, brick - (v & (brick - 1)), edge - v});
      run[count++] = {i, v, len};
      i += len;
    }
  }
};
}  // namespace

// Inside the cube (no clamping) the 27 cells around the brick cell are looked up once,
// then each of the (b+2)^2 rows is its -x voxel, the cell's b voxels and its +x voxel.
void Llo::copyPaddedCell(glm::ivec3 cell, uint8_t* out_s, uint8_t* out_l, size_t row_stride,
                         size_t slice_stride) const noexcept {
  const int b = brickEdge(), s = meta_.brick_log2, se = b + 2;
  if (row_stride == 0) row_stride = size_t(se);
  if (slice_stride == 0) slice_stride = row_stride * size_t(se);
  if (glm::any(glm::equal(cell, glm::ivec3(0))) || glm::any(glm::equal(cell, glm::ivec3(cellsPerAxis() - 1)))) {
    // At a face of the cube: the clamped rows.
    for (int z = 0; z < se; ++z)
      for (int y = 0; y < se; ++y) {
        const size_t d = size_t(z) * slice_stride + size_t(y) * row_stride;
        const glm::ivec3 o = cell * b - 1;
        copyRowClamped(o.x, o.y + y, o.z + z, se, out_s + d, out_l ? out_l + d : nullptr);
      }
    return;
  }
  struct Src {
    const uint8_t* samples;  // null: constant
    const uint8_t* labels;
    uint8_t mean, label;
  } src[27];
  for (int dz = 0; dz < 3; ++dz)
    for (int dy = 0; dy < 3; ++dy)
      for (int dx = 0; dx < 3; ++dx) {
        const uint32_t leaf = leafAtCell(cell.x + dx - 1, cell.y + dy - 1, cell.z + dz - 1);
        Src& r = src[dx + 3 * dy + 9 * dz];
        r = {nullptr, nullptr, 0, 0};
        if (leaf == kNoNode) continue;
        const LloNode& n = nodes_[leaf];
        if (n.kind == NodeKind::kBrick) r = {brickSamples(n.brick), brickLabels(n.brick), 0, 0};
        else r = {nullptr, nullptr, n.mean, n.label};
      }
  // Per padded coordinate: which neighbour (0, 1, 2) and the voxel within it.
  auto cellOf = [b](int i) { return i == 0 ? 0 : (i == b + 1 ? 2 : 1); };
  auto localOf = [b](int i) { return i == 0 ? b - 1 : (i == b + 1 ? 0 : i - 1); };
  for (int z = 0; z < se; ++z)
    for (int y = 0; y < se; ++y) {
      const size_t d = size_t(z) * slice_stride + size_t(y) * row_stride;
      const int cz = cellOf(z), cy = cellOf(y);
      const size_t row = (size_t(localOf(z)) << s | size_t(localOf(y))) << s;
      const Src* r = src + 3 * cy + 9 * cz;
      // -x voxel, the b middle ones, +x voxel.
      out_s[d] = r[0].samples ? r[0].samples[row + size_t(b - 1)] : r[0].mean;
      out_s[d + size_t(b) + 1] = r[2].samples ? r[2].samples[row] : r[2].mean;
      if (r[1].samples) copyRun(out_s + d + 1, r[1].samples + row, b);
      else fillRun(out_s + d + 1, r[1].mean, b);
      if (!out_l) continue;
      out_l[d] = r[0].labels ? r[0].labels[row + size_t(b - 1)] : r[0].label;
      out_l[d + size_t(b) + 1] = r[2].labels ? r[2].labels[row] : r[2].label;
      if (r[1].labels) copyRun(out_l + d + 1, r[1].labels + row, b);
      else fillRun(out_l + d + 1, r[1].label, b);
    }
}

void Llo::copyBoxClamped(glm::ivec3 lo, glm::ivec3 size, uint8_t* out_s, uint8_t* out_l) const noexcept {
  // A brick cell with its border (an atlas slot).
  const glm::ivec3 cell = (lo + 1) >> meta_.brick_log2;
  if (size == glm::ivec3(brickEdge() + 2) && ((lo + 1) & (brickEdge() - 1)) == glm::ivec3(0) &&
      glm::all(glm::greaterThanEqual(cell, glm::ivec3(0))) && glm::all(glm::lessThan(cell, glm::ivec3(cellsPerAxis())))) {
    copyPaddedCell(cell, out_s, out_l);
    return;
  }
  if (size.x > kMaxCopyEdge || size.y > kMaxCopyEdge || size.z > kMaxCopyEdge) {
    size_t k = 0;
    for (int z = 0; z < size.z; ++z)
      for (int y = 0; y < size.y; ++y, k += size_t(size.x))
        copyRowClamped(lo.x, lo.y + y, lo.z + z, size.x, out_s + k, out_l ? out_l + k : nullptr);
    return;
  }
  const int e = treeEdge(), b = brickEdge(), s = meta_.brick_log2, m = b - 1;
  const AxisRuns rx(lo.x, size.x, e, b), ry(lo.y, size.y, e, b), rz(lo.z, size.z, e, b);
  const size_t row = size_t(size.x), slice = row * size_t(size.y);
  for (int iz = 0; iz < rz.count; ++iz)
    for (int iy = 0; iy < ry.count; ++iy)
      for (int ix = 0; ix < rx.count; ++ix) {
        const AxisRuns::Run &a = rx.run[ix], &bb = ry.run[iy], &c = rz.run[iz];
        const uint32_t leaf = leafAtCell(a.src >> s, bb.src >> s, c.src >> s);
        const LloNode* n = leaf == kNoNode ? nullptr : &nodes_[leaf];
        if (!n || n->kind != NodeKind::kBrick) {
          const uint8_t v = n ? n->mean : 0, l = n ? n->label : 0;
          for (int z = 0; z < c.len; ++z)
            for (int y = 0; y < bb.len; ++y) {
              const size_t d = size_t(c.dst + z) * slice + size_t(bb.dst + y) * row + size_t(a.dst);
              fillRun(out_s + d, v, a.len);
              if (out_l) fillRun(out_l + d, l, a.len);
            }
          continue;
        }
        const uint8_t* bs = brickSamples(n->brick);
        const uint8_t* bl = brickLabels(n->brick);
        for (int z = 0; z < c.len; ++z)
          for (int y = 0; y < bb.len; ++y) {
            const size_t d = size_t(c.dst + z) * slice + size_t(bb.dst + y) * row + size_t(a.dst);
            const size_t off = ((size_t((c.src + z) & m) << s) + size_t((bb.src + y) & m)) << s | size_t(a.src & m);
            copyRun(out_s + d, bs + off, a.len);
            if (out_l) copyRun(out_l + d, bl + off, a.len);
          }
      }
}

float Llo::sampleTrilinear(glm::vec3 p) const noexcept {
  const float hi = float(treeEdge() - 1);
  const glm::vec3 q = glm::clamp(p - 0.5f, glm::vec3(0.0f), glm::vec3(hi));
  const glm::ivec3 i0 = glm::ivec3(glm::floor(q));
  const glm::ivec3 i1 = glm::min(i0 + 1, glm::ivec3(treeEdge() - 1));
  const glm::vec3 f = q - glm::vec3(i0);
  auto s = [&](int x, int y, int z) { return float(sampleAt(x, y, z)); };
  const float c00 = glm::mix(s(i0.x, i0.y, i0.z), s(i1.x, i0.y, i0.z), f.x);
  const float c10 = glm::mix(s(i0.x, i1.y, i0.z), s(i1.x, i1.y, i0.z), f.x);
  const float c01 = glm::mix(s(i0.x, i0.y, i1.z), s(i1.x, i0.y, i1.z), f.x);
  const float c11 = glm::mix(s(i0.x, i1.y, i1.z), s(i1.x, i1.y, i1.z), f.x);
  return glm::mix(glm::mix(c00, c10, f.y), glm::mix(c01, c11, f.y), f.z);
}

void Llo::decodeCube(std::vector<uint8_t>& samples, std::vector<uint8_t>& labels) const {
  const size_t e = size_t(treeEdge());
  samples.assign(e * e * e, 0);
  labels.assign(e * e * e, 0);
  const int s = meta_.brick_log2;
  const size_t b = size_t(brickEdge());
  const int c = cellsPerAxis();
  for (int cz = 0; cz < c; ++cz)
    for (int cy = 0; cy < c; ++cy)
      for (int cx = 0; cx < c; ++cx) {
        const uint32_t leaf = leafAtCell(cx, cy, cz);
        if (leaf == kNoNode) continue;
        const LloNode& n = nodes_[leaf];
        for (size_t z = 0; z < b; ++z)
          for (size_t y = 0; y < b; ++y) {
            const size_t dst = ((size_t(cz << s) + z) * e + size_t(cy << s) + y) * e + size_t(cx << s);
            if (n.kind == NodeKind::kMean) {
              std::memset(samples.data() + dst, n.mean, b);
              std::memset(labels.data() + dst, n.label, b);
            } else {
              const size_t src = (z * b + y) * b;
              std::memcpy(samples.data() + dst, brickSamples(n.brick) + src, b);
              std::memcpy(labels.data() + dst, brickLabels(n.brick) + src, b);
            }
          }
      }
}

Volume Llo::decode() const {
  Volume v;
  v.dims = meta_.dims;
  v.spacing_mm = meta_.spacing_mm;
  v.voxel_to_world = meta_.voxel_to_world;
  v.window = meta_.window;
  v.samples.resize(v.voxelCount());
  v.labels.resize(v.voxelCount());
  for (int z = 0; z < v.dims.z; ++z)
    for (int y = 0; y < v.dims.y; ++y)
      for (int x = 0; x < v.dims.x; ++x) {
        const size_t i = v.index(x, y, z);
        v.samples[i] = sampleAt(x, y, z);
        v.labels[i] = labelAt(x, y, z);
      }
  return v;
}

EditStatus Llo::ensureBrickAt(int x, int y, int z, uint32_t* leaf_out, SplitCallback on_split, void* ctx) noexcept {
  const int s = meta_.brick_log2;
  uint32_t leaf = leafAtCell(x >> s, y >> s, z >> s);
  if (leaf == kNoNode) return EditStatus::kWhite;
  // Split a large mean leaf down to brick size along the path to (x, y, z).
  while (nodes_[leaf].kind == NodeKind::kMean && nodeEdge(nodes_[leaf]) > brickEdge()) {
    if (spareNodes() < 8) return EditStatus::kNodePoolFull;
    const LloNode parent = nodes_[leaf];
    uint32_t kids[8];
    for (int c = 0; c < 8; ++c) {
      kids[c] = allocNode();
      LloNode& k = nodes_[kids[c]];
      k.key = parent.key.child(c);
      k.kind = NodeKind::kMean;
      copyNodeStats(k, parent);
    }
    LloNode& p = nodes_[leaf];
    p.kind = NodeKind::kInterior;
    std::copy(kids, kids + 8, p.children);
    for (uint32_t k : kids) mapCells(k);
    if (on_split) on_split(ctx, leaf);
    const int half = nodeEdge(p) / 2;
    const glm::ivec3 o = nodeOrigin(p);
    const int c = int(x >= o.x + half) | (int(y >= o.y + half) << 1) | (int(z >= o.z + half) << 2);
    leaf = kids[c];
  }
  LloNode& n = nodes_[leaf];
  if (n.kind == NodeKind::kMean) {
    const uint32_t b = allocBrick();
    if (b == kNoBrick) return EditStatus::kBrickPoolFull;
    std::memset(brickSamples(b), n.mean, brickVoxels());
    std::memset(brickLabels(b), n.label, brickVoxels());
    n.kind = NodeKind::kBrick;
    n.brick = b;
  }
  *leaf_out = leaf;
  return EditStatus::kOk;
}

void Llo::refreshBrickStats(uint32_t leaf) noexcept {
  LloNode& n = nodes_[leaf];
  const uint8_t* v = brickSamples(n.brick);
  const uint8_t* l = brickLabels(n.brick);
  uint8_t mn = 255, mx = 0;
  uint32_t mask = 0;
  uint64_t sum = 0;
  for (size_t i = 0; i < brickVoxels(); ++i) {
    mn = std::min(mn, v[i]);
    mx = std::max(mx, v[i]);
    sum += v[i];
    mask |= labelBit(l[i]);
  }
  n.min = mn;
  n.max = mx;
  n.mean = uint8_t((sum + brickVoxels() / 2) / brickVoxels());
  n.label_mask = mask;
  // Widen ancestors' bounds; O(depth).
  CodeKey k = n.key;
  while (k.level() > 0) {
    k = k.parent();
    const uint32_t a = find(k);
    if (a == kNoNode) break;
    nodes_[a].min = std::min(nodes_[a].min, mn);
    nodes_[a].max = std::max(nodes_[a].max, mx);
    nodes_[a].label_mask |= mask;
  }
}

size_t Llo::storedBytes() const noexcept {
  // On-disk node record size plus brick samples and labels.
  constexpr size_t kNodeRecord = 24;
  return nodeCount() * kNodeRecord + brickCount() * brickVoxels() * (meta_.has_labels ? 2 : 1);
}

}  // namespace microsim
