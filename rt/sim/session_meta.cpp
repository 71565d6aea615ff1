#include "rt/sim/session_meta.h"

#include <filesystem>
#include <fstream>
#include <iterator>

namespace microsim {
namespace {

// A file's text for the recording's metadata; "" when it is not a readable file.
std::string textOf(const std::string& path) {
  std::error_code ec;
  if (path.empty() || !std::filesystem::is_regular_file(path, ec)) return "";
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// What the branch's own recording holds, so that a replay can follow it back.
void keepOrigin(SessionMeta& m, const SimOptions& o, const SessionMeta& from) {
  m.scenario_path = from.scenario_path;
  m.scenario_json = from.scenario_json;
  m.config_dir = from.config_dir;
  m.tissues_path = from.tissues_path;
  m.tissues_json = from.tissues_json;
  m.instruments_path = from.instruments_path;
  m.instruments_json = from.instruments_json;
  m.tf_path = from.tf_path;
  m.tf_json = from.tf_json;
  m.branched_from = std::filesystem::absolute(o.take_over_from).string();
  m.branched_at_s = o.take_over_at_s;
}

}  // namespace

SessionMeta sessionMeta(const SimOptions& o, const Scenario& sc, const std::string& tf, const Probe& probe, const Llo& llo,
                        const std::string& initial_checksum, const BranchPoint* branch) {
  SessionMeta m;
  m.software_version = MICROSIM_VERSION;
  m.trainee = o.trainee;
  m.started_utc = utcNowIso();
  m.scenario_path = std::filesystem::absolute(sc.file).string();
  m.scenario_json = textOf(sc.file);
  const std::string base = std::filesystem::path(sc.file).parent_path().string();  // where its paths resolve
  m.config_dir = std::filesystem::absolute(base.empty() ? "." : base).string();
  m.tissues_path = sc.tissues;
  m.tissues_json = textOf(sc.tissues);
  m.instruments_path = sc.instruments;
  m.instruments_json = sc.instruments_json;
  m.tf_path = tf;
  m.tf_json = textOf(tf);
  m.device = o.device;
  m.device_name = probe.capabilities().name;
  m.device_config_path = !o.device_config.empty() ? o.device_config
                         : o.device == "sim"      ? (o.probe_script.empty() ? sc.probe_script : o.probe_script)
                                                  : "";
  m.device_config_json = textOf(m.device_config_path);
  m.max_force_n = probe.capabilities().max_force_n;
  m.max_stiffness_n_per_mm = probe.capabilities().max_stiffness_n_per_mm;
  m.volume = sc.volume;
  for (int a = 0; a < 3; ++a) {
    m.dims[a] = llo.meta().dims[a];
    m.spacing_mm[a] = llo.meta().spacing_mm[a];
  }
  m.initial_llo_checksum = initial_checksum;
  if (branch) keepOrigin(m, o, branch->meta);
  return m;
}

}  // namespace microsim
