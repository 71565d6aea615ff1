#include "scene/dllo_file.h"

#include "scene/byte_io.h"
#include "scene/error.h"
#include "scene/llo_file.h"
#include "scene/mapped_file.h"
#include "scene/section_file.h"

namespace microsim {
namespace {

constexpr std::array<char, 8> kMagic = {'M', 'S', 'I', 'M', 'D', 'L', 'L', 'O'};
constexpr uint32_t kNodes = fourCc("NODE"), kSamples = fourCc("BSMP"), kLabels = fourCc("BLAB"),
                   kIndex = fourCc("DIDX"), kDNodes = fourCc("DNOD"), kDSamples = fourCc("DSMP"),
                   kDLabels = fourCc("DLAB");
constexpr size_t kRecord = 24, kIndexRecord = 40;

}  // namespace

void writeDllo(const std::string& path, const DlloSeries& s) {
  const LloSections first = serializeLlo(s.first);
  ByteWriter meta;
  meta.put<uint32_t>(uint32_t(first.meta.size()));
  meta.bytes(first.meta.data(), first.meta.size());
  meta.put<uint32_t>(uint32_t(s.frames()));
  meta.put<double>(s.frame_seconds);
  meta.put<int32_t>(s.tolerance);
  meta.put<uint64_t>(s.node_capacity);
  meta.put<uint64_t>(s.brick_capacity);
  ByteWriter idx, nodes;
  std::vector<uint8_t> samples, labels;
  uint64_t node_at = 0, brick_at = 0;
  for (const Dllo& d : s.deltas) {
    idx.put<uint64_t>(node_at);
    idx.put<uint64_t>(d.nodes.size());
    idx.put<uint64_t>(brick_at);
    idx.put<uint64_t>(d.brick_count);
    idx.put<uint64_t>(d.changed_octants);
    for (const DlloNode& n : d.nodes) {
      nodes.put<uint64_t>(n.key.bits());
      nodes.put<uint8_t>(uint8_t(n.op));
      nodes.put<uint8_t>(uint8_t(n.kind));
      nodes.put<uint8_t>(n.child_mask);
      nodes.put<uint8_t>(n.min);
      nodes.put<uint8_t>(n.max);
      nodes.put<uint8_t>(n.mean);
      nodes.put<uint8_t>(n.label);
      nodes.put<uint8_t>(0);
      nodes.put<uint32_t>(n.label_mask);
      nodes.put<uint32_t>(n.brick);
    }
    samples.insert(samples.end(), d.samples.begin(), d.samples.end());
    labels.insert(labels.end(), d.labels.begin(), d.labels.end());
    node_at += d.nodes.size();
    brick_at += d.brick_count;
  }
  writeSectionedFile(path, kMagic, kDlloVersion, meta.data(),
                     {{kNodes, first.nodes}, {kSamples, first.samples}, {kLabels, first.labels}, {kIndex, idx.data()},
                      {kDNodes, nodes.data()}, {kDSamples, samples}, {kDLabels, labels}});
}

DlloSeries loadDlloFromBytes(std::span<const uint8_t> bytes, const std::string& source, bool verify) {
  const SectionedFile f = parseSectionedFile(bytes, source, kMagic, kDlloVersion, verify);
  ByteReader r(f.payload, source);
  const uint32_t meta_len = r.get<uint32_t>("LLO1 meta length");
  r.need(meta_len, "LLO1 meta");
  const std::span<const uint8_t> meta = f.payload.subspan(r.pos(), meta_len);
  r.seek(r.pos() + meta_len);
  DlloSeries s;
  const uint32_t frames = r.get<uint32_t>("frames");
  s.frame_seconds = r.get<double>("frame_seconds");
  s.tolerance = r.get<int32_t>("tolerance");
  s.node_capacity = r.get<uint64_t>("node capacity");
  s.brick_capacity = r.get<uint64_t>("brick capacity");
  if (frames < 1 || frames > 100000) throw InputError(source, "field 'frames' is " + std::to_string(frames) + " (1..100000)");
  uint64_t n1 = 0, b1 = 0;
  const Llo::Meta m = parseLloMeta(meta, source, &n1, &b1);
  const uint64_t cells = uint64_t(1) << (3 * (m.tree_log2 - m.brick_log2));
  if (s.node_capacity < n1 || s.node_capacity > 2 * (cells + cells / 7 + 1) || s.brick_capacity < b1 || s.brick_capacity > 2 * cells)
    throw InputError(source, "field 'node capacity'/'brick capacity' out of range");
  const std::span<const uint8_t> idx = f.section(kIndex, source), dn = f.section(kDNodes, source),
                                 ds = f.section(kDSamples, source), dl = f.section(kDLabels, source);
  // The capacities are what the series' busiest frame needs: at most the first frame's
  // nodes and bricks plus every node record and brick the dLLO sections hold. Checked
  // against those bytes before anything is allocated, so a small file cannot claim a
  // cube's worth of pools (a 10 kB file re-headed as a 2048^3 cube asked for ~256 GiB).
  const uint64_t bv_bytes = uint64_t(1) << (3 * m.brick_log2);
  const uint64_t file_nodes = dn.size() / kRecord, file_bricks = ds.size() / bv_bytes;
  if (s.node_capacity > n1 + file_nodes)
    throw InputError(source, "field 'node capacity' is " + std::to_string(s.node_capacity) + ", more than the " +
                                 std::to_string(n1 + file_nodes) + " nodes the file holds");
  if (s.brick_capacity > b1 + file_bricks)
    throw InputError(source, "field 'brick capacity' is " + std::to_string(s.brick_capacity) + ", more than the " +
                                 std::to_string(b1 + file_bricks) + " bricks the file holds");
  s.first = parseLlo(meta, f.section(kNodes, source), f.section(kSamples, source), f.section(kLabels, source), source,
                     size_t(s.node_capacity - n1), size_t(s.brick_capacity - b1));
  if (idx.size() != size_t(frames - 1) * kIndexRecord)
    throw InputError(source, "section 'DIDX' does not hold one entry per frame after the first");
  const size_t bv = s.first.brickVoxels();
  ByteReader ir(idx, source);
  for (uint32_t k = 1; k < frames; ++k) {
    const uint64_t ns = ir.get<uint64_t>("node start"), nc = ir.get<uint64_t>("node count"), bs = ir.get<uint64_t>("brick start"),
                   bc = ir.get<uint64_t>("brick count"), ch = ir.get<uint64_t>("changed octants");
    const uint64_t n_records = dn.size() / kRecord, n_bricks = ds.size() / bv;
    if (ns > n_records || nc > n_records - ns || bs > n_bricks || bc > n_bricks - bs)
      throw InputError(source, "section 'DIDX': frame " + std::to_string(k + 1) + " points outside the dLLO sections");
    if (!dl.empty() && dl.size() != ds.size()) throw InputError(source, "sections 'DSMP' and 'DLAB' differ in size");
    Dllo d;
    d.brick_count = size_t(bc);
    d.changed_octants = size_t(ch);
    d.samples.assign(ds.begin() + long(bs * bv), ds.begin() + long((bs + bc) * bv));
    if (!dl.empty()) d.labels.assign(dl.begin() + long(bs * bv), dl.begin() + long((bs + bc) * bv));
    ByteReader nr(dn.subspan(size_t(ns * kRecord), size_t(nc * kRecord)), source);
    for (uint64_t i = 0; i < nc; ++i) {
      DlloNode n;
      n.key = CodeKey::fromBits(nr.get<uint64_t>("dLLO key"));
      const uint8_t op = nr.get<uint8_t>("dLLO op"), kind = nr.get<uint8_t>("dLLO kind");
      if (op > 2 || kind > 3 || !n.key.valid())
        throw InputError(source, "section 'DNOD': bad node in frame " + std::to_string(k + 1));
      n.op = DlloOp(op);
      n.kind = NodeKind(kind);
      n.child_mask = nr.get<uint8_t>("child mask");
      n.min = nr.get<uint8_t>("min");
      n.max = nr.get<uint8_t>("max");
      n.mean = nr.get<uint8_t>("mean");
      n.label = nr.get<uint8_t>("label");
      (void)nr.get<uint8_t>("pad");
      n.label_mask = nr.get<uint32_t>("label mask");
      n.brick = nr.get<uint32_t>("brick");
      d.nodes.push_back(n);
    }
    s.deltas.push_back(std::move(d));
  }
  // Replay the chain once: every dLLO must fit the frame before it.
  Llo scratch = s.first;
  for (size_t k = 0; k < s.deltas.size(); ++k) {
    const ApplyStatus st = applyDllo(scratch, s.deltas[k]);
    if (st != ApplyStatus::kOk)
      throw InputError(source, "dLLO of frame " + std::to_string(k + 2) +
                                   (st == ApplyStatus::kMismatch ? " does not fit frame " + std::to_string(k + 1)
                                                                 : " needs more nodes or bricks than the header's capacity"));
  }
  return s;
}

DlloSeries loadDllo(const std::string& path) {
  MappedFile m(path);
  return loadDlloFromBytes(m.bytes(), path, true);
}

Llo frameLlo(const DlloSeries& s, int k) {
  if (k < 1 || k > s.frames()) throw InputError("--frame", std::to_string(k) + " is not in 1.." + std::to_string(s.frames()));
  Llo l = s.first;
  for (int i = 2; i <= k; ++i)
    if (applyDllo(l, s.deltas[size_t(i - 2)]) != ApplyStatus::kOk)
      throw std::runtime_error("dLLO of frame " + std::to_string(i) + " does not apply");
  return l;
}

}  // namespace microsim
