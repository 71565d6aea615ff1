#pragma once
// Deterministic, labelled test volumes. Setup time; allocates.
#include "scene/volume.h"

namespace microsim {

// A craniotomy phantom of edge `size` voxels (a power of two, 8..1024) over a 200 mm
// field of view: skin, skull (cortical shell with marrow), CSF, brain (grey and white
// matter), vessels and a tumour, with T1-like intensities and a little noise. The same
// size always gives the same bytes. Throws InputError for a bad size.
Volume makeCraniotomyPhantom(int size);

// Inserts a spherical tumour (label kLabelTumour, enhancing intensity) centred at
// centre_mm (volume coordinates: voxel index * spacing) with radius_mm. Creates the
// label volume if the volume has none.
void insertTumour(Volume& v, glm::dvec3 centre_mm, double radius_mm);

// Labels a real head scan: `brain_mask` (non-zero inside the brain, same grid) marks
// brain; dark voxels inside it become CSF; outside it, air is the dark region connected
// to the volume border, the two voxels under the air and bright tissue are skin, and
// dark tissue is skull. Replaces labels.
void segmentHead(Volume& v, const std::vector<uint8_t>& brain_mask);

// A deterministic 32-bit hash of voxel coordinates, for reproducible noise.
uint32_t voxelHash(uint32_t x, uint32_t y, uint32_t z, uint32_t seed) noexcept;

}  // namespace microsim
