#include "scene/cutting.h"

#include <algorithm>
#include <cmath>

namespace microsim {
namespace {

struct SplitSink {
  CutChanges* changes;
  const Llo* llo;
};

void onSplit(void* ctx, uint32_t node) {
  auto* s = static_cast<SplitSink*>(ctx);
  if (s->changes) s->changes->split_roots.push_back(s->llo->node(node).key);
}

// Leaves touched by one cut, refreshed once at the end (or when the list fills).
class Touched {
 public:
  Touched(Llo& llo, CutChanges* changes) : llo_(llo), changes_(changes) {}
  void add(uint32_t leaf) noexcept {
    for (int i = 0; i < n_; ++i)
      if (list_[i] == leaf) return;
    if (n_ == kMax) flush();
    list_[n_++] = leaf;
    if (changes_ && std::find(changes_->leaves.begin(), changes_->leaves.end(), leaf) == changes_->leaves.end())
      changes_->leaves.push_back(leaf);
  }
  void flush() noexcept {
    for (int i = 0; i < n_; ++i) llo_.refreshBrickStats(list_[i]);
    n_ = 0;
  }

 private:
  static constexpr int kMax = 64;
  Llo& llo_;
  CutChanges* changes_;
  uint32_t list_[kMax];
  int n_ = 0;
};

}  // namespace

EditStatus carveSphere(Llo& llo, const TissueTable& tissues, const CutRecord& cut, RemovalCounts& counts,
                       CutChanges* changes) noexcept {
  const glm::dvec3 sp = llo.meta().spacing_mm;
  const glm::dvec3 c(cut.centre_mm[0], cut.centre_mm[1], cut.centre_mm[2]);
  const double r = cut.radius_mm;
  if (!(r > 0.0) || !std::isfinite(r) || !std::isfinite(c.x + c.y + c.z)) return EditStatus::kOk;
  const glm::ivec3 lim(llo.treeEdge() - 1);
  const glm::ivec3 lo = glm::clamp(glm::ivec3(glm::floor((c - r) / sp)), glm::ivec3(0), lim);
  const glm::ivec3 hi = glm::clamp(glm::ivec3(glm::floor((c + r) / sp)), glm::ivec3(0), lim);
  SplitSink sink{changes, &llo};
  Touched touched(llo, changes);
  const int b = llo.brickEdge(), m = b - 1, s = llo.meta().brick_log2;
  EditStatus status = EditStatus::kOk;
  const double r2 = r * r;
  for (int z = lo.z; z <= hi.z && status == EditStatus::kOk; ++z)
    for (int y = lo.y; y <= hi.y && status == EditStatus::kOk; ++y)
      for (int x = lo.x; x <= hi.x; ++x) {
        const glm::dvec3 p = (glm::dvec3(x, y, z) + 0.5) * sp - c;
        if (glm::dot(p, p) > r2) continue;
        // Nothing to cut in white space or in tissue that cannot be cut.
        const uint8_t label = llo.labelAt(x, y, z);
        const uint8_t value = llo.sampleAt(x, y, z);
        if (value == 0 && label == 0) continue;
        const double rate = tissues[label].removal_per_s;
        if (rate <= 0.0 && cut.dt_s > 0.0f) continue;
        const uint32_t before = llo.leafAtCell(x >> s, y >> s, z >> s);
        const bool was_mean = before != kNoNode && llo.node(before).kind == NodeKind::kMean;
        uint32_t leaf = kNoNode;
        const EditStatus st = llo.ensureBrickAt(x, y, z, &leaf, &onSplit, &sink);
        if (st == EditStatus::kWhite) continue;
        if (st != EditStatus::kOk) {
          status = st;
          break;
        }
        if (was_mean && changes) changes->converted.push_back(leaf);
        const LloNode& n = llo.node(leaf);
        const size_t i = ((size_t(z & m) << s) + size_t(y & m)) << s | size_t(x & m);
        uint8_t* v = llo.brickSamples(n.brick) + i;
        uint8_t* l = llo.brickLabels(n.brick) + i;
        const int amount = cut.dt_s > 0.0f ? std::max(1, int(std::lround(rate * double(cut.dt_s)))) : 256;
        const int left = std::max(0, int(*v) - amount);
        *v = uint8_t(left);
        if (left == 0) {
          counts.removed[*l]++;
          *l = 0;
        }
        counts.voxels_touched++;
        touched.add(leaf);
      }
  touched.flush();
  return status;
}

}  // namespace microsim
