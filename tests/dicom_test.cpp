#include <gdcmAttribute.h>
#include <gdcmImageWriter.h>
#include <gdcmUIDGenerator.h>
#include <gtest/gtest.h>

#include <fstream>

#include "scene/dicom_reader.h"
#include "scene/error.h"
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

}  // namespace
}  // namespace microsim
