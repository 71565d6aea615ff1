#pragma once
// How the brick atlas keeps trilinear filtering seamless across brick faces
// (render/brick_atlas.h). No GL here: scenarios and configs name it too.
#include <optional>
#include <string_view>

namespace microsim {

enum class AtlasBorders {
  kCopied,  // slots of brick edge + 2, borders copied from the neighbours
  kNone,    // slots of the brick edge; the shader fetches across faces
};

// "copied" or "none"; nothing for any other name.
inline std::optional<AtlasBorders> atlasBordersNamed(std::string_view name) noexcept {
  if (name == "copied") return AtlasBorders::kCopied;
  if (name == "none") return AtlasBorders::kNone;
  return std::nullopt;
}

}  // namespace microsim
