#include "render/octant_renderer.h"

#include <glm/gtc/type_ptr.hpp>
#include <algorithm>
#include <cstdlib>
#include <string>

#include "render/level_of_detail.h"
#include "render/shader_programs.h"
#include "render/shaders/bindings.h"

namespace microsim {
namespace {

// Batches start small and grow by a quarter: the front-most octants saturate many
// pixels, and a fresh mask then spares the batches behind them (measured on llvmpipe:
// 16 and x1.25 beat 256 and x2 by 1.5-2.5x on a microscope close-up).
constexpr size_t kFirstBatch = 16;

// VAO with the unit cube at binding 0 and per-instance box/data at binding 1.
void setupProxyVao(gl::VertexArray& vao, gl::Buffer& cube, gl::Buffer& inst) {
  const std::vector<glm::vec3>& c = unitCube();
  cube = gl::createBuffer();
  glNamedBufferStorage(cube.get(), GLsizeiptr(c.size() * sizeof(glm::vec3)), c.data(), 0);
  inst = gl::createBuffer();
  GLuint v;
  glCreateVertexArrays(1, &v);
  vao = gl::VertexArray(v);
  glVertexArrayVertexBuffer(v, 0, cube.get(), 0, sizeof(glm::vec3));
  glEnableVertexArrayAttrib(v, 0);
  glVertexArrayAttribFormat(v, 0, 3, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribBinding(v, 0, 0);
  glEnableVertexArrayAttrib(v, 1);
  glVertexArrayAttribFormat(v, 1, 4, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribBinding(v, 1, 1);
  glEnableVertexArrayAttrib(v, 2);
  glVertexArrayAttribIFormat(v, 2, 4, GL_UNSIGNED_INT, 16);
  glVertexArrayAttribBinding(v, 2, 1);
  glVertexArrayBindingDivisor(v, 1, 1);
}

}  // namespace

const char* proxiesName(Proxies p) noexcept {
  switch (p) {
    case Proxies::kLeaves: return "leaves";
    case Proxies::kRegions: return "regions";
    case Proxies::kDense: return "dense";
    case Proxies::kAuto: break;
  }
  return "auto";
}

Proxies autoProxies(const Llo& llo, size_t budget) noexcept {
  return DenseVolume::bytesFor(llo) + size_t(TransferFunction::kIntensities) * TransferFunction::kLabels * 16 <= budget
             ? Proxies::kDense
             : Proxies::kRegions;
}

namespace {
Proxies resolved(const Llo& llo, Proxies p, size_t budget) { return p == Proxies::kAuto ? autoProxies(llo, budget) : p; }
constexpr uint32_t kNotEntered = 0xffffffffu;  // a cell's usage word before a draw (see kProxyPrelude)
std::string megabytes(size_t bytes) { return std::to_string((bytes + (size_t(1) << 20) - 1) >> 20) + " MB"; }
int edgeFor(const Llo& llo, Proxies p, int edge) {
  if (edge == 0) edge = p == Proxies::kDense ? OctantRenderer::kDefaultBlockEdge : OctantRenderer::kDefaultRegionEdge;
  return std::clamp(edge, llo.brickEdge(), llo.treeEdge());
}
}  // namespace

OctantRenderer::OctantRenderer(const Llo& llo, Proxies proxies, int region_edge, AtlasBorders borders,
                               size_t texture_budget)
    : proxies_(resolved(llo, proxies, texture_budget)),
      region_edge_(edgeFor(llo, proxies_, region_edge)),
      labels_(llo.meta().has_labels),
      lut_(llo.meta().has_labels),
      budget_(texture_budget) {
  if ((region_edge_ & (region_edge_ - 1)) != 0) throw GlError("region edge must be a power of two");
  if (proxies_ == Proxies::kDense && autoProxies(llo, budget_) != Proxies::kDense)
    throw GlError("the dense scan needs " + megabytes(DenseVolume::bytesFor(llo)) + " of texture, over the texture budget of " +
                  megabytes(budget_) + " (use the atlas: --proxies regions or auto)");
  if (proxies_ == Proxies::kDense) {
    classification_ = Classification::kPre;
    dense_ = std::make_unique<DenseVolume>(llo);
    bounds_ = std::make_unique<RayBounds>(llo, region_edge_);
    dense_brick_voxels_ = llo.brickVoxels();
    dense_brick_bytes_ = dense_brick_voxels_ * (llo.meta().has_labels ? 2 : 1);
    uploaded_ += dense_->bytes();
  } else {
    order_.rebuild(llo);  // the dense renderer draws no leaves, so it keeps no order
    // Page the atlas where its bricks (and an eighth more for cutting) would not fit.
    const size_t slot = BrickAtlas::slotBytes(llo, borders);
    const size_t cells = size_t(llo.cellsPerAxis());
    const size_t fixed = atlasBudgetFor(llo, borders, 0);
    const size_t whole = (llo.brickCount() + llo.brickCount() / 8 + 1) * slot;
    size_t capacity = 0;
    if (fixed + whole > budget_) {
      capacity = budget_ > fixed ? (budget_ - fixed) / slot : 0;
      if (capacity < kMinPagedSlots)
        throw GlError("a texture budget of " + megabytes(budget_) + " holds " + std::to_string(capacity) +
                      " bricks beside the cell table; the brick atlas needs at least " + std::to_string(kMinPagedSlots) +
                      " (" + megabytes(fixed + kMinPagedSlots * slot) + ")");
    }
    atlas_ = std::make_unique<BrickAtlas>(llo, borders, capacity);
    if (atlas_->paged()) {
      // One word per cell: the nearest distance at which a draw's rays entered it (the
      // shader's feedback; kNotEntered where none did).
      usage_shadow_.assign(cells * cells * cells, 0);
      usage_ = gl::createBuffer();
      glNamedBufferStorage(usage_.get(), GLsizeiptr(usage_shadow_.size() * sizeof(uint32_t)), nullptr,
                           GL_DYNAMIC_STORAGE_BIT);
    }
    cells_ = std::make_unique<CellTable>(llo);
  }
  prog_ = compile(false);
  setupProxyVao(vao_, cube_, instance_buf_);
  if (proxies_ == Proxies::kDense) {
    // One cube enclosing the scan; the shader clips each ray to the scan's box.
    const glm::ivec3 d = llo.meta().dims;
    const Instance box{{0, 0, 0, float(std::max({d.x, d.y, d.z}))}, {0, 0, 0, 0}};
    glNamedBufferStorage(instance_buf_.get(), sizeof(box), &box, 0);
  } else {
    uploaded_ += atlas_->uploadAll(llo);
  }
  glVertexArrayVertexBuffer(vao_.get(), 1, instance_buf_.get(), 0, sizeof(Instance));
  setTransferFunction(llo, tf_);
  gl::check("OctantRenderer");
}

gl::Program OctantRenderer::compile(bool lit) const {
  if (proxies_ == Proxies::kDense)
    return gl::Program(gl::program(shaders::denseRecipe(lit, classification_ == Classification::kPre, dense_->hasLabels(), levelOfDetail())));
  return gl::Program(gl::program(shaders::proxyRecipe(proxies_ != Proxies::kLeaves, atlas_->border(), lit, atlas_->paged(), labels_)));
}

void OctantRenderer::setClassification(Classification c) {
  if (c == classification_) return;
  if (!dense_) throw GlError("pre-integrated classification needs the dense renderer (--proxies dense)");
  classification_ = c;
  prog_ = compile(false);
  if (prog_lit_.get()) prog_lit_ = compile(true);
}

void OctantRenderer::setLevelOfDetail(bool on) {
  if (on == lod_) return;
  lod_ = on;
  if (!dense_) return;
  prog_ = compile(false);
  if (prog_lit_.get()) prog_lit_ = compile(true);
}

void OctantRenderer::setLighting(const Lighting& light) {
  if (light.on && !prog_lit_.get()) prog_lit_ = compile(true);
  light_ = light;
}

void OctantRenderer::prepareLighting(const Llo& llo) {
  if (!dense_ || !light_.on || dense_->hasGradients()) return;
  const size_t before = dense_->bytes();
  dense_->enableGradients(llo);
  uploaded_ += dense_->bytes() - before;
}

void OctantRenderer::ensureNodeTables(const Llo& llo) {
  if (visible_.size() < llo.nodeCapacity()) visible_.resize(llo.nodeCapacity(), 0);
}

void OctantRenderer::refreshVisibility(const Llo& llo, uint32_t i) {
  const LloNode& n = llo.node(i);
  if (n.kind == NodeKind::kMean) visible_[i] = tf_.entry(n.mean, n.label).a > 0.0f;
  else if (n.kind == NodeKind::kBrick) visible_[i] = tf_.maxAlpha(n.min, n.max, n.label_mask) > 0.0f;
  else visible_[i] = 0;
}

void OctantRenderer::setTransferFunction(const Llo& llo, const TransferFunction& tf) {
  tf_ = tf;
  ensureNodeTables(llo);
  for (uint32_t i = 0; i < llo.nodeSlots(); ++i) refreshVisibility(llo, i);
  if (cells_) uploaded_ += cells_->updateAll(llo, *atlas_, visible_);
  bounds_stale_ = true;
}

size_t OctantRenderer::applyChanges(const Llo& llo, std::span<const uint32_t> changed, std::span<const CodeKey> topology,
                                    const BorderHints* hints) {
  ensureNodeTables(llo);
  if (!topology.empty() && !dense_) order_.replaceSubtrees(llo, topology);
  for (uint32_t i : changed) refreshVisibility(llo, i);
  // A split or replaced subtree has leaves no edit touched (the mean children of a
  // split leaf, say), in node slots whose visibility is stale: refresh every leaf
  // under each root.
  const int s = llo.meta().brick_log2;
  for (CodeKey k : topology) {
    const glm::ivec3 lo = llo.keyOrigin(k) >> s, hi = (llo.keyOrigin(k) + llo.keyEdge(k)) >> s;
    for (int z = lo.z; z < hi.z; ++z)
      for (int y = lo.y; y < hi.y; ++y)
        for (int x = lo.x; x < hi.x; ++x)
          if (const uint32_t leaf = llo.leafAtCell(x, y, z); leaf != kNoNode) refreshVisibility(llo, leaf);
  }
  if (dense_) {
    // The voxels of what changed, and the blocks' visibility with them.
    const size_t bytes = dense_->upload(llo, changed, topology);
    bounds_stale_ = true;
    uploaded_ += bytes;
    return bytes;
  }
  size_t bytes = hints ? atlas_->uploadChanged(llo, changed, hints->roots, hints->leaves)
                       : atlas_->uploadChanged(llo, changed, topology);
  if (atlas_->paged()) {
    // What an edit changed is where the tool is, in view: the bricks not resident (new
    // ones from a split, say) go up now rather than show as their means for a frame,
    // evicting none that the last frame used.
    page_changed_.clear();
    bytes += atlas_->makeResident(llo, changed, frame_, kMaxUploadsPerDraw, page_changed_).bytes;
    if (!page_changed_.empty()) bytes += cells_->update(llo, *atlas_, visible_, page_changed_, {});
  }
  // The cell table follows: a leaf's kind, slot, mean or visibility may have changed.
  bytes += cells_->update(llo, *atlas_, visible_, changed, topology);
  uploaded_ += bytes;
  return bytes;
}

void OctantRenderer::draw(const Llo& llo, const Camera& cam, const std::vector<Instrument>& instruments, double step,
                          FrameTarget& target) {
  instruments_.draw(cam, instruments, target);
  if (dense_) {
    prepareLighting(llo);
    drawDense(llo, cam, step, Frusta(cam, target), target);
    return;
  }
  if (!explicit_frames_) ++frame_;
  collectInstances(llo, cam, Frusta(cam, target));
  drawn_ = instances_.size();
  target.beginVolume();
  missing_ = 0;
  if (paged()) {
    glClearNamedBufferData(usage_.get(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &kNotEntered);
  }
  if (!instances_.empty()) drawInstances(llo, cam, step, target);
  if (paged()) page(llo);
}

size_t OctantRenderer::atlasBudgetFor(const Llo& llo, AtlasBorders borders, size_t slots) noexcept {
  const size_t cells = size_t(llo.cellsPerAxis());
  return cells * cells * cells * sizeof(uint32_t) + LutTexture::bytesFor(llo.meta().has_labels) +
         slots * BrickAtlas::slotBytes(llo, borders);
}

int OctantRenderer::drawSettled(const Llo& llo, const Camera& cam, const std::vector<Instrument>& instruments,
                                double step, FrameTarget& target, int max_draws) {
  int draws = 0;
  size_t before = 0;
  do {
    before = bricksPagedIn();
    draw(llo, cam, instruments, step, target);
    ++draws;
  } while (draws < max_draws && missing_ > 0 && bricksPagedIn() > before);
  return draws;
}

OctantRenderer::Frusta::Frusta(const Camera& cam, const FrameTarget& target) {
  // Gribb-Hartmann planes in world mm, from the view-projection matrix and each
  // rectangle's NDC bounds.
  const glm::dmat4 vp = cam.proj() * cam.view();
  const std::span<const ScreenRect> regions = target.regions();
  const ScreenRect whole{0, 0, target.width(), target.height()};
  count = regions.empty() ? 1 : regions.size();
  for (size_t f = 0; f < count; ++f) {
    const ScreenRect& r = regions.empty() ? whole : regions[f];
    const double lo_ndc[3] = {2.0 * r.x0 / target.width() - 1.0, 2.0 * r.y0 / target.height() - 1.0, -1.0};
    const double hi_ndc[3] = {2.0 * r.x1 / target.width() - 1.0, 2.0 * r.y1 / target.height() - 1.0, 1.0};
    for (int k = 0; k < 3; ++k) {
      const glm::dvec4 row(vp[0][k], vp[1][k], vp[2][k], vp[3][k]);
      const glm::dvec4 w(vp[0][3], vp[1][3], vp[2][3], vp[3][3]);
      planes[f][2 * k] = row - lo_ndc[k] * w;      // x_clip >= lo * w_clip
      planes[f][2 * k + 1] = hi_ndc[k] * w - row;  // x_clip <= hi * w_clip
    }
  }
}

bool OctantRenderer::Frusta::meets(const glm::dvec3& lo, const glm::dvec3& hi) const noexcept {
  for (size_t f = 0; f < count; ++f) {
    bool inside = true;
    for (const glm::dvec4& pl : planes[f]) {
      // The box corner farthest along the plane's normal.
      const glm::dvec3 p(pl.x >= 0 ? hi.x : lo.x, pl.y >= 0 ? hi.y : lo.y, pl.z >= 0 ? hi.z : lo.z);
      if (pl.x * p.x + pl.y * p.y + pl.z * p.z + pl.w < 0) {
        inside = false;
        break;
      }
    }
    if (inside) return true;
  }
  return false;
}

void OctantRenderer::collectInstances(const Llo& llo, const Camera& cam, const Frusta& frusta) {
  instances_.clear();
  const glm::dvec3 sp = llo.meta().spacing_mm;
  culled_ = 0;
  // Region mode: a leaf smaller than the region edge stands in for its region. A
  // subtree's leaves are contiguous in any display order, so a region's leaves come
  // one after another and the region is emitted once, at its first visible leaf.
  glm::ivec4 last_region(-1);
  auto add = [&](uint32_t i) {
    if (!visible_[i]) return;
    const LloNode& n = llo.node(i);
    glm::ivec3 o = llo.nodeOrigin(n);
    int edge = llo.nodeEdge(n);
    if (proxies_ == Proxies::kRegions) {
      if (edge < region_edge_) {
        o &= ~(region_edge_ - 1);
        edge = region_edge_;
      }
      if (glm::ivec4(o, edge) == last_region) return;
      last_region = glm::ivec4(o, edge);
    }
    if (!frusta.meets(glm::dvec3(o) * sp, glm::dvec3(o + edge) * sp)) {
      ++culled_;
      return;
    }
    uint32_t kind = uint32_t(n.kind), slot = 0;
    if (n.kind == NodeKind::kBrick) {
      if (const uint32_t s = atlas_->slotOf(n.brick); s != BrickAtlas::kNoSlot) {
        const glm::ivec3 c = atlas_->slotCell(s);
        slot = uint32_t(c.x) | uint32_t(c.y) << 10 | uint32_t(c.z) << 20;
      } else {
        kind = uint32_t(NodeKind::kMean);  // not resident (paged): its mean stands in
      }
    }
    instances_.push_back({{float(o.x), float(o.y), float(o.z), float(edge)}, {kind, slot, n.mean, n.label}});
  };
  // The display order is back to front; drawing it reversed (front to back, "under"
  // blending) lets saturated pixels be masked between batches.
  if (cam.projection == Projection::kParallel) {
    const std::vector<DisplayOrder::Entry>& order = order_.parallel(DisplayOrder::viewClass(cam.forward()));
    for (auto it = order.rbegin(); it != order.rend(); ++it) add(it->node);
  } else {
    scratch_order_.clear();
    DisplayOrder::perspective(llo, cam.eye / llo.meta().spacing_mm, scratch_order_);
    for (auto it = scratch_order_.rbegin(); it != scratch_order_.rend(); ++it) add(*it);
  }
}

void OctantRenderer::page(const Llo& llo) {
  // What this draw's rays entered: the brick leaves among those cells are made
  // resident (the ones not yet resident were drawn as their means).
  const size_t n = usage_shadow_.size();
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);  // the shader's writes, before the read and the next clear
  glGetNamedBufferSubData(usage_.get(), 0, GLsizeiptr(n * sizeof(uint32_t)), usage_shadow_.data());
  // The nearest first: over budget, what the rays meet first is what shows.
  near_.clear();
  const int axis = llo.cellsPerAxis();
  for (size_t i = 0; i < n; ++i) {
    if (usage_shadow_[i] == kNotEntered) continue;
    const int x = int(i % size_t(axis)), y = int(i / size_t(axis) % size_t(axis)), z = int(i / (size_t(axis) * size_t(axis)));
    const uint32_t leaf = llo.leafAtCell(x, y, z);
    if (leaf != kNoNode && llo.node(leaf).kind == NodeKind::kBrick) near_.push_back({usage_shadow_[i], leaf});
  }
  std::sort(near_.begin(), near_.end());
  needed_.clear();
  for (const auto& [t, leaf] : near_) needed_.push_back(leaf);
  page_changed_.clear();
  const BrickAtlas::Residency r =
      atlas_->makeResident(llo, needed_, frame_, kMaxUploadsPerDraw, page_changed_, eviction_age_);
  uploaded_ += r.bytes;
  if (!page_changed_.empty()) uploaded_ += cells_->update(llo, *atlas_, visible_, page_changed_, {});
  missing_ = r.uploaded + r.missing;
}

void OctantRenderer::drawInstances(const Llo& llo, const Camera& cam, double step, FrameTarget& target) {
  const GLsizeiptr bytes = GLsizeiptr(instances_.size() * sizeof(Instance));
  if (instances_.size() > instance_capacity_) {
    instance_capacity_ = instances_.size() * 3 / 2;
    glNamedBufferData(instance_buf_.get(), GLsizeiptr(instance_capacity_ * sizeof(Instance)), nullptr, GL_STREAM_DRAW);
  }
  glNamedBufferSubData(instance_buf_.get(), 0, bytes, instances_.data());
  const gl::Program& prog = light_.on ? prog_lit_ : prog_;
  const GLuint p = prog.get();
  glUseProgram(p);
  setVolumeUniforms(view_, cam, tf_, step, llo.meta().spacing_mm, lut_, target, light_);
  glBindTextureUnit(MS_UNIT_SAMPLES, atlas_->samples());
  glBindTextureUnit(MS_UNIT_LABELS, atlas_->labels());
  glUniform1i(prog.uniform("u_slot_edge"), atlas_->slotEdge());
  glUniform3fv(prog.uniform("u_atlas_size"), 1, glm::value_ptr(glm::vec3(atlas_->sizeTexels())));
  // Region proxies walk the cell table; a borderless atlas reads neighbours through it.
  glBindTextureUnit(MS_UNIT_CELLS, cells_->texture());
  glUniform1i(prog.uniform("u_cells_axis"), cells_->cellsPerAxis());
  glUniform1i(prog.uniform("u_brick_edge"), llo.brickEdge());
  if (paged()) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, usage_.get());
  glBindVertexArray(vao_.get());
  // Batches of octants with the saturation mask refreshed between them.
  size_t first = 0, batch = kFirstBatch;
  while (first < instances_.size()) {
    const size_t count = std::min(batch, instances_.size() - first);
    glDrawArraysInstancedBaseInstance(GL_TRIANGLES, 0, GLsizei(unitCube().size()), GLsizei(count), GLuint(first));
    first += count;
    batch += batch / 4;
    if (first < instances_.size()) {
      target.maskSaturated();
      glUseProgram(p);
      glBindVertexArray(vao_.get());
    }
  }
  gl::check("OctantRenderer::draw");
}

void OctantRenderer::drawDense(const Llo& llo, const Camera& cam, double step, const Frusta& frusta,
                               FrameTarget& target) {
  if (bounds_stale_) {
    bounds_->rebuild(llo, visible_, fluid_ ? fluid_->occupiedBlocks() : std::span<const glm::ivec3>());
    bounds_stale_ = false;
  }
  const glm::dvec3 sp = llo.meta().spacing_mm;
  const double be = double(bounds_->blockEdge());
  // The faces of blocks the view meets; and whether a visible block in view crosses the
  // near plane, where its entry face would be clipped away: those rays start at the
  // near plane (their exit still bounds them).
  faces_in_view_.clear();
  culled_ = 0;
  for (const RayBounds::Face& f : bounds_->faces()) {
    const glm::dvec3 lo = (glm::dvec3(f.block_lo) - 1.0) * sp, hi = (glm::dvec3(f.block_lo) + be + 1.0) * sp;
    if (frusta.meets(lo, hi))
      faces_in_view_.push_back(f);
    else
      ++culled_;
  }
  drawn_ = faces_in_view_.size();
  const glm::dvec3 fwd = cam.forward();
  const double near = cam.nearPlane(), margin = glm::length(sp);
  bool from_near = false;
  for (const glm::ivec3& b : bounds_->visibleBlocks()) {
    const glm::dvec3 lo = (glm::dvec3(b) - 1.0) * sp, hi = (glm::dvec3(b) + be + 1.0) * sp;
    double dmin = 1e300;
    for (int c = 0; c < 8; ++c) {
      const glm::dvec3 p((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
      dmin = std::min(dmin, glm::dot(p - cam.eye, fwd));
    }
    if (dmin <= near + margin && frusta.meets(lo, hi)) {
      from_near = true;
      break;
    }
  }
  bounds_->draw(cam, sp, faces_in_view_, target);
  target.beginVolume();
  max_level_ = 0;
  if (faces_in_view_.empty()) return;
  const gl::Program& prog = light_.on ? prog_lit_ : prog_;
  const GLuint p = prog.get();
  glUseProgram(p);
  setVolumeUniforms(view_, cam, tf_, step, sp, lut_, target, light_);
  glBindTextureUnit(MS_UNIT_SAMPLES, dense_->samples());
  glBindTextureUnit(MS_UNIT_LABELS, dense_->labels());
  glBindTextureUnit(MS_UNIT_BOUNDS, target.rayBoundsTexture());
  glUniform3fv(prog.uniform("u_dims"), 1, glm::value_ptr(glm::vec3(dense_->dims())));
  glUniform3fv(prog.uniform("u_texels"), 1, glm::value_ptr(glm::vec3(dense_->texels())));
  glUniform1i(prog.uniform("u_from_near"), from_near ? 1 : 0);
  const bool fluid = fluid_ && fluid_->made() && !fluid_->occupiedBlocks().empty();
  glUniform1i(prog.uniform("u_has_fluid"), fluid ? 1 : 0);
  if (fluid) glBindTextureUnit(MS_UNIT_FLUID, fluid_->texture());  // its own unit even when unused: no two sampler types share one
  if (light_.on) {
    glBindTextureUnit(MS_UNIT_GRADIENTS, dense_->gradients());
  }
  // Level of detail: the coarsest level a ray of this view can sample bounds the
  // pre-integration tables built. The footprint is weighed against the voxel's widest
  // side: a level halves every axis, so an anisotropic scan's coarse axis decides.
  const double voxel = std::max(sp.x, std::max(sp.y, sp.z));
  max_level_ = levelOfDetail() ? coarsestLevelInView(cam, glm::dvec3(0.0), glm::dvec3(dense_->dims()) * sp, voxel,
                                                     dense_->detailLevel(), dense_->levels() - 1)
                               : 0;
  if (levelOfDetail()) {
    glUniform1f(prog.uniform("u_voxel_mm"), float(voxel));
    glUniform1f(prog.uniform("u_min_lod"), float(dense_->detailLevel()));
    glUniform1f(prog.uniform("u_max_lod"), float(max_level_));
  }
  if (classification_ == Classification::kPre) {
    preint_.upload(tf_, step, llo.meta().has_labels, max_level_ + 1);
    preint_.bind();
    if (levelOfDetail()) glUniform1f(prog.uniform("u_level_rows"), float(preint_.rows()));
  }
  glBindVertexArray(vao_.get());
  glDrawArraysInstanced(GL_TRIANGLES, 0, GLsizei(unitCube().size()), 1);
  gl::check("OctantRenderer::drawDense");
}

bool OctantRenderer::setField(const std::vector<FieldVoxel>& picture, size_t* bytes) {
  if (!dense_) return false;
  if (!fluid_) fluid_ = std::make_unique<FluidVolume>(dense_->dims(), dense_->texels(), bounds_->blockEdge());
  const size_t sent = fluid_->update(picture);
  if (bytes) *bytes = sent;
  if (fluid_->occupiedChanged()) bounds_stale_ = true;
  return true;
}

NaiveRenderer::NaiveRenderer(const Llo& llo)
    : lut_(llo.meta().has_labels),
      prog_(gl::program(shaders::naiveRecipe(false, false, llo.meta().has_labels))),
      spacing_(llo.meta().spacing_mm),
      dims_(llo.meta().dims),
      has_labels_(llo.meta().has_labels) {
  // The scan's own extent, not the LLO's padded cube: the baseline marches exactly the
  // voxels a plain volume renderer would hold.
  std::vector<uint8_t> s, l;
  llo.decodeCube(s, l);
  const int edge = llo.treeEdge();
  auto upload = [&](gl::Texture& tex, GLenum internal, GLenum format, const std::vector<uint8_t>& data, GLenum filter) {
    tex = gl::createTexture(GL_TEXTURE_3D);
    glTextureStorage3D(tex.get(), 1, internal, dims_.x, dims_.y, dims_.z);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, edge);
    glPixelStorei(GL_UNPACK_IMAGE_HEIGHT, edge);
    glTextureSubImage3D(tex.get(), 0, 0, 0, 0, dims_.x, dims_.y, dims_.z, format, GL_UNSIGNED_BYTE, data.data());
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    glPixelStorei(GL_UNPACK_IMAGE_HEIGHT, 0);
    glTextureParameteri(tex.get(), GL_TEXTURE_MIN_FILTER, filter);
    glTextureParameteri(tex.get(), GL_TEXTURE_MAG_FILTER, filter);
    for (GLenum w : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
      glTextureParameteri(tex.get(), w, GL_CLAMP_TO_EDGE);
  };
  upload(volume_, GL_R8, GL_RED, s, GL_LINEAR);
  const size_t voxels = size_t(dims_.x) * size_t(dims_.y) * size_t(dims_.z);
  if (has_labels_) {
    upload(labels_, GL_R8UI, GL_RED_INTEGER, l, GL_NEAREST);
  } else {
    labels_ = gl::createTexture(GL_TEXTURE_3D);  // every label is 0: a 1-texel stand-in
    glTextureStorage3D(labels_.get(), 1, GL_R8UI, 1, 1, 1);
  }
  bytes_ = voxels * (has_labels_ ? 2 : 1) + lut_.bytes();
  setupProxyVao(vao_, cube_, instance_buf_);
  // A cube proxy enclosing the scan; the shader clips each ray to the scan's box.
  const float box[8] = {0, 0, 0, float(std::max({dims_.x, dims_.y, dims_.z})), 0, 0, 0, 0};
  glNamedBufferStorage(instance_buf_.get(), sizeof(box), box, 0);
  glVertexArrayVertexBuffer(vao_.get(), 1, instance_buf_.get(), 0, sizeof(box));
  gl::check("NaiveRenderer");
}

size_t NaiveRenderer::denseBytes(const Llo& llo) noexcept {
  const glm::ivec3 d = llo.meta().dims;
  return size_t(d.x) * size_t(d.y) * size_t(d.z) * (llo.meta().has_labels ? 2 : 1);
}

void NaiveRenderer::setTransferFunction(const TransferFunction& tf) { tf_ = tf; }

gl::Program NaiveRenderer::compile(bool lit) const {
  const bool pre = classification_ == Classification::kPre;
  return gl::Program(gl::program(shaders::naiveRecipe(lit, pre, has_labels_)));
}

void NaiveRenderer::setClassification(Classification c) {
  if (c == classification_) return;
  classification_ = c;
  prog_ = compile(false);
  if (prog_lit_.get()) prog_lit_ = compile(true);
}

void NaiveRenderer::setLighting(const Lighting& light) {
  if (light.on && !prog_lit_.get()) prog_lit_ = compile(true);
  light_ = light;
}

void NaiveRenderer::draw(const Camera& cam, const std::vector<Instrument>& instruments, double step, FrameTarget& target) {
  instruments_.draw(cam, instruments, target);
  target.beginVolume();
  const gl::Program& prog = light_.on ? prog_lit_ : prog_;
  const GLuint p = prog.get();
  glUseProgram(p);
  setVolumeUniforms(view_, cam, tf_, step, spacing_, lut_, target, light_);
  glBindTextureUnit(MS_UNIT_SAMPLES, volume_.get());
  glBindTextureUnit(MS_UNIT_LABELS, labels_.get());
  glUniform3fv(prog.uniform("u_dims"), 1, glm::value_ptr(glm::vec3(dims_)));
  glUniform1i(prog.uniform("u_early_termination"), early_termination_ ? 1 : 0);
  if (classification_ == Classification::kPre) {
    preint_.upload(tf_, step, has_labels_);
    preint_.bind();
  }
  glBindVertexArray(vao_.get());
  glDrawArraysInstanced(GL_TRIANGLES, 0, GLsizei(unitCube().size()), 1);
  gl::check("NaiveRenderer::draw");
}

}  // namespace microsim
