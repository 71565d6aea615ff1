#include "scene/instruments/wear.h"

#include <algorithm>
#include <cmath>

#include "scene/voxel_edit.h"

namespace microsim {

MaterialField::MaterialField(const Llo& llo, size_t worn_bricks)
    : voxels_(llo.brickVoxels()),
      capacity_(worn_bricks),
      index_(llo.brickCapacity(), kNoBrick),
      state_(worn_bricks * llo.brickVoxels(), 0u) {}

void MaterialField::clear() noexcept {
  std::fill(index_.begin(), index_.end(), kNoBrick);
  std::fill(state_.begin(), state_.begin() + std::ptrdiff_t(used_ * voxels_), 0u);
  used_ = 0;
}

uint32_t* MaterialField::brick(uint32_t b) noexcept {
  if (b >= index_.size()) return nullptr;
  if (index_[b] == kNoBrick) {
    if (used_ == capacity_) return nullptr;
    index_[b] = uint32_t(used_++);
  }
  return state_.data() + size_t(index_[b]) * voxels_;
}

namespace {

// The fraction of a voxel of tissue `t` that one unit of the record's amount takes.
double lossPerAmount(const CutRecord& cut, const TissueProps& t) noexcept {
  if (cut.law == CutRecord::kAbrasive) return t.hardness_n_per_mm2 > 0.0 ? 1.0 / t.hardness_n_per_mm2 : 0.0;
  if (cut.law == CutRecord::kAspirate) return t.aspiration_per_s;
  return 0.0;
}

}  // namespace

EditStatus wearSphere(Llo& llo, MaterialField& field, const TissueTable& tissues, const CutRecord& cut,
                      RemovalCounts& counts, CutChanges* changes) noexcept {
  const glm::dvec3 sp = llo.meta().spacing_mm;
  const glm::dvec3 c(cut.centre_mm[0], cut.centre_mm[1], cut.centre_mm[2]);
  const double r = cut.radius_mm;
  if (!(r > 0.0) || !std::isfinite(r) || !std::isfinite(c.x + c.y + c.z) || !(cut.amount > 0.0f)) return EditStatus::kOk;
  const glm::ivec3 lim(llo.treeEdge() - 1);
  const glm::ivec3 lo = glm::clamp(glm::ivec3(glm::floor((c - r) / sp)), glm::ivec3(0), lim);
  const glm::ivec3 hi = glm::clamp(glm::ivec3(glm::floor((c + r) / sp)), glm::ivec3(0), lim);
  const double r2 = r * r;
  const auto inside = [&](int x, int y, int z, uint8_t& label) {
    const glm::dvec3 p = (glm::dvec3(x, y, z) + 0.5) * sp - c;
    if (glm::dot(p, p) > r2) return false;
    label = llo.labelAt(x, y, z);
    if (llo.sampleAt(x, y, z) == 0 && label == 0) return false;
    return lossPerAmount(cut, tissues[label]) > 0.0;
  };
  // The drill's force is shared by the voxels it touches: count them first.
  uint64_t n = 0;
  if (cut.law == CutRecord::kAbrasive) {
    for (int z = lo.z; z <= hi.z; ++z)
      for (int y = lo.y; y <= hi.y; ++y)
        for (int x = lo.x; x <= hi.x; ++x) {
          uint8_t l;
          n += inside(x, y, z, l) ? 1 : 0;
        }
    if (n == 0) return EditStatus::kOk;
  }
  const double amount = cut.law == CutRecord::kAbrasive ? double(cut.amount) / double(n) : double(cut.amount);
  const size_t tool = std::min<size_t>(cut.tool, kMaxTrayTools - 1);
  VoxelEditor edit(llo, changes);
  for (int z = lo.z; z <= hi.z; ++z)
    for (int y = lo.y; y <= hi.y; ++y)
      for (int x = lo.x; x <= hi.x; ++x) {
        uint8_t label = 0;
        if (!inside(x, y, z, label)) continue;
        VoxelEditor::Voxel v;
        const EditStatus st = edit.open(x, y, z, v);
        if (st == EditStatus::kWhite) continue;
        if (st != EditStatus::kOk) return st;
        uint32_t* worn = field.brick(v.brick);
        if (!worn) return EditStatus::kBrickPoolFull;
        uint32_t& w = worn[v.index];
        if (w == 0) w = (uint32_t(*v.sample) << 24) | MaterialField::kFull;  // first wear: full material
        const uint32_t left = w & MaterialField::kFull;
        const double loss = amount * lossPerAmount(cut, tissues[label]) * double(MaterialField::kFull);
        const uint32_t take = loss >= double(left) ? left : uint32_t(loss);
        const uint32_t now = left - take;
        w = (w & ~MaterialField::kFull) | now;
        const double taken = double(take) / double(MaterialField::kFull);
        counts.material[label] += taken;
        counts.by_tool[tool] += taken;
        counts.voxels_touched++;
        if (now == 0) {
          *v.sample = 0;
          counts.removed[label]++;
          *v.label = 0;
        } else {
          const uint32_t s0 = w >> 24;
          *v.sample = uint8_t((uint64_t(s0) * now + MaterialField::kFull / 2) / MaterialField::kFull);
          if (*v.sample == 0 && s0 > 0) *v.sample = 1;  // material left is still tissue
        }
      }
  return EditStatus::kOk;
}

EditStatus applyCut(Llo& llo, MaterialField* field, const TissueTable& tissues, const CutRecord& cut,
                    RemovalCounts& counts, CutChanges* changes) noexcept {
  if (cut.law == CutRecord::kRemoveAll) return carveSphere(llo, tissues, cut, counts, changes);
  if (!field) return EditStatus::kOk;
  return wearSphere(llo, *field, tissues, cut, counts, changes);
}

}  // namespace microsim
