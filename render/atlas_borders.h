#pragma once
// How the brick atlas keeps trilinear filtering seamless across brick faces
// (render/brick_atlas.h). No GL here: scenarios and configs name it too.

namespace microsim {

enum class AtlasBorders {
  kCopied,  // slots of brick edge + 2, borders copied from the neighbours
  kNone,    // slots of the brick edge; the shader fetches across faces
};

}  // namespace microsim
