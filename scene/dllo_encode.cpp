#include "scene/dllo_encode.h"

#include <algorithm>

#include "scene/error.h"

namespace microsim {

DlloSeries encode4d(const Volume4D& v, const LloParams& p, int tolerance, Encode4dStats* stats,
                    const std::function<void(int)>& on_frame) {
  if (v.count < 2) throw InputError(v.source, "a 4D series needs at least two frames");
  if (tolerance < 0 || tolerance > 255) throw InputError("--tolerance", "must be in 0..255");
  Encode4dStats st;
  const Volume first = v.frame(0);
  Llo prev = encodeLlo(first, p);  // LLO1
  if (on_frame) on_frame(1);
  st.raw_bytes = first.voxelCount() * size_t(v.count);
  st.llo_bytes_total = prev.storedBytes();
  DlloSeries s;
  s.frame_seconds = v.frame_seconds;
  s.tolerance = tolerance;
  size_t peak_nodes = prev.nodeCount(), peak_bricks = prev.brickCount();
  // The working tree needs room for any frame plus one dLLO in flight.
  Llo working = prev;
  std::vector<Dllo> deltas;
  for (int k = 1; k < v.count; ++k) {
    const Volume f = v.frame(k);
    if (f.dims != first.dims) throw InputError(f.source, "dimensions differ from the first frame's");
    const Llo cur = encodeLlo(f, p);
    st.llo_bytes_total += cur.storedBytes();
    Dllo d = differenceLlo(working, cur, tolerance);
    st.changed_octants.push_back(d.changed_octants);
    peak_nodes = std::max(peak_nodes, working.nodeCount() + d.nodes.size());
    peak_bricks = std::max(peak_bricks, working.brickCount() + d.brick_count);
    // Keep the working tree: grow its pools when this dLLO needs more.
    if (working.spareNodes() < d.nodes.size() || working.spareBricks() < d.brick_count)
      working.reserveSpare(d.nodes.size() + 64, d.brick_count + 64);
    if (applyDllo(working, d) != ApplyStatus::kOk) throw std::runtime_error("internal error: a fresh dLLO does not apply");
    deltas.push_back(std::move(d));
    if (on_frame) on_frame(k + 1);
  }
  s.node_capacity = peak_nodes;
  s.brick_capacity = peak_bricks;
  s.first = std::move(prev);
  s.first.reserveSpare(peak_nodes - s.first.nodeCount(), peak_bricks - s.first.brickCount());
  s.deltas = std::move(deltas);
  st.dllo_bytes = s.first.storedBytes();
  for (const Dllo& d : s.deltas) st.dllo_bytes += d.bytes();
  if (stats) *stats = st;
  return s;
}

}  // namespace microsim
