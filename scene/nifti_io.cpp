#include "scene/nifti_io.h"

#include <nifti2_io.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>

#include "scene/error.h"
#include "scene/input_limits.h"
#include "scene/volume_window.h"

namespace microsim {
namespace {

struct NimDeleter {
  void operator()(nifti_image* n) const noexcept { nifti_image_free(n); }
};
using NimPtr = std::unique_ptr<nifti_image, NimDeleter>;

constexpr int64_t kMaxEdge = 4096;
constexpr int64_t kMaxVoxels = int64_t{1} << 31;
constexpr uint64_t kMaxDeflateRatio = 1032;  // zlib's technical note: deflate's largest ratio

template <typename T>
void convert(const void* src, size_t n, float* dst) {
  const T* s = static_cast<const T*>(src);
  for (size_t i = 0; i < n; ++i) dst[i] = float(s[i]);
}

bool fileNonEmpty(const std::string& p) {
  std::error_code ec;
  return std::filesystem::file_size(p, ec) > 0 && !ec;
}

glm::dmat4 toGlm(const nifti_dmat44& m) {
  glm::dmat4 g(1.0);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) g[c][r] = m.m[r][c];  // glm is column-major
  return g;
}

template <typename T>
T field(const unsigned char* h, size_t off, bool swap) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, h + off, sizeof(T));
  if (swap)
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

// niftiio trusts header fields that the fuzzer shows it must not (a NIfTI-2 header
// with absurd dim[0] overflows its stack), so the fields it relies on are checked
// here first. Reads through zlib, which also takes uncompressed files.
void precheckHeader(const std::string& path) {
  (void)regularFileSize(path, "NIfTI file");  // zlib would block on a FIFO, read /dev/zero forever
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) throw InputError(path, "cannot open");
  unsigned char h[540] = {};
  const int got = gzread(f, h, sizeof(h));
  gzclose(f);
  if (got < 348) throw InputError(path, "truncated: a NIfTI header needs at least 348 bytes");
  const int32_t size_le = field<int32_t>(h, 0, false);
  const int32_t size_be = field<int32_t>(h, 0, true);
  int version = 0;
  bool swap = false;
  if (size_le == 348 || size_be == 348) { version = 1; swap = size_le != 348; }
  else if (size_le == 540 || size_be == 540) { version = 2; swap = size_le != 540; }
  else throw InputError(path, "field sizeof_hdr is " + std::to_string(size_le) + " (expected 348 or 540)");
  if (version == 2 && got < 540) throw InputError(path, "truncated: a NIfTI-2 header needs 540 bytes");
  int64_t dim[8];
  int datatype;
  for (int i = 0; i < 8; ++i)
    dim[i] = version == 1 ? field<int16_t>(h, 40 + 2 * size_t(i), swap) : field<int64_t>(h, 16 + 8 * size_t(i), swap);
  datatype = version == 1 ? field<int16_t>(h, 70, swap) : field<int16_t>(h, 12, swap);
  if (dim[0] < 1 || dim[0] > 7) throw InputError(path, "field dim[0] is " + std::to_string(dim[0]) + " (expected 1..7)");
  for (int i = 1; i <= dim[0]; ++i)
    if (dim[i] < 1 || dim[i] > kMaxEdge)
      throw InputError(path, "field dim[" + std::to_string(i) + "] is " + std::to_string(dim[i]) + " (expected 1.." +
                                 std::to_string(kMaxEdge) + ")");
  if (!nifti_is_valid_datatype(datatype)) throw InputError(path, "field datatype: unknown code " + std::to_string(datatype));
}

// niftiio allocates the whole image before it reads a byte of it, so a header that
// claims gigabytes in a file of a few kilobytes would be allocated in full. Refuse
// that first: the data file must hold every byte the header promises. A compressed
// file is read through (and discarded) up to its last promised byte.
void checkDataPresent(const std::string& path, const nifti_image& hdr) {
  const std::string data_file = hdr.iname ? hdr.iname : path;
  // Unsigned and saturating: a hostile vox_offset must not wrap the sum.
  const uint64_t offset = uint64_t(std::max<int64_t>(0, hdr.iname_offset));
  const uint64_t need = addSat(offset, mulSat(uint64_t(std::max<int64_t>(0, hdr.nvox)), uint64_t(std::max(0, hdr.nbyper))));
  const std::string cut = "voxel data is truncated: the header promises " + std::to_string(need) + " bytes";
  const uint64_t size = regularFileSize(data_file, "voxel data");
  if (nifti_is_gzfile(data_file.c_str())) {
    // Deflate expands at most 1032:1, so a file that would need more is refused
    // without inflating it; what is left is read through, never held.
    if (need > addSat(mulSat(size, kMaxDeflateRatio), 4096))
      throw InputError(data_file, cut + ", more than " + std::to_string(kMaxDeflateRatio) + " x its " +
                                      std::to_string(size) + " compressed bytes can hold");
    gzFile f = gzopen(data_file.c_str(), "rb");
    if (!f) throw InputError(data_file, "cannot open the voxel data");
    const bool whole = need == 0 || (gzseek(f, z_off_t(need - 1), SEEK_SET) == z_off_t(need - 1) && gzgetc(f) != -1);
    gzclose(f);
    if (!whole) throw InputError(data_file, cut);
    return;
  }
  if (size < need) throw InputError(data_file, cut + ", the file has " + std::to_string(size));
}

}  // namespace

NiftiScalars readNiftiScalars(const std::string& path) {
  nifti_set_debug_level(0);
  precheckHeader(path);
  // Header first, so that absurd sizes are refused before anything is allocated.
  NimPtr hdr(nifti_image_read(path.c_str(), 0));
  if (!hdr) throw InputError(path, "not a readable NIfTI-1/NIfTI-2 file (bad header, or missing)");
  if (hdr->ndim < 1 || hdr->ndim > 4)
    throw InputError(path, "field dim[0]: " + std::to_string(hdr->ndim) + " dimensions (expected 3 or 4)");
  const int64_t d[4] = {hdr->nx, hdr->ny, hdr->nz, hdr->ndim >= 4 ? hdr->nt : 1};
  for (int a = 0; a < 4; ++a)
    if (d[a] < 1 || d[a] > kMaxEdge)
      throw InputError(path, "field dim[" + std::to_string(a + 1) + "]: " + std::to_string(d[a]) + " is out of range 1.." +
                                 std::to_string(kMaxEdge));
  if (d[0] * d[1] * d[2] * d[3] > kMaxVoxels) throw InputError(path, "field dim: more than 2^31 voxels");
  const int dt = hdr->datatype;
  switch (dt) {
    case DT_UINT8: case DT_INT8: case DT_INT16: case DT_UINT16: case DT_INT32: case DT_UINT32:
    case DT_FLOAT32: case DT_FLOAT64: break;
    default: throw InputError(path, "field datatype: code " + std::to_string(dt) + " is not supported (use uint8, int16, uint16, int32, float32)");
  }
  const double sx = hdr->dx, sy = hdr->dy, sz = hdr->dz;
  if (!(std::abs(sx) > 0) || !(std::abs(sy) > 0) || !(std::abs(sz) > 0) || !std::isfinite(sx * sy * sz))
    throw InputError(path, "field pixdim: voxel spacing must be finite and non-zero");
  // niftiio's buffer, the values as float, the windowed samples and labels beside them.
  checkMemory(path, "a " + std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]) + "x" +
                        std::to_string(d[3]) + " image of " + std::to_string(hdr->nbyper) + "-byte voxels",
              mulSat(uint64_t(d[0] * d[1] * d[2] * d[3]), uint64_t(hdr->nbyper) + 6));
  checkDataPresent(path, *hdr);
  if (nifti_image_load(hdr.get()) != 0 || hdr->data == nullptr)
    throw InputError(path, "voxel data is truncated or unreadable");

  NiftiScalars out;
  out.dims = glm::ivec3(int(d[0]), int(d[1]), int(d[2]));
  out.frames = int(d[3]);
  out.frame_seconds = hdr->ndim >= 4 ? hdr->dt * (hdr->time_units == NIFTI_UNITS_MSEC ? 1e-3 : hdr->time_units == NIFTI_UNITS_USEC ? 1e-6 : 1.0) : 0.0;
  out.spacing_mm = glm::dvec3(std::abs(sx), std::abs(sy), std::abs(sz));
  if (hdr->xyz_units == NIFTI_UNITS_METER) out.spacing_mm *= 1000.0;
  if (hdr->xyz_units == NIFTI_UNITS_MICRON) out.spacing_mm *= 0.001;
  if (hdr->sform_code > 0) out.voxel_to_world = toGlm(hdr->sto_xyz);
  else if (hdr->qform_code > 0) out.voxel_to_world = toGlm(hdr->qto_xyz);
  else {
    out.voxel_to_world = glm::dmat4(1.0);
    for (int a = 0; a < 3; ++a) out.voxel_to_world[a][a] = out.spacing_mm[a];
  }
  const size_t n = size_t(d[0] * d[1] * d[2] * d[3]);
  if (size_t(hdr->nvox) < n) throw InputError(path, "voxel count is smaller than the dimensions say");
  out.values.resize(n);
  float* v = out.values.data();
  switch (dt) {
    case DT_UINT8: convert<uint8_t>(hdr->data, n, v); break;
    case DT_INT8: convert<int8_t>(hdr->data, n, v); break;
    case DT_INT16: convert<int16_t>(hdr->data, n, v); break;
    case DT_UINT16: convert<uint16_t>(hdr->data, n, v); break;
    case DT_INT32: convert<int32_t>(hdr->data, n, v); break;
    case DT_UINT32: convert<uint32_t>(hdr->data, n, v); break;
    case DT_FLOAT32: convert<float>(hdr->data, n, v); break;
    case DT_FLOAT64: convert<double>(hdr->data, n, v); break;
  }
  double slope = hdr->scl_slope, inter = hdr->scl_inter;
  const bool scaled = std::isfinite(slope) && slope != 0.0 && !(slope == 1.0 && inter == 0.0);
  if (!std::isfinite(inter)) inter = 0.0;
  if (scaled)
    for (size_t i = 0; i < n; ++i) v[i] = float(v[i] * slope + inter);
  const bool int_type = dt != DT_FLOAT32 && dt != DT_FLOAT64;
  out.integral = int_type && (!scaled || (slope == std::round(slope) && inter == std::round(inter)));
  return out;
}

Volume readNifti(const std::string& path, const IntensityWindow* window) {
  NiftiScalars s = readNiftiScalars(path);
  if (s.frames != 1)
    throw InputError(path, "has " + std::to_string(s.frames) + " time frames; use encode4d for 4D scans");
  Volume v;
  v.source = path;
  v.dims = s.dims;
  v.spacing_mm = s.spacing_mm;
  v.voxel_to_world = s.voxel_to_world;
  v.window = window ? *window : defaultWindow(s.values, s.integral);
  v.samples = applyWindow(s.values, v.window);
  validateVolume(v);
  return v;
}

std::vector<uint8_t> readNiftiLabels(const std::string& path, glm::ivec3 expect_dims) {
  NiftiScalars s = readNiftiScalars(path);
  if (s.frames != 1 || s.dims != expect_dims)
    throw InputError(path, "label volume is " + std::to_string(s.dims.x) + "x" + std::to_string(s.dims.y) + "x" +
                               std::to_string(s.dims.z) + ", but the intensities are " + std::to_string(expect_dims.x) +
                               "x" + std::to_string(expect_dims.y) + "x" + std::to_string(expect_dims.z));
  std::vector<uint8_t> labels(s.values.size());
  for (size_t i = 0; i < s.values.size(); ++i) {
    const float f = s.values[i];
    if (!(f >= 0.0f && f <= 255.0f) || f != std::floor(f))
      throw InputError(path, "label value " + std::to_string(f) + " at voxel " + std::to_string(i) +
                                 " is not an integer in 0..255");
    labels[i] = uint8_t(f);
  }
  return labels;
}

void writeNifti(const std::string& path, const Volume& v) {
  nifti_set_debug_level(0);
  const int64_t dims[8] = {3, v.dims.x, v.dims.y, v.dims.z, 1, 1, 1, 1};
  NimPtr nim(nifti_make_new_nim(dims, DT_UINT8, 0));
  if (!nim) throw std::runtime_error(path + ": cannot create NIfTI image");
  nim->dx = nim->pixdim[1] = v.spacing_mm.x;
  nim->dy = nim->pixdim[2] = v.spacing_mm.y;
  nim->dz = nim->pixdim[3] = v.spacing_mm.z;
  nim->xyz_units = NIFTI_UNITS_MM;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) nim->sto_xyz.m[r][c] = v.voxel_to_world[c][r];
  nim->sform_code = NIFTI_XFORM_SCANNER_ANAT;
  nim->qform_code = NIFTI_XFORM_SCANNER_ANAT;
  nifti_dmat44_to_quatern(nim->sto_xyz, &nim->quatern_b, &nim->quatern_c, &nim->quatern_d, &nim->qoffset_x,
                          &nim->qoffset_y, &nim->qoffset_z, nullptr, nullptr, nullptr, &nim->qfac);
  nim->qto_xyz = nifti_quatern_to_dmat44(nim->quatern_b, nim->quatern_c, nim->quatern_d, nim->qoffset_x,
                                         nim->qoffset_y, nim->qoffset_z, nim->dx, nim->dy, nim->dz, nim->qfac);
  nim->sto_ijk = nifti_dmat44_inverse(nim->sto_xyz);
  nim->qto_ijk = nifti_dmat44_inverse(nim->qto_xyz);
  nim->nifti_type = NIFTI_FTYPE_NIFTI1_1;
  if (nifti_set_filenames(nim.get(), path.c_str(), 0, 1) != 0)
    throw std::runtime_error(path + ": not a NIfTI file name (use .nii or .nii.gz)");
  // nifti_image_free releases data: hand it a malloc'ed copy.
  nim->data = std::malloc(v.samples.size());
  if (!nim->data) throw std::bad_alloc();
  std::memcpy(nim->data, v.samples.data(), v.samples.size());
  std::error_code ec;
  std::filesystem::remove(path, ec);
  nifti_image_write(nim.get());
  if (!fileNonEmpty(path)) throw std::runtime_error(path + ": writing the NIfTI file failed");
}

}  // namespace microsim
