#pragma once
// Raw volumes described by a JSON sidecar. Setup time; throws InputError naming the
// sidecar and the field.
//
// Sidecar (vol.json beside vol.raw):
//   { "file": "vol.raw",            // optional: default is the sidecar's name with .raw
//     "dims": [x, y, z],            // voxels
//     "type": "uint8" | "int8" | "uint16" | "int16" | "int32" | "float32",
//     "endian": "little" | "big",   // optional, default little
//     "spacing_mm": [sx, sy, sz],   // optional, default [1, 1, 1]
//     "offset": 0,                  // optional header bytes to skip
//     "labels": "vol_labels.raw" }  // optional uint8 label volume on the same grid
#include <string>
#include <string_view>

#include "scene/volume.h"

namespace microsim {

struct RawSpec {
  std::string file;
  std::string labels_file;
  glm::ivec3 dims{0};
  std::string type = "uint8";
  bool big_endian = false;
  glm::dvec3 spacing_mm{1.0};
  size_t offset = 0;
  size_t bytesPerVoxel() const noexcept;
};

// Parses sidecar text; file names resolve against base_dir (the sidecar's folder) and
// may not leave it unless outside paths are allowed (scene/input_limits.h).
RawSpec parseRawSidecar(std::string_view json, const std::string& source, const std::string& base_dir);

// path is the .json sidecar or the .raw beside it. Reads regular files only; the
// volume's size is checked against the memory budget before anything is allocated.
Volume readRaw(const std::string& path, const IntensityWindow* window = nullptr);

// Decodes raw bytes (after offset) per spec into scalar values. Throws on short data.
std::vector<float> decodeRaw(const RawSpec& spec, std::string_view bytes, const std::string& source);

}  // namespace microsim
