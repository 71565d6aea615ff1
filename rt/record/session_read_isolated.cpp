// readSession(): the HDF5 read in a child process (scene/isolated_read.h), its result
// back through a pipe.
#include <type_traits>

#include "rt/record/session_file.h"
#include "scene/error.h"
#include "scene/input_limits.h"
#include "scene/isolated_read.h"

namespace microsim {
namespace {

// Every field, in one order for both directions.
template <typename Text, typename Num>
void eachMetaField(SessionMeta& m, Text text, Num num) {
  for (std::string* s : {&m.software_version, &m.trainee, &m.started_utc, &m.scenario_path, &m.scenario_json, &m.config_dir,
                         &m.tissues_path, &m.tissues_json, &m.instruments_path, &m.instruments_json, &m.tf_path, &m.tf_json, &m.device, &m.device_name,
                         &m.device_config_path, &m.device_config_json, &m.volume, &m.initial_llo_checksum, &m.branched_from})
    text(*s);
  num(m.max_force_n);
  num(m.max_stiffness_n_per_mm);
  for (auto& d : m.dims) num(d);
  for (auto& s : m.spacing_mm) num(s);
  num(m.period_ns);
  num(m.start_monotonic_ns);
  num(m.branched_at_s);
}
template <typename Text, typename Num>
void eachSummaryField(SessionSummary& s, Text text, Num num) {
  num(s.ticks);
  num(s.recorded_ticks);
  num(s.dropped_ticks);
  text(s.final_llo_checksum);
  num(s.seconds);
  num(s.score);
  num(s.tumour_removed_fraction);
  num(s.healthy_removed_mm3);
  num(s.approach_removed_mm3);
  num(s.edits_sent);
  text(s.ended_utc);
  text(s.final_field_checksum);
  num(s.blood_loss_ml);
}

std::string encode(SessionRecording& r) {
  WireOut o;
  auto text = [&](std::string& s) { o.text(s); };
  auto num = [&](auto& v) { o.pod(v); };
  eachMetaField(r.meta, text, num);
  o.pod(uint8_t(r.summary ? 1 : 0));
  if (r.summary) eachSummaryField(*r.summary, text, num);
  o.rows(r.ticks);
  o.rows(r.events);
  return std::move(o.b);
}

SessionRecording decode(const std::string& b, const std::string& path) {
  WireIn in{b, path};
  SessionRecording r;
  auto text = [&](std::string& s) { s = in.text(); };
  auto num = [&](auto& v) { v = in.pod<std::remove_reference_t<decltype(v)>>(); };
  eachMetaField(r.meta, text, num);
  if (in.pod<uint8_t>()) {
    r.summary.emplace();
    eachSummaryField(*r.summary, text, num);
  }
  r.ticks = in.rows<SessionTick>();
  r.events = in.rows<SessionEvent>();
  return r;
}

}  // namespace

SessionRecording readSession(const std::string& path, int limit_s) {
  (void)regularFileSize(path, "recording");  // libhdf5 would block on a FIFO
  return decode(readIsolated(path, "libhdf5", "a corrupt recording", limit_s, [&] {
                  SessionRecording r = readSessionInThisProcess(path);
                  return encode(r);
                }),
                path);
}

}  // namespace microsim
