#include "rt/record/session_file.h"

#include <hdf5.h>
#include <zlib.h>

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <ctime>
#include <fstream>

#include "scene/error.h"
#include "scene/input_limits.h"

namespace microsim {
namespace {

constexpr hsize_t kTickChunk = 256;  // rows per chunk: a quarter second of ticks (one flush), 50 KiB before compression
constexpr hsize_t kEventChunk = 64;
constexpr unsigned kDeflateLevel = 4;
constexpr unsigned kSwmrReadAttempts = 4;

// HDF5 prints its own error stack by default; the errors here are thrown instead.
void quietHdf5() {
  static const bool once = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)once;
}

hid_t arrayOf(hid_t base, hsize_t n) { return H5Tarray_create2(base, 1, &n); }

hid_t fixedString(size_t n) {
  const hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, n);
  H5Tset_strpad(t, H5T_STR_NULLPAD);
  return t;
}

// The /ticks row type, member by member from SessionTick (names as in docs/FORMATS.md).
hid_t makeTickType() {
  const hid_t t = H5Tcreate(H5T_COMPOUND, sizeof(SessionTick));
  const hid_t d3 = arrayOf(H5T_NATIVE_DOUBLE, 3), d4 = arrayOf(H5T_NATIVE_DOUBLE, 4), f3 = arrayOf(H5T_NATIVE_FLOAT, 3);
  H5Tinsert(t, "tick", offsetof(SessionTick, tick), H5T_NATIVE_UINT64);
  H5Tinsert(t, "time_ns", offsetof(SessionTick, time_ns), H5T_NATIVE_INT64);
  H5Tinsert(t, "dt_ns", offsetof(SessionTick, dt_ns), H5T_NATIVE_INT64);
  H5Tinsert(t, "period_error_ns", offsetof(SessionTick, period_error_ns), H5T_NATIVE_INT32);
  H5Tinsert(t, "work_ns", offsetof(SessionTick, work_ns), H5T_NATIVE_INT32);
  H5Tinsert(t, "device_sequence", offsetof(SessionTick, device_sequence), H5T_NATIVE_UINT64);
  H5Tinsert(t, "device_mm", offsetof(SessionTick, reading_device_mm), d3);
  H5Tinsert(t, "device_velocity_mm_s", offsetof(SessionTick, reading_velocity_device_mm_s), d3);
  H5Tinsert(t, "device_orientation_wxyz", offsetof(SessionTick, reading_orientation_device), d4);
  H5Tinsert(t, "tool_mm", offsetof(SessionTick, tool_scene_mm), d3);
  H5Tinsert(t, "force_n", offsetof(SessionTick, force_scene_n), d3);
  H5Tinsert(t, "cut_centre_mm", offsetof(SessionTick, cut_centre_scene_mm), f3);
  H5Tinsert(t, "cut_radius_mm", offsetof(SessionTick, cut_radius_mm), H5T_NATIVE_FLOAT);
  H5Tinsert(t, "cut_sequence", offsetof(SessionTick, cut_sequence), H5T_NATIVE_UINT32);
  H5Tinsert(t, "buttons", offsetof(SessionTick, buttons), H5T_NATIVE_UINT32);
  H5Tinsert(t, "read_status", offsetof(SessionTick, read_status), H5T_NATIVE_UINT8);
  H5Tinsert(t, "fault", offsetof(SessionTick, fault), H5T_NATIVE_UINT8);
  H5Tinsert(t, "tissue", offsetof(SessionTick, tissue), H5T_NATIVE_UINT8);
  H5Tinsert(t, "flags", offsetof(SessionTick, flags), H5T_NATIVE_UINT8);
  H5Tinsert(t, "events", offsetof(SessionTick, events), H5T_NATIVE_UINT8);
  H5Tinsert(t, "tool", offsetof(SessionTick, tool), H5T_NATIVE_UINT8);
  H5Tclose(d3);
  H5Tclose(d4);
  H5Tclose(f3);
  return t;
}

hid_t makeEventType() {
  const hid_t t = H5Tcreate(H5T_COMPOUND, sizeof(SessionEvent));
  const hid_t k = fixedString(sizeof(SessionEvent::kind)), d = fixedString(sizeof(SessionEvent::detail));
  H5Tinsert(t, "time_ns", offsetof(SessionEvent, time_ns), H5T_NATIVE_INT64);
  H5Tinsert(t, "tick", offsetof(SessionEvent, tick), H5T_NATIVE_UINT64);
  H5Tinsert(t, "kind", offsetof(SessionEvent, kind), k);
  H5Tinsert(t, "detail", offsetof(SessionEvent, detail), d);
  H5Tclose(k);
  H5Tclose(d);
  return t;
}

hid_t latestFormat() {
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_libver_bounds(fapl, H5F_LIBVER_LATEST, H5F_LIBVER_LATEST);  // SWMR needs the 1.10 format
  return fapl;
}

// ---- attributes on the root group ----

void check(herr_t rc, const std::string& path, const std::string& what) {
  if (rc < 0) throw InputError(path, what);
}

void putText(hid_t obj, const char* name, const std::string& value, const std::string& path) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  const char* p = value.c_str();
  const herr_t rc = a < 0 ? -1 : H5Awrite(a, type, &p);
  if (a >= 0) H5Aclose(a);
  H5Sclose(space);
  H5Tclose(type);
  check(rc, path, std::string("cannot write the attribute '") + name + "'");
}

void putNumbers(hid_t obj, const char* name, hid_t type, const void* values, hsize_t n, const std::string& path) {
  const hid_t space = n == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr);
  const hid_t a = H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  const herr_t rc = a < 0 ? -1 : H5Awrite(a, type, values);
  if (a >= 0) H5Aclose(a);
  H5Sclose(space);
  check(rc, path, std::string("cannot write the attribute '") + name + "'");
}
void putDouble(hid_t o, const char* n, double v, const std::string& p) { putNumbers(o, n, H5T_NATIVE_DOUBLE, &v, 1, p); }
void putInt(hid_t o, const char* n, int64_t v, const std::string& p) { putNumbers(o, n, H5T_NATIVE_INT64, &v, 1, p); }
void putUint(hid_t o, const char* n, uint64_t v, const std::string& p) { putNumbers(o, n, H5T_NATIVE_UINT64, &v, 1, p); }

// Reading: each field must be there with the expected shape.
struct AttrReader {
  hid_t obj;
  const std::string& path;

  hid_t open(const char* name, hsize_t n) const {
    if (H5Aexists(obj, name) <= 0) throw InputError(path, std::string("attribute '") + name + "' is missing: not a complete microsim recording");
    const hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    const hid_t space = H5Aget_space(a);
    const hssize_t count = H5Sget_simple_extent_npoints(space);
    H5Sclose(space);
    if (a < 0 || count != hssize_t(n)) {
      if (a >= 0) H5Aclose(a);
      throw InputError(path, std::string("attribute '") + name + "': expected " + std::to_string(n) + " value(s)");
    }
    return a;
  }
  bool has(const char* name) const { return H5Aexists(obj, name) > 0; }

  std::string text(const char* name) const {
    const hid_t a = open(name, 1);
    const hid_t ftype = H5Aget_type(a);
    const bool ok = H5Tget_class(ftype) == H5T_STRING && H5Tis_variable_str(ftype) > 0;
    H5Tclose(ftype);
    if (!ok) {
      H5Aclose(a);
      throw InputError(path, std::string("attribute '") + name + "' is not a text");
    }
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    H5Tset_cset(type, H5T_CSET_UTF8);
    char* p = nullptr;
    const herr_t rc = H5Aread(a, type, &p);
    std::string s = rc >= 0 && p ? std::string(p) : std::string();
    if (p) H5free_memory(p);
    H5Tclose(type);
    H5Aclose(a);
    check(rc, path, std::string("cannot read the attribute '") + name + "'");
    return s;
  }
  void numbers(const char* name, hid_t type, void* out, hsize_t n) const {
    const hid_t a = open(name, n);
    const hid_t ftype = H5Aget_type(a);
    const H5T_class_t cls = H5Tget_class(ftype);
    H5Tclose(ftype);
    const herr_t rc = (cls == H5T_INTEGER || cls == H5T_FLOAT) ? H5Aread(a, type, out) : -1;
    H5Aclose(a);
    check(rc, path, std::string("attribute '") + name + "' is not a number");
  }
  double number(const char* name) const {
    double v = 0;
    numbers(name, H5T_NATIVE_DOUBLE, &v, 1);
    return v;
  }
  int64_t integer(const char* name) const {
    int64_t v = 0;
    numbers(name, H5T_NATIVE_INT64, &v, 1);
    return v;
  }
  uint64_t count(const char* name) const {
    uint64_t v = 0;
    numbers(name, H5T_NATIVE_UINT64, &v, 1);
    return v;
  }
};

void writeMeta(hid_t f, const SessionMeta& m, const std::string& path) {
  putText(f, "format", kSessionFormat, path);
  putInt(f, "format_version", kSessionFormatVersion, path);
  putText(f, "software_version", m.software_version, path);
  putText(f, "trainee", m.trainee, path);
  putText(f, "started_utc", m.started_utc, path);
  putText(f, "scenario_path", m.scenario_path, path);
  putText(f, "scenario_json", m.scenario_json, path);
  putText(f, "config_dir", m.config_dir, path);
  putText(f, "tissues_path", m.tissues_path, path);
  putText(f, "tissues_json", m.tissues_json, path);
  putText(f, "instruments_path", m.instruments_path, path);
  putText(f, "instruments_json", m.instruments_json, path);
  putText(f, "tf_path", m.tf_path, path);
  putText(f, "tf_json", m.tf_json, path);
  putText(f, "device", m.device, path);
  putText(f, "device_name", m.device_name, path);
  putText(f, "device_config_path", m.device_config_path, path);
  putText(f, "device_config_json", m.device_config_json, path);
  putDouble(f, "max_force_n", m.max_force_n, path);
  putDouble(f, "max_stiffness_n_per_mm", m.max_stiffness_n_per_mm, path);
  putText(f, "volume", m.volume, path);
  putNumbers(f, "dims", H5T_NATIVE_INT32, m.dims, 3, path);
  putNumbers(f, "spacing_mm", H5T_NATIVE_DOUBLE, m.spacing_mm, 3, path);
  putText(f, "initial_llo_checksum", m.initial_llo_checksum, path);
  putInt(f, "period_ns", m.period_ns, path);
  putInt(f, "start_monotonic_ns", m.start_monotonic_ns, path);
  putText(f, "branched_from", m.branched_from, path);
  putDouble(f, "branched_at_s", m.branched_at_s, path);
}

SessionMeta readMeta(const AttrReader& r) {
  const std::string format = r.text("format");
  if (format != kSessionFormat) throw InputError(r.path, "attribute 'format' is \"" + format + "\", not \"" + kSessionFormat + "\"");
  const int64_t version = r.integer("format_version");
  if (version != kSessionFormatVersion)
    throw InputError(r.path, "format_version " + std::to_string(version) + ": this build reads version " +
                                 std::to_string(kSessionFormatVersion) +
                                 " (version 1 recordings predate the instruments' contact and removal laws, and cannot replay)");
  SessionMeta m;
  m.software_version = r.text("software_version");
  m.trainee = r.text("trainee");
  m.started_utc = r.text("started_utc");
  m.scenario_path = r.text("scenario_path");
  m.scenario_json = r.text("scenario_json");
  m.config_dir = r.text("config_dir");
  m.tissues_path = r.text("tissues_path");
  m.tissues_json = r.text("tissues_json");
  m.instruments_path = r.text("instruments_path");
  m.instruments_json = r.text("instruments_json");
  m.tf_path = r.text("tf_path");
  m.tf_json = r.text("tf_json");
  m.device = r.text("device");
  m.device_name = r.text("device_name");
  m.device_config_path = r.text("device_config_path");
  m.device_config_json = r.text("device_config_json");
  m.max_force_n = r.number("max_force_n");
  m.max_stiffness_n_per_mm = r.number("max_stiffness_n_per_mm");
  m.volume = r.text("volume");
  r.numbers("dims", H5T_NATIVE_INT32, m.dims, 3);
  r.numbers("spacing_mm", H5T_NATIVE_DOUBLE, m.spacing_mm, 3);
  m.initial_llo_checksum = r.text("initial_llo_checksum");
  m.period_ns = r.integer("period_ns");
  m.start_monotonic_ns = r.integer("start_monotonic_ns");
  m.branched_from = r.text("branched_from");
  m.branched_at_s = r.number("branched_at_s");
  if (m.period_ns <= 0) throw InputError(r.path, "attribute 'period_ns' must be positive");
  for (int a = 0; a < 3; ++a)
    if (m.dims[a] <= 0 || !(m.spacing_mm[a] > 0.0)) throw InputError(r.path, "attributes 'dims' and 'spacing_mm' must be positive");
  return m;
}

void writeSummary(hid_t f, const SessionSummary& s, const std::string& path) {
  putUint(f, "ticks", s.ticks, path);
  putUint(f, "recorded_ticks", s.recorded_ticks, path);
  putUint(f, "dropped_ticks", s.dropped_ticks, path);
  putText(f, "final_llo_checksum", s.final_llo_checksum, path);
  putDouble(f, "seconds", s.seconds, path);
  putDouble(f, "score", s.score, path);
  putDouble(f, "tumour_removed_fraction", s.tumour_removed_fraction, path);
  putDouble(f, "healthy_removed_mm3", s.healthy_removed_mm3, path);
  putDouble(f, "approach_removed_mm3", s.approach_removed_mm3, path);
  putUint(f, "edits_sent", s.edits_sent, path);
  putText(f, "ended_utc", s.ended_utc, path);
  if (!s.final_field_checksum.empty()) {
    putText(f, "final_field_checksum", s.final_field_checksum, path);
    putDouble(f, "blood_loss_ml", s.blood_loss_ml, path);
  }
}

SessionSummary readSummary(const AttrReader& r) {
  SessionSummary s;
  s.ticks = r.count("ticks");
  s.recorded_ticks = r.count("recorded_ticks");
  s.dropped_ticks = r.count("dropped_ticks");
  s.final_llo_checksum = r.text("final_llo_checksum");
  s.seconds = r.number("seconds");
  s.score = r.number("score");
  s.tumour_removed_fraction = r.number("tumour_removed_fraction");
  s.healthy_removed_mm3 = r.number("healthy_removed_mm3");
  s.approach_removed_mm3 = r.number("approach_removed_mm3");
  s.edits_sent = r.count("edits_sent");
  s.ended_utc = r.text("ended_utc");
  if (r.has("final_field_checksum")) {
    s.final_field_checksum = r.text("final_field_checksum");
    s.blood_loss_ml = r.number("blood_loss_ml");
  }
  return s;
}

hid_t makeTable(hid_t f, const char* name, hid_t type, hsize_t chunk, const std::string& path) {
  const hsize_t zero = 0, unlimited = H5S_UNLIMITED;
  const hid_t space = H5Screate_simple(1, &zero, &unlimited);
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_chunk(dcpl, 1, &chunk);
  H5Pset_shuffle(dcpl);
  H5Pset_deflate(dcpl, kDeflateLevel);
  const hid_t ds = H5Dcreate2(f, name, type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  H5Pclose(dcpl);
  H5Sclose(space);
  if (ds < 0) throw InputError(path, std::string("cannot create the dataset ") + name);
  return ds;
}

void appendRows(hid_t ds, hid_t type, const void* rows, hsize_t n, uint64_t& at, const std::string& path) {
  if (n == 0) return;
  const hsize_t start = at, size = at + n;
  check(H5Dset_extent(ds, &size), path, "cannot extend a dataset (disk full?)");
  const hid_t fspace = H5Dget_space(ds);
  H5Sselect_hyperslab(fspace, H5S_SELECT_SET, &start, nullptr, &n, nullptr);
  const hid_t mspace = H5Screate_simple(1, &n, nullptr);
  const herr_t rc = H5Dwrite(ds, type, mspace, fspace, H5P_DEFAULT, rows);
  H5Sclose(mspace);
  H5Sclose(fspace);
  check(rc, path, "cannot write to the recording (disk full?)");
  at = size;
}

template <typename Row>
std::vector<Row> readTable(hid_t f, const char* name, hid_t type, const std::string& path) {
  if (H5Lexists(f, name, H5P_DEFAULT) <= 0) throw InputError(path, std::string("dataset ") + name + " is missing");
  const hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
  if (ds < 0) throw InputError(path, std::string("cannot open the dataset ") + name);
  const hid_t ftype = H5Dget_type(ds);
  // Every member this build reads must be in the file, with a convertible type.
  bool ok = H5Tget_class(ftype) == H5T_COMPOUND;
  for (int i = 0; ok && i < H5Tget_nmembers(type); ++i) {
    char* member = H5Tget_member_name(type, unsigned(i));
    ok = H5Tget_member_index(ftype, member) >= 0;
    H5free_memory(member);
  }
  H5Tclose(ftype);
  const hid_t space = H5Dget_space(ds);
  const hssize_t n = ok ? H5Sget_simple_extent_npoints(space) : -1;
  H5Sclose(space);
  if (n < 0) {
    H5Dclose(ds);
    throw InputError(path, std::string("dataset ") + name + " does not have the columns of a microsim recording");
  }
  // The extent is only declared: a tiny file can claim billions of rows. What the
  // dataset really stores, inflated at deflate's largest ratio (1032:1), bounds it, and
  // so does the memory budget; both before the rows are allocated.
  const uint64_t stored = H5Dget_storage_size(ds);
  const uint64_t bytes = mulSat(uint64_t(n), sizeof(Row));
  if (bytes > addSat(mulSat(stored, 1032), 1 << 20)) {
    H5Dclose(ds);
    throw InputError(path, std::string("dataset ") + name + " declares " + std::to_string(n) + " rows (" +
                               std::to_string(bytes) + " bytes), but stores only " + std::to_string(stored) +
                               " bytes: more than deflate could have packed there");
  }
  try {
    checkMemory(path, std::string("dataset ") + name + "'s " + std::to_string(n) + " rows", bytes);
  } catch (...) {
    H5Dclose(ds);
    throw;
  }
  std::vector<Row> rows(static_cast<size_t>(n));
  const herr_t rc = n ? H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, rows.data()) : 0;
  H5Dclose(ds);
  check(rc, path, std::string("cannot read the dataset ") + name + " (a truncated or corrupt file)");
  return rows;
}

// Keeps the last byte NUL, so that the field reads as a C string.
void copyText(char* dst, size_t n, std::string_view s) {
  std::memset(dst, 0, n);
  if (!s.empty()) std::memcpy(dst, s.data(), std::min(n - 1, s.size()));
}

}  // namespace

SessionEvent makeEvent(int64_t time_ns, uint64_t tick, std::string_view kind, std::string_view detail) {
  SessionEvent e;
  e.time_ns = time_ns;
  e.tick = tick;
  copyText(e.kind, sizeof e.kind, kind);
  copyText(e.detail, sizeof e.detail, detail);
  return e;
}

SessionWriter::SessionWriter(const std::string& path, const SessionMeta& meta) : path_(path) {
  quietHdf5();
  const hid_t fapl = latestFormat();
  file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  H5Pclose(fapl);
  if (file_ < 0) throw InputError(path, "cannot create the recording (is the folder there and writable?)");
  try {
    tick_type_ = makeTickType();
    event_type_ = makeEventType();
    writeMeta(file_, meta, path);
    ticks_ = makeTable(file_, "ticks", tick_type_, kTickChunk, path);
    events_ = makeTable(file_, "events", event_type_, kEventChunk, path);
    // From here on every flush leaves the file consistent on disk.
    check(H5Fstart_swmr_write(file_), path, "cannot start SWMR writing");
  } catch (...) {
    closeHandles();
    throw;
  }
}

SessionWriter::~SessionWriter() { closeHandles(); }

void SessionWriter::closeHandles() noexcept {
  if (ticks_ >= 0) H5Dclose(ticks_);
  if (events_ >= 0) H5Dclose(events_);
  if (tick_type_ >= 0) H5Tclose(tick_type_);
  if (event_type_ >= 0) H5Tclose(event_type_);
  if (file_ >= 0) H5Fclose(file_);
  ticks_ = events_ = tick_type_ = event_type_ = file_ = -1;
}

void SessionWriter::append(std::span<const SessionTick> t) { appendRows(ticks_, tick_type_, t.data(), t.size(), rows_, path_); }

void SessionWriter::appendEvents(std::span<const SessionEvent> e) {
  appendRows(events_, event_type_, e.data(), e.size(), event_rows_, path_);
}

void SessionWriter::flush() { check(H5Fflush(file_, H5F_SCOPE_GLOBAL), path_, "cannot flush the recording (disk full?)"); }

void SessionWriter::close(const SessionSummary& s) {
  if (file_ < 0) return;
  flush();
  closeHandles();
  // SWMR writing allows no new attributes: reopen to add the outcome.
  const hid_t fapl = latestFormat();
  const hid_t f = H5Fopen(path_.c_str(), H5F_ACC_RDWR, fapl);
  H5Pclose(fapl);
  if (f < 0) throw InputError(path_, "cannot reopen the recording to write its summary");
  try {
    writeSummary(f, s, path_);
  } catch (...) {
    H5Fclose(f);
    throw;
  }
  check(H5Fclose(f), path_, "cannot close the recording");
}

SessionRecording readSessionInThisProcess(const std::string& path) {
  quietHdf5();
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw InputError(path, "cannot open the recording (no such file, or no permission)");
    char sig[8] = {};
    probe.read(sig, sizeof sig);
    if (probe.gcount() != 8 || std::memcmp(sig, "\x89HDF\r\n\x1a\n", 8) != 0)
      throw InputError(path, "not an HDF5 file (no HDF5 signature at its start): not a microsim recording");
  }
  const hid_t fapl = latestFormat();
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl);
  // A session that was killed leaves its file marked as being written: open it as a
  // SWMR reader, which sees everything up to the writer's last flush.
  if (f < 0) {
    // A SWMR reader retries metadata that fails its checksum (the writer may be midway),
    // 100 times with growing sleeps by default: minutes on a corrupt file. A few will do.
    H5Pset_metadata_read_attempts(fapl, kSwmrReadAttempts);
    f = H5Fopen(path.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, fapl);
  }
  H5Pclose(fapl);
  if (f < 0) throw InputError(path, "cannot open the recording: a truncated or corrupt HDF5 file");
  const hid_t tick_type = makeTickType(), event_type = makeEventType();
  SessionRecording rec;
  try {
    const AttrReader r{f, path};
    rec.meta = readMeta(r);
    if (r.has("final_llo_checksum")) rec.summary = readSummary(r);
    rec.ticks = readTable<SessionTick>(f, "ticks", tick_type, path);
    rec.events = readTable<SessionEvent>(f, "events", event_type, path);
  } catch (...) {
    H5Tclose(tick_type);
    H5Tclose(event_type);
    H5Fclose(f);
    throw;
  }
  H5Tclose(tick_type);
  H5Tclose(event_type);
  H5Fclose(f);
  for (size_t i = 1; i < rec.ticks.size(); ++i) {
    if (rec.ticks[i].tick <= rec.ticks[i - 1].tick || rec.ticks[i].time_ns < rec.ticks[i - 1].time_ns)
      throw InputError(path, "/ticks row " + std::to_string(i) + ": ticks and times must increase");
  }
  for (const SessionTick& t : rec.ticks)
    if (t.read_status > 5 || t.fault > 5) throw InputError(path, "/ticks row " + std::to_string(t.tick) + ": an unknown device status");
  if (rec.summary && rec.summary->recorded_ticks != rec.ticks.size())
    throw InputError(path, "the summary says " + std::to_string(rec.summary->recorded_ticks) + " ticks were recorded, /ticks holds " +
                               std::to_string(rec.ticks.size()));
  return rec;
}

std::string utcNowIso() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

std::string fileChecksum(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot read the file to checksum it");
  uLong crc = crc32(0L, Z_NULL, 0);
  std::vector<char> buf(1 << 16);
  while (in) {
    in.read(buf.data(), std::streamsize(buf.size()));
    const std::streamsize got = in.gcount();
    if (got > 0) crc = crc32(crc, reinterpret_cast<const Bytef*>(buf.data()), uInt(got));
  }
  char hex[16];
  std::snprintf(hex, sizeof hex, "%08lx", crc);
  return hex;
}

}  // namespace microsim
