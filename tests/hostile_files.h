#pragma once
// Crafted hostile files for the readers' tests, one shape per reader: each declares far
// more than it holds, or names what must not be read. Written with the formats' own
// libraries (GDCM, libhdf5, zlib) or byte by byte from the format's layout, never with
// microsim's writers, so that a reader's check is tested against the format itself.
#include <cstdint>
#include <string>

namespace microsim::test {

// A DICOM file (a bare data set: GDCM's ImageWriter refuses the mismatch) whose Rows,
// Columns and NumberOfFrames say rows x cols x frames int16 voxels, holding 64 of them.
void writeDicomClaiming(const std::string& path, int rows, int cols, int frames);

// A NIfTI-2 file of 4x3x2 int16 voxels (nifti2.h's 540-byte header) with vox_offset set
// to `vox_offset` (544 is the honest one).
void writeNifti2(const std::string& path, int64_t vox_offset);

// A gzip-compressed NIfTI-1 file of nx x ny x nz uint8 voxels, all zero: it packs at
// about 1000:1 (32 MiB into some 32 kB), within deflate's ratio.
void writeNiftiGzipBomb(const std::string& path, int nx, int ny, int nz);

// Re-declares a recording's /ticks table as `rows` rows; the file stays as small.
void redeclareRecordingRows(const std::string& path, uint64_t rows);

}  // namespace microsim::test
