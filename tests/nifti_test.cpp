#include <gtest/gtest.h>
#include <nifti2_io.h>
#include <zlib.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "scene/error.h"
#include "scene/nifti_io.h"
#include "tests/hostile_files.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

const std::string kData = MICROSIM_NIBABEL_DATA;

// Writes a 4x3x2 ramp (value = index * step) with niftiio in the given type and format.
template <typename T>
void writeRamp(const std::string& path, int datatype, int ftype, double slope = 0.0, double inter = 0.0, T step = T(1)) {
  const int64_t dims[8] = {3, 4, 3, 2, 1, 1, 1, 1};
  nifti_image* nim = nifti_make_new_nim(dims, datatype, 1);
  ASSERT_NE(nim, nullptr);
  nim->dx = nim->pixdim[1] = 0.5;
  nim->dy = nim->pixdim[2] = 0.75;
  nim->dz = nim->pixdim[3] = 2.0;
  nim->scl_slope = slope;
  nim->scl_inter = inter;
  nim->nifti_type = ftype;
  T* d = static_cast<T*>(nim->data);
  for (int i = 0; i < 24; ++i) d[i] = T(i) * step;
  ASSERT_EQ(nifti_set_filenames(nim, path.c_str(), 0, 1), 0);
  nifti_image_write(nim);
  nifti_image_free(nim);
}

TEST(Nifti, ReadsTheRealHeadScanBitExactly) {
  MICROSIM_REQUIRE_FILE(MICROSIM_CH2);
  const Volume v = readNifti(MICROSIM_CH2);
  EXPECT_EQ(v.dims, glm::ivec3(181, 217, 181));
  EXPECT_EQ(v.spacing_mm, glm::dvec3(1.0));
  EXPECT_TRUE(v.window.identity());  // uint8 input keeps its values
  EXPECT_DOUBLE_EQ(v.voxel_to_world[3][0], -90.0);
  EXPECT_DOUBLE_EQ(v.voxel_to_world[3][1], -125.0);
  const NiftiScalars raw = readNiftiScalars(MICROSIM_CH2);
  for (size_t i = 0; i < v.samples.size(); i += 997) ASSERT_EQ(float(v.samples[i]), raw.values[i]);
}

TEST(Nifti, ReadsBigEndianInt16) {
  MICROSIM_REQUIRE_FILE(kData + "/anatomical.nii");
  const NiftiScalars s = readNiftiScalars(kData + "/anatomical.nii");
  EXPECT_EQ(s.dims, glm::ivec3(33, 41, 25));
  EXPECT_TRUE(s.integral);
  float mn = 1e9f, mx = -1e9f;
  for (float f : s.values) { mn = std::min(mn, f); mx = std::max(mx, f); }
  EXPECT_EQ(mn, -610.0f);  // as nibabel reads it
  EXPECT_EQ(mx, 30393.0f);
  const Volume v = readNifti(kData + "/anatomical.nii");
  EXPECT_DOUBLE_EQ(v.window.lo, -610.0);
  EXPECT_DOUBLE_EQ(v.window.hi, 30393.0);
}

TEST(Nifti, ReadsBigEndianFloat32) {
  MICROSIM_REQUIRE_FILE(kData + "/reoriented_anat_moved.nii");
  const NiftiScalars s = readNiftiScalars(kData + "/reoriented_anat_moved.nii");
  EXPECT_EQ(s.dims, glm::ivec3(21, 26, 22));
  EXPECT_FALSE(s.integral);
  EXPECT_EQ(s.spacing_mm, glm::dvec3(4.0));
  float mx = 0;
  for (float f : s.values) mx = std::max(mx, f);
  EXPECT_NEAR(mx, 21199.936f, 0.01f);
}

TEST(Nifti, KeepsAnisotropicSpacing) {
  MICROSIM_REQUIRE_FILE(kData + "/standard.nii.gz");
  const Volume v = readNifti(kData + "/standard.nii.gz");
  EXPECT_EQ(v.dims, glm::ivec3(4, 5, 7));
  EXPECT_EQ(v.spacing_mm, glm::dvec3(1.0, 3.0, 2.0));
  EXPECT_EQ(v.extentMm(), glm::dvec3(4.0, 15.0, 14.0));
}

TEST(Nifti, ReadsNifti2AndFourDimensions) {
  MICROSIM_REQUIRE_FILE(kData + "/example_nifti2.nii.gz");
  const NiftiScalars s = readNiftiScalars(kData + "/example_nifti2.nii.gz");
  EXPECT_EQ(s.dims, glm::ivec3(32, 20, 12));
  EXPECT_EQ(s.frames, 2);
  EXPECT_EQ(s.values.size(), size_t(32 * 20 * 12 * 2));
  EXPECT_THROW(readNifti(kData + "/example_nifti2.nii.gz"), InputError);  // 4D needs encode4d
}

TEST(Nifti, AppliesSclSlopeAndInter) {
  MICROSIM_REQUIRE_FILE(kData + "/functional.nii");
  const NiftiScalars s = readNiftiScalars(kData + "/functional.nii");
  EXPECT_EQ(s.frames, 20);
  EXPECT_FALSE(s.integral);  // fractional slope
  test::TempDir dir;
  writeRamp<int16_t>(dir.file("scaled.nii"), DT_INT16, NIFTI_FTYPE_NIFTI1_1, 2.0, -3.0);
  const NiftiScalars r = readNiftiScalars(dir.file("scaled.nii"));
  for (int i = 0; i < 24; ++i) EXPECT_EQ(r.values[size_t(i)], float(i * 2 - 3));
  EXPECT_TRUE(r.integral);
}

TEST(Nifti, ReadsEveryStoredType) {
  test::TempDir dir;
  writeRamp<uint8_t>(dir.file("u8.nii"), DT_UINT8, NIFTI_FTYPE_NIFTI1_1);
  writeRamp<int16_t>(dir.file("i16.nii.gz"), DT_INT16, NIFTI_FTYPE_NIFTI1_1, 0, 0, -1000);
  writeRamp<uint16_t>(dir.file("u16.nii"), DT_UINT16, NIFTI_FTYPE_NIFTI2_1, 0, 0, 2000);
  writeRamp<int32_t>(dir.file("i32.nii"), DT_INT32, NIFTI_FTYPE_NIFTI1_1, 0, 0, 100000);
  writeRamp<float>(dir.file("f32.nii"), DT_FLOAT32, NIFTI_FTYPE_NIFTI2_1, 0, 0, 0.25f);
  EXPECT_EQ(readNiftiScalars(dir.file("u8.nii")).values[23], 23.0f);
  EXPECT_EQ(readNiftiScalars(dir.file("i16.nii.gz")).values[23], -23000.0f);
  EXPECT_EQ(readNiftiScalars(dir.file("u16.nii")).values[23], 46000.0f);
  EXPECT_EQ(readNiftiScalars(dir.file("i32.nii")).values[23], 2300000.0f);
  EXPECT_EQ(readNiftiScalars(dir.file("f32.nii")).values[23], 5.75f);
  // Windowing maps each file's range onto 0..255.
  const Volume v = readNifti(dir.file("u16.nii"));
  EXPECT_EQ(v.samples[0], 0);
  EXPECT_EQ(v.samples[23], 255);
  EXPECT_EQ(v.spacing_mm, glm::dvec3(0.5, 0.75, 2.0));
}

TEST(Nifti, WritesWhatItReads) {
  MICROSIM_REQUIRE_FILE(MICROSIM_CH2);
  test::TempDir dir;
  const Volume v = readNifti(MICROSIM_CH2);
  writeNifti(dir.file("copy.nii.gz"), v);
  const Volume w = readNifti(dir.file("copy.nii.gz"));
  EXPECT_EQ(w.dims, v.dims);
  EXPECT_EQ(w.samples, v.samples);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(w.voxel_to_world[c][r], v.voxel_to_world[c][r], 1e-6);
}

TEST(Nifti, RefusesBadFilesNamingThem) {
  test::TempDir dir;
  const std::string bad = dir.file("garbage.nii");
  std::ofstream(bad) << "this is not a NIfTI header at all, but it is long enough to be read as one............"
                        "................................................................................"
                        "................................................................................"
                        "................................................................................";
  try {
    readNifti(bad);
    FAIL() << "garbage accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("garbage.nii"), std::string::npos);
  }
  EXPECT_THROW(readNifti(dir.file("missing.nii")), InputError);
  // A valid header with its data cut off.
  writeRamp<int16_t>(dir.file("full.nii"), DT_INT16, NIFTI_FTYPE_NIFTI1_1);
  std::filesystem::resize_file(dir.file("full.nii"), 352 + 10);
  EXPECT_THROW(readNifti(dir.file("full.nii")), InputError);
}

// Rewrites dim[1..3] of a NIfTI-1 file, compressed or not, through zlib.
void claimDims(const std::string& path, int16_t x, int16_t y, int16_t z) {
  std::vector<char> bytes;
  gzFile in = gzopen(path.c_str(), "rb");
  ASSERT_NE(in, nullptr);
  char buf[4096];
  for (int n; (n = gzread(in, buf, sizeof(buf))) > 0;) bytes.insert(bytes.end(), buf, buf + n);
  gzclose(in);
  const int16_t d[3] = {x, y, z};
  std::memcpy(bytes.data() + 42, d, sizeof(d));
  const bool gz = path.ends_with(".gz");
  gzFile out = gzopen(path.c_str(), gz ? "wb" : "wbT");
  ASSERT_NE(out, nullptr);
  gzwrite(out, bytes.data(), unsigned(bytes.size()));
  gzclose(out);
}

TEST(Nifti, RefusesAHeaderThatPromisesMoreDataThanTheFileHolds) {
  // The fuzzer found this: 3.2 GB promised by a file of a few hundred bytes made
  // niftiio allocate it all before reading. It is refused before any allocation, by
  // what the file holds even where the memory budget would allow it.
  test::TempDir dir;
  const test::ScopedMemoryBudget roomy(uint64_t(1) << 40);
  for (const char* name : {"huge.nii", "huge.nii.gz"}) {
    const std::string path = dir.file(name);
    writeRamp<int16_t>(path, DT_INT16, NIFTI_FTYPE_NIFTI1_1);
    claimDims(path, 4096, 4096, 100);
    try {
      readNifti(path);
      FAIL() << name << " accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(name), std::string::npos) << what;
      EXPECT_NE(what.find("promises 3355443552 bytes"), std::string::npos) << what;
    }
  }
}

TEST(Nifti, AHostileVoxOffsetCannotWrapTheSizeCheck) {
  // NIfTI-2's vox_offset is a signed 64-bit field: offset + nvox * nbyper overflowed
  // (UBSan) and a wrapped sum could pass the check. It is refused as truncated.
  test::TempDir dir;
  const std::string path = dir.file("offset.nii");
  test::writeNifti2(path, 544);
  ASSERT_EQ(readNiftiScalars(path).dims, glm::ivec3(4, 3, 2));  // the header as made reads
  test::writeNifti2(path, INT64_MAX - 8);
  try {
    readNifti(path);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("offset.nii"), std::string::npos) << what;
  }
}

TEST(Nifti, AGzipBombIsRefusedByTheBudgetBeforeItIsInflated) {
  // 32 MiB of zeros packs into about 32 kB: the header's promise is within deflate's
  // ratio, so only the memory budget (here 64 MiB, against the 7 bytes a voxel costs
  // when read) refuses it, and before a byte of it is inflated.
  test::TempDir dir;
  const std::string path = dir.file("bomb.nii.gz");
  test::writeNiftiGzipBomb(path, 256, 256, 512);
  EXPECT_LT(std::filesystem::file_size(path), 1u << 20);
  const test::ScopedMemoryBudget budget(uint64_t(64) << 20);
  try {
    readNifti(path);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bomb.nii.gz: a 256x256x512x1 image of 1-byte voxels needs 224 MiB"), std::string::npos) << what;
  }
  // With the room, the same file reads: the check is the budget, not the file.
  const test::ScopedMemoryBudget roomy(uint64_t(1) << 30);
  EXPECT_EQ(readNifti(path).dims, glm::ivec3(256, 256, 512));
}

}  // namespace
}  // namespace microsim
