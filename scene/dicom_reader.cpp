#include "scene/dicom_reader.h"

#include <gdcmIPPSorter.h>
#include <gdcmImage.h>
#include <gdcmImageReader.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <vector>

#include "scene/error.h"
#include "scene/input_limits.h"
#include "scene/isolated_read.h"
#include "scene/volume_window.h"

namespace microsim {
namespace {

struct Slices {
  glm::ivec3 dims{0};
  glm::dvec3 spacing{1.0};
  glm::dvec3 origin{0.0};
  glm::dvec3 row{1, 0, 0}, col{0, 1, 0};
  bool integral = true;
  std::vector<float> values;
};

template <typename T>
void append(const std::vector<char>& buf, double slope, double inter, std::vector<float>& out) {
  const size_t n = buf.size() / sizeof(T);
  const size_t base = out.size();
  out.resize(base + n);
  for (size_t i = 0; i < n; ++i) {
    T t;
    std::memcpy(&t, buf.data() + i * sizeof(T), sizeof(T));
    out[base + i] = float(double(t) * slope + inter);
  }
}

// Appends every frame of one file; returns its in-plane size and frame count.
// What a series may make us hold: the values (float) and the windowed samples and
// labels for every voxel, and one file's decoded pixel buffer at a time.
constexpr uint64_t kBytesPerVoxel = 4 + 1 + 1;
constexpr size_t kMaxSlices = 4096;

// `planned` is the whole series' voxels as far as it is known (this file's, or the first
// slice's plane times the slice count), checked against the budget before reading.
glm::ivec3 readFile(const std::string& file, Slices& s, bool first, uint64_t slices) {
  // GDCM reads the whole file into memory, and would block on a FIFO.
  checkMemory(file, "the DICOM file", regularFileSize(file, "DICOM file"));
  gdcm::ImageReader reader;
  reader.SetFileName(file.c_str());
  if (!reader.Read()) throw InputError(file, "not a readable DICOM image");
  const gdcm::Image& img = reader.GetImage();
  const unsigned ndim = img.GetNumberOfDimensions();
  const unsigned* d = img.GetDimensions();
  const glm::ivec3 dims{int(d[0]), int(d[1]), ndim >= 3 ? int(d[2]) : 1};
  if (dims.x < 1 || dims.y < 1 || dims.z < 1 || dims.x > 4096 || dims.y > 4096 || dims.z > 4096)
    throw InputError(file, "field Rows/Columns/NumberOfFrames out of range");
  const gdcm::PixelFormat pf = img.GetPixelFormat();
  if (pf.GetSamplesPerPixel() != 1) throw InputError(file, "field SamplesPerPixel: only greyscale images are supported");
  // The product of the axes, not each alone, is what gets allocated: check it, for the
  // whole series, and that the decoded buffer is the size the axes say, before either.
  const uint64_t voxels = mulSat(uint64_t(dims.x) * uint64_t(dims.y) * uint64_t(dims.z), slices);
  const uint64_t bytes_pp = std::max<uint64_t>(1, pf.GetPixelSize());
  checkMemory(file, "a series of " + std::to_string(voxels) + " voxels",
              addSat(mulSat(voxels, kBytesPerVoxel), mulSat(uint64_t(dims.x) * uint64_t(dims.y) * uint64_t(dims.z), bytes_pp)));
  const uint64_t buffer = img.GetBufferLength();
  if (buffer != uint64_t(dims.x) * uint64_t(dims.y) * uint64_t(dims.z) * bytes_pp)
    throw InputError(file, "the pixel buffer is " + std::to_string(buffer) + " bytes, not Rows x Columns x Frames x " +
                               std::to_string(bytes_pp) + " = " +
                               std::to_string(uint64_t(dims.x) * uint64_t(dims.y) * uint64_t(dims.z) * bytes_pp));
  std::vector<char> buf(buffer);
  if (buf.empty() || !img.GetBuffer(buf.data())) throw InputError(file, "pixel data cannot be decoded");
  const double slope = img.GetSlope(), inter = img.GetIntercept();
  if (slope != std::round(slope) || inter != std::round(inter)) s.integral = false;
  const size_t before = s.values.size();
  switch (pf.GetScalarType()) {
    case gdcm::PixelFormat::UINT8: append<uint8_t>(buf, slope, inter, s.values); break;
    case gdcm::PixelFormat::INT8: append<int8_t>(buf, slope, inter, s.values); break;
    case gdcm::PixelFormat::UINT16: append<uint16_t>(buf, slope, inter, s.values); break;
    case gdcm::PixelFormat::INT16: append<int16_t>(buf, slope, inter, s.values); break;
    case gdcm::PixelFormat::UINT32: append<uint32_t>(buf, slope, inter, s.values); break;
    case gdcm::PixelFormat::INT32: append<int32_t>(buf, slope, inter, s.values); break;
    case gdcm::PixelFormat::FLOAT32: append<float>(buf, slope, inter, s.values); s.integral = false; break;
    default: throw InputError(file, "field BitsAllocated/PixelRepresentation: pixel type not supported");
  }
  if (s.values.size() - before != size_t(dims.x) * size_t(dims.y) * size_t(dims.z))
    throw InputError(file, "pixel data length does not match Rows x Columns x Frames");
  if (first) {
    const double* sp = img.GetSpacing();
    const double* o = img.GetOrigin();
    const double* dc = img.GetDirectionCosines();
    s.spacing = glm::dvec3(sp[0], sp[1], ndim >= 3 ? sp[2] : 1.0);
    s.origin = glm::dvec3(o[0], o[1], o[2]);
    s.row = glm::dvec3(dc[0], dc[1], dc[2]);
    s.col = glm::dvec3(dc[3], dc[4], dc[5]);
  }
  return dims;
}

}  // namespace

Volume readDicomInThisProcess(const std::string& path, const IntensityWindow* window) {
  Slices s;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    // The folder's files, not its subfolders. Listed here rather than by gdcm::Directory,
    // which stops listing, without an error, at the first FIFO or device it meets.
    std::vector<std::string> files;
    for (const auto& e : std::filesystem::directory_iterator(path, ec)) {
      if (e.is_directory(ec)) continue;
      if (files.size() == kMaxSlices)
        throw InputError(path, "folder holds more than the " + std::to_string(kMaxSlices) + " slices a series may have");
      files.push_back(e.path().string());
    }
    if (ec) throw InputError(path, "cannot list the folder: " + ec.message());
    if (files.empty()) throw InputError(path, "folder holds no files");
    std::sort(files.begin(), files.end());
    // The sorter reads every file's header: each must be a regular file first.
    for (const std::string& f : files) checkMemory(f, "the DICOM file", regularFileSize(f, "DICOM file"));
    gdcm::IPPSorter sorter;
    sorter.SetComputeZSpacing(true);
    sorter.SetZSpacingTolerance(1e-3);
    if (!sorter.Sort(files) || sorter.GetFilenames().empty())
      throw InputError(path, "slices cannot be sorted by Image Position Patient (not one series, or positions missing)");
    const std::vector<std::string>& sorted = sorter.GetFilenames();
    glm::ivec3 plane{0};
    for (size_t i = 0; i < sorted.size(); ++i) {
      const glm::ivec3 d = readFile(sorted[i], s, i == 0, sorted.size());
      if (d.z != 1) throw InputError(sorted[i], "multi-frame file inside a slice series");
      if (i == 0) plane = d;
      else if (d.x != plane.x || d.y != plane.y)
        throw InputError(sorted[i], "slice size differs from the first slice of the series");
    }
    s.dims = glm::ivec3(plane.x, plane.y, int(sorted.size()));
    const double dz = sorter.GetZSpacing();
    s.spacing.z = sorted.size() > 1 && dz > 0 ? dz : s.spacing.z;
  } else {
    s.dims = readFile(path, s, true, 1);
  }
  Volume v;
  v.source = path;
  v.dims = s.dims;
  v.spacing_mm = glm::abs(s.spacing);
  const glm::dvec3 normal = glm::cross(s.row, s.col);
  v.voxel_to_world = glm::dmat4(glm::dvec4(s.row * v.spacing_mm.x, 0), glm::dvec4(s.col * v.spacing_mm.y, 0),
                                glm::dvec4(normal * v.spacing_mm.z, 0), glm::dvec4(s.origin, 1));
  v.window = window ? *window : defaultWindow(s.values, s.integral);
  v.samples = applyWindow(s.values, v.window);
  validateVolume(v);
  return v;
}

Volume readDicom(const std::string& path, const IntensityWindow* window, int limit_s) {
  const std::string b = readIsolated(path, "GDCM", "a corrupt DICOM file", limit_s, [&] {
    const Volume v = readDicomInThisProcess(path, window);
    WireOut o;
    o.pod(v.dims);
    o.pod(v.spacing_mm);
    o.pod(v.voxel_to_world);
    o.pod(v.window.lo);
    o.pod(v.window.hi);
    o.rows(v.samples);
    return std::move(o.b);
  });
  WireIn in{b, path};
  Volume v;
  v.source = path;
  v.dims = in.pod<glm::ivec3>();
  v.spacing_mm = in.pod<glm::dvec3>();
  v.voxel_to_world = in.pod<glm::dmat4>();
  v.window.lo = in.pod<double>();
  v.window.hi = in.pod<double>();
  v.samples = in.rows<uint8_t>();
  validateVolume(v);
  return v;
}

}  // namespace microsim
