#pragma once
// What a file from outside may make the program do. Setup time, main thread; the
// settings are process-wide (atomics), set once from the command line before any file
// is read, and copied into the HDF5 reader's child process by fork.
//
// - One memory budget [bytes] for everything a file may make the program allocate:
//   every reader checks the sizes its file declares against it, and against the bytes
//   the file really holds, before it allocates (docs/FORMATS.md, "Limits").
// - Only regular files are read: never a FIFO, a device such as /dev/zero, or a folder.
// - Paths inside a file resolve relative to the file's folder and must stay inside the
//   folders it is allowed (its own, and for a recording the station's data roots);
//   absolute or escaping paths need --allow-outside-paths.
// Every refusal is an InputError naming the file and the figure (the CLI's exit 2).
#include <cstdint>
#include <string>
#include <vector>

namespace microsim {

// The default budget: half of this machine's physical memory, at most 16 GiB, at least
// 1 GiB. Does not allocate.
uint64_t defaultMemoryBudget() noexcept;
uint64_t memoryBudget() noexcept;
void setMemoryBudget(uint64_t bytes) noexcept;
// "4G", "512M", "65536K" or a plain number of MiB (as --max-memory takes it), at least
// 64 MiB. Throws InputError naming `what`.
uint64_t parseMemorySize(const std::string& text, const std::string& what);

// a + b and a * b, saturating at UINT64_MAX: declared sizes never wrap.
uint64_t addSat(uint64_t a, uint64_t b) noexcept;
uint64_t mulSat(uint64_t a, uint64_t b) noexcept;

// Throws InputError(source, "<what> needs N MiB, more than the memory budget of M MiB
// (--max-memory)") when bytes is over the budget.
void checkMemory(const std::string& source, const std::string& what, uint64_t bytes);

// The size [bytes] of the regular file at path; throws InputError when it is missing,
// unreadable or not a regular file. Never blocks (a FIFO is opened non-blocking).
uint64_t regularFileSize(const std::string& path, const std::string& what);
// Reads a whole regular file of at most max_bytes (and within the budget). Throws
// InputError naming the file. Allocates the file's bytes.
std::string readRegularFile(const std::string& path, const std::string& what, uint64_t max_bytes);
// Reads bytes [0, n) of a regular file that must hold at least n.
std::string readRegularFilePrefix(const std::string& path, const std::string& what, uint64_t n);

// The largest text config (JSON) read whole: 16 MiB.
inline constexpr uint64_t kMaxConfigBytes = uint64_t(16) << 20;

// --allow-outside-paths: a path inside a file may name any file.
void setOutsidePathsAllowed(bool allowed) noexcept;
bool outsidePathsAllowed() noexcept;

// Resolves `name`, read from field `field` of `source`, against base_dir, and refuses
// (InputError) a result outside base_dir and every one of `also` unless outside paths
// are allowed. Lexical: "a/../b" is b, and ".." past the base escapes.
std::string resolveInsidePath(const std::string& name, const std::string& base_dir, const std::string& source,
                              const std::string& field, const std::vector<std::string>& also = {});
// Whether `path` (made absolute, lexically normal) lies in `folder` or below it.
bool pathInside(const std::string& path, const std::string& folder);

}  // namespace microsim
