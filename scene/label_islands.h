#pragma once
// Cleaning a segmentation at load: the islands of a label (its face-connected components
// under a size) merge into the tissue around them, as 3D Slicer's Islands effect does.
// An atlas resampled onto a scan leaves thousands of them (ch2's craniotomy labels had
// 13,121 components of skin under 27 voxels, most of one voxel, inside the skull), and
// each is drawn as a square a voxel wide and felt as a bump.
//
// Deterministic (scan order, ties to the lower label), O(voxels), setup time; allocates a
// byte a voxel and the largest component's indices.
#include <cstddef>
#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

namespace microsim {

struct IslandStats {
  size_t components = 0;  // islands merged
  size_t voxels = 0;      // voxels relabelled
};

// labels: dims voxels, x fastest. Each face-connected component of one label with fewer
// than min_voxels voxels takes the label most of its outside face neighbours carry; one
// with no outside neighbour (a label alone in the volume) stays. Repeats until none is
// left (at most a few passes). min_voxels 0 or 1: nothing to do.
IslandStats mergeLabelIslands(std::vector<uint8_t>& labels, glm::ivec3 dims, size_t min_voxels);

// The face-connected components with fewer than min_voxels voxels, per label (256 counts).
std::vector<size_t> countLabelIslands(const std::vector<uint8_t>& labels, glm::ivec3 dims, size_t min_voxels);

}  // namespace microsim
