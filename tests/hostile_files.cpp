#include "tests/hostile_files.h"

#include <gdcmAttribute.h>
#include <gdcmUIDGenerator.h>
#include <gdcmWriter.h>
#include <hdf5.h>
#include <zlib.h>

#include <cstring>
#include <fstream>
#include <stdexcept>
#include <vector>

namespace microsim::test {
namespace {

template <typename T>
void put(std::vector<char>& h, size_t at, T v) {
  std::memcpy(h.data() + at, &v, sizeof v);
}

void need(bool ok, const std::string& what) {
  if (!ok) throw std::runtime_error("cannot craft the test file: " + what);
}

}  // namespace

void writeDicomClaiming(const std::string& path, int rows, int cols, int frames) {
  gdcm::Writer w;
  gdcm::DataSet& ds = w.GetFile().GetDataSet();
  w.GetFile().GetHeader().SetDataSetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  gdcm::UIDGenerator uid;
  ds.Replace(gdcm::Attribute<0x0008, 0x0016>{"1.2.840.10008.5.1.4.1.1.2"}.GetAsDataElement());  // CT Image Storage
  ds.Replace(gdcm::Attribute<0x0008, 0x0018>{uid.Generate()}.GetAsDataElement());
  ds.Replace(gdcm::Attribute<0x0028, 0x0002>{1}.GetAsDataElement());  // SamplesPerPixel
  ds.Replace(gdcm::Attribute<0x0028, 0x0004>{"MONOCHROME2"}.GetAsDataElement());
  ds.Replace(gdcm::Attribute<0x0028, 0x0008>{frames}.GetAsDataElement());
  ds.Replace(gdcm::Attribute<0x0028, 0x0010>{uint16_t(rows)}.GetAsDataElement());
  ds.Replace(gdcm::Attribute<0x0028, 0x0011>{uint16_t(cols)}.GetAsDataElement());
  ds.Replace(gdcm::Attribute<0x0028, 0x0100>{16}.GetAsDataElement());  // BitsAllocated
  ds.Replace(gdcm::Attribute<0x0028, 0x0101>{16}.GetAsDataElement());  // BitsStored
  ds.Replace(gdcm::Attribute<0x0028, 0x0102>{15}.GetAsDataElement());  // HighBit
  ds.Replace(gdcm::Attribute<0x0028, 0x0103>{1}.GetAsDataElement());   // signed
  std::vector<int16_t> px(64, 7);
  gdcm::DataElement pixeldata(gdcm::Tag(0x7fe0, 0x0010));
  pixeldata.SetVR(gdcm::VR::OW);
  pixeldata.SetByteValue(reinterpret_cast<const char*>(px.data()), uint32_t(px.size() * 2));
  ds.Replace(pixeldata);
  w.SetFileName(path.c_str());
  need(w.Write(), path);
}

void writeNifti2(const std::string& path, int64_t vox_offset) {
  std::vector<char> h(544 + 48, 0);
  put(h, 0, int32_t(540));  // sizeof_hdr
  std::memcpy(h.data() + 4, "n+2\0\r\n\032\n", 8);
  put(h, 12, int16_t(4));   // datatype: DT_INT16
  put(h, 14, int16_t(16));  // bitpix
  const int64_t dim[8] = {3, 4, 3, 2, 1, 1, 1, 1};
  for (size_t i = 0; i < 8; ++i) put(h, 16 + 8 * i, dim[i]);
  for (size_t i = 0; i < 8; ++i) put(h, 104 + 8 * i, 1.0);  // pixdim
  put(h, 168, vox_offset);
  put(h, 176, 1.0);  // scl_slope
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(h.data(), std::streamsize(h.size()));
  need(bool(out), path);
}

void writeNiftiGzipBomb(const std::string& path, int nx, int ny, int nz) {
  std::vector<char> h(352, 0);  // nifti1.h's 348-byte header and 4 bytes of extension flag
  put(h, 0, int32_t(348));
  const int16_t dim[8] = {3, int16_t(nx), int16_t(ny), int16_t(nz), 1, 1, 1, 1};
  for (size_t i = 0; i < 8; ++i) put(h, 40 + 2 * i, dim[i]);
  put(h, 70, int16_t(2));  // datatype: DT_UINT8
  put(h, 72, int16_t(8));  // bitpix
  for (size_t i = 0; i < 8; ++i) put(h, 76 + 4 * i, 1.0f);  // pixdim
  put(h, 108, 352.0f);     // vox_offset
  put(h, 112, 1.0f);       // scl_slope
  std::memcpy(h.data() + 344, "n+1", 4);
  gzFile out = gzopen(path.c_str(), "wb9");
  need(out != nullptr, path);
  gzwrite(out, h.data(), unsigned(h.size()));
  const std::vector<char> zeros(size_t(nx) * size_t(ny), 0);
  for (int z = 0; z < nz; ++z) gzwrite(out, zeros.data(), unsigned(zeros.size()));
  need(gzclose(out) == Z_OK, path);
}

void redeclareRecordingRows(const std::string& path, uint64_t rows) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  need(f >= 0, path);
  const hid_t ds = H5Dopen2(f, "ticks", H5P_DEFAULT);
  const hsize_t n = rows;
  const bool ok = ds >= 0 && H5Dset_extent(ds, &n) >= 0;
  if (ds >= 0) H5Dclose(ds);
  H5Fclose(f);
  need(ok, path + ": /ticks");
}

}  // namespace microsim::test
