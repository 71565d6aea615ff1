#include <gdcmAttribute.h>
#include <gdcmImageWriter.h>
#include <gdcmUIDGenerator.h>
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include "scene/dicom_reader.h"
#include "scene/error.h"
#include "tests/hostile_files.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

// Writes slice z of an 8x6xN series with GDCM: value = 10 * z + x, at z * 2.5 mm.
void writeSlice(const std::string& path, int z, double slope) {
  gdcm::ImageWriter w;
  gdcm::Image& img = w.GetImage();
  img.SetNumberOfDimensions(2);
  img.SetDimension(0, 8);
  img.SetDimension(1, 6);
  img.SetPixelFormat(gdcm::PixelFormat::INT16);
  img.SetPhotometricInterpretation(gdcm::PhotometricInterpretation::MONOCHROME2);
  img.SetSpacing(0, 0.8);
  img.SetSpacing(1, 0.9);
  img.SetOrigin(0, -10.0);
  img.SetOrigin(1, 20.0);
  img.SetOrigin(2, 2.5 * z);
  img.SetSlope(slope);
  img.SetIntercept(0.0);
  std::vector<int16_t> px(48);
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 8; ++x) px[size_t(y * 8 + x)] = int16_t(10 * z + x);
  gdcm::DataElement pixeldata(gdcm::Tag(0x7fe0, 0x0010));
  pixeldata.SetByteValue(reinterpret_cast<const char*>(px.data()), uint32_t(px.size() * 2));
  img.SetDataElement(pixeldata);
  gdcm::DataSet& ds = w.GetFile().GetDataSet();
  gdcm::UIDGenerator uid;
  // CT Image Storage carries Rescale Slope/Intercept (the MR IOD has no Modality LUT).
  gdcm::Attribute<0x0008, 0x0016> sop_class = {"1.2.840.10008.5.1.4.1.1.2"};
  ds.Replace(sop_class.GetAsDataElement());
  w.SetFileName(path.c_str());
  ASSERT_TRUE(w.Write());
}

TEST(Dicom, SortsASeriesByPositionNotByName) {
  test::TempDir dir;
  // Names in reverse order of position: the reader must sort by Image Position Patient.
  for (int z = 0; z < 5; ++z) writeSlice(dir.file("slice_" + std::to_string(9 - z) + ".dcm"), z, 1.0);
  const Volume v = readDicom(dir.path().string());
  ASSERT_EQ(v.dims, glm::ivec3(8, 6, 5));
  EXPECT_NEAR(v.spacing_mm.x, 0.8, 1e-6);
  EXPECT_NEAR(v.spacing_mm.y, 0.9, 1e-6);
  EXPECT_NEAR(v.spacing_mm.z, 2.5, 1e-6);
  // Integer values 0..47 fit in 0..255: identity window.
  for (int z = 0; z < 5; ++z) EXPECT_EQ(v.samples[v.index(3, 2, z)], 10 * z + 3);
  EXPECT_NEAR(v.voxel_to_world[3][2], 0.0, 1e-6);
}

TEST(Dicom, AppliesRescaleSlope) {
  test::TempDir dir;
  for (int z = 0; z < 4; ++z) writeSlice(dir.file("s" + std::to_string(z) + ".dcm"), z, 3.0);
  const Volume v = readDicom(dir.path().string());
  // Values 3 * (10z + x): max 3 * 27 = 81, still identity.
  EXPECT_EQ(v.samples[v.index(7, 0, 2)], 81);
}

TEST(Dicom, ReadsARealScannerFile) {
  const std::string f = std::string(MICROSIM_NIBABEL_DICOM) + "/0.dcm";
  MICROSIM_REQUIRE_FILE(f);
  const Volume v = readDicom(f);
  EXPECT_GT(v.dims.x, 1);
  EXPECT_GT(v.dims.y, 1);
  EXPECT_EQ(v.samples.size(), v.voxelCount());
}

TEST(Dicom, RefusesFoldersThatAreNotASeries) {
  test::TempDir dir;
  EXPECT_THROW(readDicom(dir.path().string()), InputError);
  std::ofstream(dir.file("junk.dcm")) << "not dicom";
  EXPECT_THROW(readDicom(dir.path().string()), InputError);
}

std::string refusal(const std::string& path) {
  try {
    readDicom(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(Dicom, TheProductOfTheAxesIsCheckedBeforeThePixelsAreAllocated) {
  // Each axis is within 4096, but 4096 x 4096 x 4096 frames would be 128 GiB of int16
  // (and four times that as float) from a file of a few hundred bytes.
  test::TempDir dir;
  const std::string path = dir.file("frames.dcm");
  test::writeDicomClaiming(path, 4096, 4096, 4096);
  ASSERT_LT(std::filesystem::file_size(path), 4096u);
  std::string what = refusal(path);
  EXPECT_NE(what.find("frames.dcm: a series of 68719476736 voxels needs"), std::string::npos) << what;
  EXPECT_NE(what.find("memory budget"), std::string::npos) << what;
  // Within a huge budget, the buffer the axes call for is not what the file decodes to.
  const test::ScopedMemoryBudget roomy(uint64_t(1) << 50);
  what = refusal(path);
  EXPECT_NE(what.find("frames.dcm"), std::string::npos) << what;
  EXPECT_EQ(what.find("memory budget"), std::string::npos) << what;
}

TEST(Dicom, AFileThatMakesGdcmAbortIsRefusedAndTheReaderGoesOn) {
  // Found by fuzz_dicom within 24 runs: a damaged file meta header trips an assertion
  // Debian's GDCM keeps ("Should not happen"), which aborted the whole program.
  const std::string f = std::string(MICROSIM_SOURCE_DIR) + "/tests/fuzz/corpus/dicom/gdcm_asserts.dcm";
  // With room it aborts in GDCM (signal 6); under a smaller budget the child's capped
  // address space fails GDCM's allocation first. Refused either way, by name.
  std::string what = refusal(f);
  EXPECT_NE(what.find("gdcm_asserts.dcm: "), std::string::npos) << what;
  EXPECT_NE(what, "accepted");
  {
    const test::ScopedMemoryBudget small(uint64_t(256) << 20);
    what = refusal(f);
    EXPECT_NE(what.find("gdcm_asserts.dcm: "), std::string::npos) << what;
  }
  test::TempDir dir;
  for (int z = 0; z < 2; ++z) writeSlice(dir.file("s" + std::to_string(z) + ".dcm"), z, 1.0);
  EXPECT_EQ(readDicom(dir.path().string()).dims, glm::ivec3(8, 6, 2));
}

TEST(Dicom, AFoldersSlicesAreBoundedAndEachMustBeARegularFile) {
  test::TempDir dir;
  for (int z = 0; z < 3; ++z) writeSlice(dir.file("s" + std::to_string(z) + ".dcm"), z, 1.0);
  // A FIFO would block whatever opens it (and GDCM's folder listing stopped at it, so
  // the series came out a slice short without a word): it is refused, by name.
  ASSERT_EQ(::mkfifo(dir.file("s3.dcm").c_str(), 0600), 0);
  std::string what = refusal(dir.path().string());
  EXPECT_NE(what.find("s3.dcm: the DICOM file is not a regular file (a FIFO)"), std::string::npos) << what;
  what = refusal(dir.file("s3.dcm"));
  EXPECT_NE(what.find("s3.dcm: the DICOM file is not a regular file (a FIFO)"), std::string::npos) << what;
  std::filesystem::remove(dir.file("s3.dcm"));
  EXPECT_EQ(readDicom(dir.path().string()).dims, glm::ivec3(8, 6, 3));
  // A slice count past 4096 (an axis' limit) is refused before any is read.
  for (int i = 0; i < 4096; ++i) std::ofstream(dir.file("e" + std::to_string(i) + ".dcm"));
  what = refusal(dir.path().string());
  EXPECT_NE(what.find("folder holds more than the 4096 slices a series may have"), std::string::npos) << what;
}

TEST(Dicom, ASeriesOverTheBudgetIsRefusedAtItsFirstSlice) {
  // (The flag's least budget is 64 MiB; set directly here.)
  // Each file is checked too (GDCM holds a whole file): the budget here is over them.
  // 8 x 6 voxels x 10 slices at 6 bytes each and one slice's int16 buffer: 2880 + 96.
  test::TempDir dir;
  for (int z = 0; z < 10; ++z) writeSlice(dir.file("s" + std::to_string(z) + ".dcm"), z, 1.0);
  for (int z = 0; z < 10; ++z) ASSERT_LT(std::filesystem::file_size(dir.file("s" + std::to_string(z) + ".dcm")), 2975u);
  {
    const test::ScopedMemoryBudget exact(2976);
    EXPECT_EQ(readDicom(dir.path().string()).dims, glm::ivec3(8, 6, 10));
  }
  const test::ScopedMemoryBudget under(2975);
  const std::string what = refusal(dir.path().string());
  EXPECT_NE(what.find("s0.dcm: a series of 480 voxels needs 2976 bytes"), std::string::npos) << what;
}

}  // namespace
}  // namespace microsim
