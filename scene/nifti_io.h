#pragma once
// NIfTI-1 and NIfTI-2 (.nii, .nii.gz; either byte order) through niftiio.
// Setup time: reads whole files, allocates, throws InputError naming the file.
#include <string>
#include <vector>

#include "scene/volume.h"

namespace microsim {

// Raw scanner values after scl_slope/scl_inter, before windowing.
struct NiftiScalars {
  glm::ivec3 dims{0};
  int frames = 1;                  // 4th dimension (time), 1 for 3D
  double frame_seconds = 0.0;      // pixdim[4] in seconds, 0 if unknown
  glm::dvec3 spacing_mm{1.0};
  glm::dmat4 voxel_to_world{1.0};
  bool integral = false;           // stored type is integer and scaling keeps integers
  std::vector<float> values;       // frames * dims voxels, x fastest
};

NiftiScalars readNiftiScalars(const std::string& path);

// Reads a 3D NIfTI volume and windows it to 8-bit samples (defaultWindow unless
// window is given). A 4D file is refused: use the 4D reader.
Volume readNifti(const std::string& path, const IntensityWindow* window = nullptr);

// Reads a label volume: every value must be an integer in 0..255.
std::vector<uint8_t> readNiftiLabels(const std::string& path, glm::ivec3 expect_dims);

// Writes v's samples as uint8 NIfTI-1 (gzip when the name ends in .gz), keeping the
// spacing and voxel_to_world (as sform and qform). Throws std::runtime_error on I/O failure.
void writeNifti(const std::string& path, const Volume& v);

}  // namespace microsim
