#pragma once
// GL test fixture: one headless EGL context for the whole test program, and picture
// comparison that writes actual, expected and difference PNGs on failure.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "render/brick_atlas.h"
#include "render/camera.h"
#include "render/gl_context.h"
#include "render/image.h"

namespace microsim::test {

GlContext& glContext();
// Asserts PSNR(actual, expected) >= min_db; on failure writes
// <artifacts>/<name>_{actual,expected,diff}.png and says where.
void expectSimilar(const Image& actual, const Image& expected, double min_db, const std::string& name);
std::string artifactDir();
// An orbit camera about the volume's centre, as `render --projection P --azimuth AZ
// --elevation EL --distance D --fov F --size SxS` makes it (distance 0 frames it all).
Camera orbitView(const Llo& llo, const std::string& projection, double az, double el, double dist_mm, int size,
                 double fov_deg = 30.0);
// Asserts that every brick leaf of `llo` has a slot of its own in `atlas` holding what
// it should: its brick and, with copied borders, its neighbours' voxels around it
// (samples and labels), read back from the textures.
void expectSlotsHoldTheirBricks(const Llo& llo, const BrickAtlas& atlas);

}  // namespace microsim::test
