#pragma once
// The versioned .llo file (format in docs/FORMATS.md). Setup time: reads and writes
// whole files, allocates, throws InputError (reading) naming the file and the problem.
#include <span>
#include <string>

#include "scene/llo.h"

namespace microsim {

inline constexpr uint32_t kLloVersion = 1;

struct LloInfo {
  Llo::Meta meta;
  uint64_t nodes = 0, bricks = 0, file_bytes = 0;
  uint32_t version = 0;
};

void writeLlo(const std::string& path, const Llo& llo);
// Loads with extra pool capacity for later edits. Brick sections are copied once
// from the memory-mapped file into the pool; nothing is parsed per voxel.
Llo loadLlo(const std::string& path, size_t spare_nodes = 0, size_t spare_bricks = 0);
Llo loadLloFromBytes(std::span<const uint8_t> bytes, const std::string& source, bool verify_crc = true,
                     size_t spare_nodes = 0, size_t spare_bricks = 0);
// Reads and checks the header only.
LloInfo readLloInfo(const std::string& path);

// Building blocks shared with the .dllo file: one LLO as three sections.
struct LloSections {
  std::vector<uint8_t> meta, nodes, samples, labels;
};
LloSections serializeLlo(const Llo& llo);
Llo parseLlo(std::span<const uint8_t> meta, std::span<const uint8_t> nodes, std::span<const uint8_t> samples,
             std::span<const uint8_t> labels, const std::string& source, size_t spare_nodes, size_t spare_bricks);
Llo::Meta parseLloMeta(std::span<const uint8_t> meta, const std::string& source, uint64_t* nodes, uint64_t* bricks);

}  // namespace microsim
