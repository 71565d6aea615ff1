#include "scene/llo_file.h"

#include <cmath>
#include <cstring>

#include "scene/byte_io.h"
#include "scene/error.h"
#include "scene/input_limits.h"
#include "scene/mapped_file.h"
#include "scene/section_file.h"

namespace microsim {
namespace {

constexpr std::array<char, 8> kMagic = {'M', 'S', 'I', 'M', 'L', 'L', 'O', '\x1a'};
constexpr uint32_t kTagNodes = fourCc("NODE"), kTagSamples = fourCc("BSMP"),
                   kTagLabels = fourCc("BLAB");
constexpr size_t kNodeRecord = 24;

void writeMeta(ByteWriter& w, const Llo::Meta& m, uint64_t nodes, uint64_t bricks) {
  for (int a = 0; a < 3; ++a) w.put<int32_t>(m.dims[a]);
  w.put<uint8_t>(uint8_t(m.tree_log2));
  w.put<uint8_t>(uint8_t(m.brick_log2));
  w.put<uint8_t>(m.has_labels ? 1 : 0);
  w.put<uint8_t>(0);
  for (int a = 0; a < 3; ++a) w.put<double>(m.spacing_mm[a]);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) w.put<double>(m.voxel_to_world[c][r]);
  w.put<double>(m.window.lo);
  w.put<double>(m.window.hi);
  w.put<double>(m.params.variance);
  w.put<int32_t>(m.params.threshold);
  w.put<int32_t>(m.params.min_edge);
  w.put<uint64_t>(nodes);
  w.put<uint64_t>(bricks);
}

void writeNodes(const Llo& llo, uint32_t i, ByteWriter& w, std::vector<uint32_t>& brick_order) {
  const LloNode& n = llo.node(i);
  uint8_t child_mask = 0;
  if (n.kind == NodeKind::kInterior)
    for (int c = 0; c < 8; ++c)
      if (n.children[c] != kNoNode) child_mask |= uint8_t(1u << c);
  w.put<uint64_t>(n.key.bits());
  w.put<uint8_t>(uint8_t(n.kind));
  w.put<uint8_t>(child_mask);
  w.put<uint8_t>(n.min);
  w.put<uint8_t>(n.max);
  w.put<uint8_t>(n.mean);
  w.put<uint8_t>(n.label);
  w.put<uint16_t>(0);
  w.put<uint32_t>(n.label_mask);
  if (n.kind == NodeKind::kBrick) {
    w.put<uint32_t>(uint32_t(brick_order.size()));
    brick_order.push_back(n.brick);
  } else {
    w.put<uint32_t>(kNoBrick);
  }
  if (n.kind == NodeKind::kInterior)
    for (int c = 0; c < 8; ++c)
      if (n.children[c] != kNoNode) writeNodes(llo, n.children[c], w, brick_order);
}

class NodeParser {
 public:
  NodeParser(ByteReader& r, Llo& llo, uint64_t count, uint64_t bricks, const std::string& source)
      : r_(r), llo_(llo), count_(count), bricks_(bricks), source_(source), used_(bricks, 0) {}

  void parse(uint32_t idx, CodeKey expect) {
    if (seen_ >= count_) fail("more nodes than the header's count " + std::to_string(count_));
    ++seen_;
    const uint64_t key = r_.get<uint64_t>("node key");
    const uint8_t kind = r_.get<uint8_t>("node kind");
    const uint8_t child_mask = r_.get<uint8_t>("node child mask");
    LloNode& n = llo_.node(idx);
    n.key = CodeKey::fromBits(key);
    n.min = r_.get<uint8_t>("node min");
    n.max = r_.get<uint8_t>("node max");
    n.mean = r_.get<uint8_t>("node mean");
    n.label = r_.get<uint8_t>("node label");
    (void)r_.get<uint16_t>("node reserved");
    n.label_mask = r_.get<uint32_t>("node label mask");
    const uint32_t brick = r_.get<uint32_t>("node brick");
    if (!(n.key == expect)) fail("node key does not match its place in the tree");
    if (n.min > n.max) fail("node min exceeds max");
    const int cell_level = llo_.meta().tree_log2 - llo_.meta().brick_log2;
    const int level = n.key.level();
    switch (kind) {
      case uint8_t(NodeKind::kEmpty):
        if (level != 0) fail("empty node below the root");
        n.kind = NodeKind::kEmpty;
        return;
      case uint8_t(NodeKind::kMean):
        if (level > cell_level) fail("mean leaf smaller than a brick");
        n.kind = NodeKind::kMean;
        llo_.mapCells(idx);
        return;
      case uint8_t(NodeKind::kBrick):
        if (level != cell_level) fail("voxel brick not at brick level");
        if (brick >= bricks_ || used_[brick]) fail("brick index " + std::to_string(brick) + " out of range or reused");
        used_[brick] = 1;
        n.kind = NodeKind::kBrick;
        n.brick = brick;
        llo_.mapCells(idx);
        return;
      case uint8_t(NodeKind::kInterior): {
        if (level >= cell_level) fail("interior node at or below brick level");
        if (child_mask == 0) fail("interior node without children");
        n.kind = NodeKind::kInterior;
        for (int c = 0; c < 8; ++c) {
          if (!(child_mask & (1u << c))) continue;
          const uint32_t ci = llo_.allocNode();
          if (ci == kNoNode) fail("more nodes than the header's count");
          llo_.node(idx).children[c] = ci;
          parse(ci, expect.child(c));
        }
        return;
      }
      default: fail("unknown node kind " + std::to_string(kind));
    }
  }
  void finish() {
    if (seen_ != count_) fail("header says " + std::to_string(count_) + " nodes, section holds " + std::to_string(seen_));
    for (uint8_t u : used_)
      if (!u) fail("a brick is not referenced by any node");
  }

 private:
  [[noreturn]] void fail(const std::string& what) { throw InputError(source_, "section 'NODE': " + what); }
  ByteReader& r_;
  Llo& llo_;
  uint64_t count_, bricks_, seen_ = 0;
  const std::string& source_;
  std::vector<uint8_t> used_;
};

}  // namespace

Llo::Meta parseLloMeta(std::span<const uint8_t> bytes, const std::string& source, uint64_t* nodes, uint64_t* bricks) {
  ByteReader r(bytes, source);
  Llo::Meta m;
  for (int a = 0; a < 3; ++a) m.dims[a] = r.get<int32_t>("dims");
  m.tree_log2 = r.get<uint8_t>("tree_log2");
  m.brick_log2 = r.get<uint8_t>("brick_log2");
  const uint8_t has_labels = r.get<uint8_t>("has_labels");
  if (has_labels > 1) throw InputError(source, "field 'has_labels' must be 0 or 1");
  m.has_labels = has_labels == 1;
  (void)r.get<uint8_t>("reserved");
  for (int a = 0; a < 3; ++a) m.spacing_mm[a] = r.get<double>("spacing_mm");
  for (int rr = 0; rr < 4; ++rr)
    for (int c = 0; c < 4; ++c) m.voxel_to_world[c][rr] = r.get<double>("voxel_to_world");
  m.window.lo = r.get<double>("window lo");
  m.window.hi = r.get<double>("window hi");
  m.params.variance = r.get<double>("variance");
  m.params.threshold = r.get<int32_t>("threshold");
  m.params.min_edge = r.get<int32_t>("min_edge");
  const uint64_t n = r.get<uint64_t>("node count");
  const uint64_t b = r.get<uint64_t>("brick count");
  if (m.tree_log2 > 12 || m.brick_log2 > 6 || m.brick_log2 > m.tree_log2)
    throw InputError(source, "field 'tree_log2'/'brick_log2' out of range (" + std::to_string(m.tree_log2) + ", " +
                                 std::to_string(m.brick_log2) + ")");
  if (m.tree_log2 - m.brick_log2 > 8) throw InputError(source, "field 'tree_log2': more than 256 bricks per side");
  if (m.params.min_edge != (1 << m.brick_log2)) throw InputError(source, "field 'min_edge' disagrees with brick_log2");
  for (int a = 0; a < 3; ++a) {
    if (m.dims[a] < 1 || m.dims[a] > (1 << m.tree_log2))
      throw InputError(source, "field 'dims' out of range for the padded cube");
    if (!(m.spacing_mm[a] > 0.0) || !std::isfinite(m.spacing_mm[a]))
      throw InputError(source, "field 'spacing_mm' must be positive");
  }
  const uint64_t cells = uint64_t(1) << (3 * (m.tree_log2 - m.brick_log2));
  if (b > cells) throw InputError(source, "field 'brick count' exceeds the cells of the cube");
  // A tree over `cells` leaves holds fewer than 8/7 * cells nodes.
  if (n < 1 || n > cells + cells / 7 + 1) throw InputError(source, "field 'node count' out of range");
  if (nodes) *nodes = n;
  if (bricks) *bricks = b;
  return m;
}

LloSections serializeLlo(const Llo& llo) {
  LloSections s;
  ByteWriter nodes;
  std::vector<uint32_t> order;
  order.reserve(llo.brickCount());
  writeNodes(llo, 0, nodes, order);
  ByteWriter meta;
  writeMeta(meta, llo.meta(), nodes.size() / kNodeRecord, order.size());
  s.meta = std::move(meta.data());
  s.nodes = std::move(nodes.data());
  const size_t bv = llo.brickVoxels();
  s.samples.resize(order.size() * bv);
  if (llo.meta().has_labels) s.labels.resize(order.size() * bv);
  for (size_t i = 0; i < order.size(); ++i) {
    std::memcpy(s.samples.data() + i * bv, llo.brickSamples(order[i]), bv);
    if (llo.meta().has_labels) std::memcpy(s.labels.data() + i * bv, llo.brickLabels(order[i]), bv);
  }
  return s;
}

Llo parseLlo(std::span<const uint8_t> meta_bytes, std::span<const uint8_t> nodes, std::span<const uint8_t> samples,
             std::span<const uint8_t> labels, const std::string& source, size_t spare_nodes, size_t spare_bricks) {
  uint64_t node_count = 0, brick_count = 0;
  const Llo::Meta meta = parseLloMeta(meta_bytes, source, &node_count, &brick_count);
  if (nodes.size() != node_count * kNodeRecord)
    throw InputError(source, "section 'NODE' holds " + std::to_string(nodes.size()) + " bytes, expected " +
                                 std::to_string(node_count * kNodeRecord));
  const size_t bv = size_t(1) << (3 * meta.brick_log2);
  if (samples.size() != brick_count * bv || labels.size() != (meta.has_labels ? brick_count * bv : 0))
    throw InputError(source, "sections 'BSMP'/'BLAB' do not hold brick count x brick voxels bytes");
  checkMemory(source, "its LLO of " + std::to_string(node_count + spare_nodes) + " nodes and " +
                         std::to_string(brick_count + spare_bricks) + " bricks",
              Llo::bytesFor(meta, addSat(node_count, spare_nodes), addSat(brick_count, spare_bricks)));
  Llo llo(meta, size_t(node_count) + spare_nodes, size_t(brick_count) + spare_bricks);
  for (uint64_t i = 0; i < brick_count; ++i)
    if (llo.allocBrick() != uint32_t(i)) throw InputError(source, "brick pool error");
  if (brick_count > 0) {
    std::memcpy(llo.brickSamples(0), samples.data(), samples.size());
    if (meta.has_labels) std::memcpy(llo.brickLabels(0), labels.data(), labels.size());
  }
  ByteReader r(nodes, source);
  NodeParser p(r, llo, node_count, brick_count, source);
  p.parse(0, CodeKey::root());
  p.finish();
  return llo;
}

void writeLlo(const std::string& path, const Llo& llo) {
  const LloSections s = serializeLlo(llo);
  writeSectionedFile(path, kMagic, kLloVersion, s.meta,
                     {{kTagNodes, s.nodes}, {kTagSamples, s.samples}, {kTagLabels, s.labels}});
}

Llo loadLloFromBytes(std::span<const uint8_t> bytes, const std::string& source, bool verify_crc, size_t spare_nodes,
                     size_t spare_bricks) {
  const SectionedFile f = parseSectionedFile(bytes, source, kMagic, kLloVersion, verify_crc);
  return parseLlo(f.payload, f.section(kTagNodes, source), f.section(kTagSamples, source),
                  f.section(kTagLabels, source), source, spare_nodes, spare_bricks);
}

Llo loadLlo(const std::string& path, size_t spare_nodes, size_t spare_bricks) {
  MappedFile m(path);
  return loadLloFromBytes(m.bytes(), path, true, spare_nodes, spare_bricks);
}

LloInfo readLloInfo(const std::string& path) {
  MappedFile m(path);
  const SectionedFile f = parseSectionedFile(m.bytes(), path, kMagic, kLloVersion, true);
  LloInfo info;
  info.meta = parseLloMeta(f.payload, path, &info.nodes, &info.bricks);
  info.file_bytes = m.bytes().size();
  info.version = f.version;
  return info;
}

}  // namespace microsim
