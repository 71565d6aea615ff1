#pragma once
// The session recording file (layout in docs/FORMATS.md): HDF5, readable with h5py
// or MATLAB without microsim.
//   /ticks    every haptic tick (SessionTick), one row each, chunked and compressed;
//   /events   start, pause, resume, fault, fault-cleared, dropped, end;
//   attributes on the root: what the session ran on (SessionMeta), written at
//   creation, and its outcome (SessionSummary), written at a clean close.
// The file is written in HDF5's single-writer/multiple-reader mode (SWMR): each flush
// leaves it consistent on disk, so a session killed at any moment leaves a file that
// opens (read it with h5py's swmr=True, or after `h5clear -s`) and holds every tick up
// to its last flush. Setup and recorder thread only: these calls allocate and block
// on the disk; errors are thrown as InputError naming the file and what was wrong.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "rt/session_tick.h"

namespace microsim {

inline constexpr const char* kSessionFormat = "microsim-session";
inline constexpr int kSessionFormatVersion = 2;  // 2: instruments (contact over the shape, removal by law)

// What the session ran on: enough to replay it and to analyse it alone.
struct SessionMeta {
  std::string software_version, trainee, started_utc;
  std::string scenario_path, scenario_json, config_dir;  // the scenario as loaded; its paths resolve against config_dir (as recorded: the scenario's folder)
  std::string tissues_path, tissues_json, tf_path, tf_json;
  std::string instruments_path, instruments_json;  // the instrument table ("": the built-in one)
  std::string device, device_name, device_config_path, device_config_json;
  double max_force_n = 0.0, max_stiffness_n_per_mm = 0.0;
  std::string volume;
  int32_t dims[3] = {};
  double spacing_mm[3] = {};
  std::string initial_llo_checksum;  // the LLO the session started from (lloChecksum)
  int64_t period_ns = 1000000;
  int64_t start_monotonic_ns = 0;    // CLOCK_MONOTONIC of time 0 in /ticks
  std::string branched_from;         // "take over": the recording this session continued, if any
  double branched_at_s = 0.0;
};

// The outcome, written when the session ends cleanly (absent after a kill).
struct SessionSummary {
  uint64_t ticks = 0;            // ticks the haptic loop made
  uint64_t recorded_ticks = 0;   // rows in /ticks
  uint64_t dropped_ticks = 0;    // ticks the recording ring had no room for
  std::string final_llo_checksum;
  double seconds = 0.0;
  double score = 0.0, tumour_removed_fraction = 0.0, healthy_removed_mm3 = 0.0, approach_removed_mm3 = 0.0;
  uint64_t edits_sent = 0;
  std::string ended_utc;
  // The operating field at the end (scene/fluid/): its checksum ("" : a session without
  // one, or recorded before there was one) and the blood lost [mL].
  std::string final_field_checksum;
  double blood_loss_ml = 0.0;
};

struct SessionEvent {
  int64_t time_ns = 0;  // the session's time base
  uint64_t tick = 0;
  char kind[24] = {};   // NUL-terminated
  char detail[40] = {};
};
SessionEvent makeEvent(int64_t time_ns, uint64_t tick, std::string_view kind, std::string_view detail = {});

class SessionWriter {
 public:
  // Creates (truncates) path and writes the metadata. Throws InputError(path, ...).
  SessionWriter(const std::string& path, const SessionMeta& meta);
  ~SessionWriter();  // closes without a summary when close() was not called
  SessionWriter(const SessionWriter&) = delete;
  SessionWriter& operator=(const SessionWriter&) = delete;

  void append(std::span<const SessionTick> ticks);
  void appendEvents(std::span<const SessionEvent> events);
  void flush();  // makes everything appended so far durable on disk (as far as the OS goes)
  // Closes the file and adds the summary. Throws InputError on failure.
  void close(const SessionSummary& summary);
  uint64_t rows() const noexcept { return rows_; }
  const std::string& path() const noexcept { return path_; }

 private:
  void closeHandles() noexcept;
  std::string path_;
  int64_t file_ = -1, ticks_ = -1, events_ = -1, tick_type_ = -1, event_type_ = -1;
  uint64_t rows_ = 0, event_rows_ = 0;
};

struct SessionRecording {
  SessionMeta meta;
  std::optional<SessionSummary> summary;  // absent: the session did not end cleanly
  std::vector<SessionTick> ticks;
  std::vector<SessionEvent> events;
};

// Reads and checks a recording: its format and version, every metadata field, the
// tick rows (in order, times increasing). A file left by a killed session is read up
// to its last flush. Throws InputError naming the file and what was wrong.
//
// The reading itself runs in a child process (fork), which hands the result back
// through a pipe: libhdf5 1.10.8 has memory errors on some corrupt files (the fuzzer
// found a heap overflow in its global-heap reader), so a hostile or damaged file may
// crash or hang that child, never the simulator; it is then refused like any other
// corrupt file (libhdf5 also loops for ever on some). The child is given limit_s and
// dies with its parent. Setup time: blocks, allocates.
SessionRecording readSession(const std::string& path, int limit_s = 120);
// The same read in this process, unguarded: what the child runs.
SessionRecording readSessionInThisProcess(const std::string& path);

// Now, UTC, as ISO 8601 ("2026-12-15T09:30:00Z").
std::string utcNowIso();

// CRC-32 of the file's bytes, as 8 hex digits (the results database keeps it).
std::string fileChecksum(const std::string& path);

}  // namespace microsim
