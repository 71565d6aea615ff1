#include "scene/raw_reader.h"

#include <bit>
#include <cstring>
#include <filesystem>

#include "scene/config_reader.h"
#include "scene/error.h"
#include "scene/input_limits.h"
#include "scene/volume_window.h"

namespace microsim {
namespace fs = std::filesystem;

size_t RawSpec::bytesPerVoxel() const noexcept {
  if (type == "uint8" || type == "int8") return 1;
  if (type == "uint16" || type == "int16") return 2;
  return 4;
}

namespace {

template <typename T>
void decodeAs(std::string_view bytes, size_t n, bool swap, std::vector<float>& out) {
  for (size_t i = 0; i < n; ++i) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, bytes.data() + i * sizeof(T), sizeof(T));
    if (swap)
      for (size_t k = 0; k < sizeof(T) / 2; ++k) std::swap(b[k], b[sizeof(T) - 1 - k]);
    T t;
    std::memcpy(&t, b, sizeof(T));
    out[i] = float(t);
  }
}

// The keys of a raw volume's JSON sidecar (RawSpec).
constexpr std::string_view kSidecarKeys[]{"dims", "type", "endian", "spacing_mm", "offset", "file", "labels"};

}  // namespace

RawSpec parseRawSidecar(std::string_view text, const std::string& source, const std::string& base_dir) {
  const cfg::Json j = cfg::parseObjectText(text, source);
  const cfg::Object o(j, source, "", kSidecarKeys);
  RawSpec s;
  const cfg::Json& dims = o.array("dims", 3, "an array of 3 positive integers");
  if (dims.size() != 3) o.fail("dims", "expected an array of 3 positive integers");
  for (size_t a = 0; a < 3; ++a) {
    const cfg::Json& e = dims[a];
    if (!e.is_number_integer() || e.get<int64_t>() < 1 || e.get<int64_t>() > 4096)
      throw InputError(source, "field 'dims[" + std::to_string(a) + "]': expected an integer in 1..4096");
    s.dims[int(a)] = int(e.get<int64_t>());
  }
  s.type = o.choice("type", {"uint8", "int8", "uint16", "int16", "int32", "float32"}, s.type);
  s.big_endian = o.choice("endian", {"little", "big"}, "little") == "big";
  if (o.has("spacing_mm")) {
    const std::vector<double> sp = o.numbers("spacing_mm", 3, 0.0, 1e4, "3 numbers");
    for (int a = 0; a < 3; ++a) {
      if (!(sp[size_t(a)] > 0.0) || !(sp[size_t(a)] < 1e4))
        throw InputError(source, "field 'spacing_mm[" + std::to_string(a) + "]': expected a positive number of mm");
      s.spacing_mm[a] = sp[size_t(a)];
    }
  }
  if (o.has("offset")) {
    if (!o.at("offset").is_number_unsigned()) o.fail("offset", "expected a non-negative integer");
    s.offset = o.at("offset").get<size_t>();
  }
  // Paths resolve in the sidecar's folder and may not leave it (--allow-outside-paths).
  if (o.has("file")) {
    const std::string f = o.requiredText("file");
    if (f.empty()) o.fail("file", "expected a file name");
    s.file = resolveInsidePath(f, base_dir, source, "file");
  } else {
    s.file = fs::path(source).replace_extension(".raw").string();
  }
  if (o.has("labels")) s.labels_file = resolveInsidePath(o.requiredText("labels"), base_dir, source, "labels");
  return s;
}

std::vector<float> decodeRaw(const RawSpec& spec, std::string_view bytes, const std::string& source) {
  const size_t n = size_t(spec.dims.x) * size_t(spec.dims.y) * size_t(spec.dims.z);
  const size_t need = n * spec.bytesPerVoxel();
  if (bytes.size() < spec.offset || bytes.size() - spec.offset < need)
    throw InputError(source, "holds " + std::to_string(bytes.size()) + " bytes, but offset " +
                                 std::to_string(spec.offset) + " + dims x type need " + std::to_string(spec.offset + need));
  bytes.remove_prefix(spec.offset);
  const bool swap = spec.big_endian != (std::endian::native == std::endian::big);
  std::vector<float> out(n);
  if (spec.type == "uint8") decodeAs<uint8_t>(bytes, n, false, out);
  else if (spec.type == "int8") decodeAs<int8_t>(bytes, n, false, out);
  else if (spec.type == "uint16") decodeAs<uint16_t>(bytes, n, swap, out);
  else if (spec.type == "int16") decodeAs<int16_t>(bytes, n, swap, out);
  else if (spec.type == "int32") decodeAs<int32_t>(bytes, n, swap, out);
  else decodeAs<float>(bytes, n, swap, out);
  return out;
}

Volume readRaw(const std::string& path, const IntensityWindow* window) {
  fs::path p(path);
  const std::string sidecar = p.extension() == ".json" ? path : fs::path(p).replace_extension(".json").string();
  const RawSpec spec = parseRawSidecar(readRegularFile(sidecar, "raw sidecar", kMaxConfigBytes), sidecar,
                                       p.parent_path().string());
  // What the sidecar makes us allocate: the file's bytes as read, the decoded values
  // (float), the windowed samples and the labels, checked before any is allocated.
  const uint64_t n = uint64_t(spec.dims.x) * uint64_t(spec.dims.y) * uint64_t(spec.dims.z);
  const uint64_t need = addSat(spec.offset, mulSat(n, spec.bytesPerVoxel()));
  checkMemory(sidecar, "a " + std::to_string(spec.dims.x) + "x" + std::to_string(spec.dims.y) + "x" +
                           std::to_string(spec.dims.z) + " " + spec.type + " volume",
              addSat(need, mulSat(n, spec.labels_file.empty() ? 5 : 6)));
  const std::vector<float> values =
      decodeRaw(spec, readRegularFilePrefix(spec.file, "raw voxel data", need), spec.file);
  Volume v;
  v.source = spec.file;
  v.dims = spec.dims;
  v.spacing_mm = spec.spacing_mm;
  v.voxel_to_world = glm::dmat4(1.0);
  for (int a = 0; a < 3; ++a) v.voxel_to_world[a][a] = v.spacing_mm[a];
  v.window = window ? *window : defaultWindow(values, spec.type != "float32");
  v.samples = applyWindow(values, v.window);
  if (!spec.labels_file.empty()) {
    const uint64_t held = regularFileSize(spec.labels_file, "raw label file");
    if (held != v.voxelCount())
      throw InputError(spec.labels_file, "label file holds " + std::to_string(held) + " bytes, expected " +
                                             std::to_string(v.voxelCount()) + " (one uint8 per voxel)");
    const std::string lb = readRegularFile(spec.labels_file, "raw label file", held);
    v.labels.assign(lb.begin(), lb.end());
  }
  validateVolume(v);
  return v;
}

}  // namespace microsim
