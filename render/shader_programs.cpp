#include "render/shader_programs.h"

namespace microsim::shaders {
namespace {
// Every stage starts with the texture units' names (render/shaders/bindings.h).
constexpr File B = File::kBindingsH, V = File::kViewBlock;  // and the volume programs' view block
Recipe plain(const char* name, File vs, File fs) { return Recipe{name, Stage{{B, vs}, std::nullopt}, Stage{{B, fs}, std::nullopt}}; }
Variant volumeVariant(bool lit, bool preint, bool labels, bool lod) {
  Variant v;
  v.set(Variant::kShading, lit).set(Variant::kPreint, preint).set(Variant::kLabels, labels).set(Variant::kLod, lod);
  return v;
}
}  // namespace

// The instruments and the ray bounds read the camera from the view block, as the volume does.
Recipe viewed(const char* name, File vs, File fs) {
  return Recipe{name, Stage{{B, V, vs}, std::nullopt}, Stage{{B, V, fs}, std::nullopt}};
}
Recipe instrumentRecipe() { return viewed("instrument", File::kInstrumentVert, File::kInstrumentFrag); }
Recipe boundsRecipe() { return viewed("ray bounds", File::kBoundsVert, File::kBoundsFrag); }
Recipe maskRecipe() { return plain("mask", File::kFullscreenVert, File::kMaskFrag); }
Recipe resolveRecipe() { return plain("resolve", File::kFullscreenVert, File::kResolveFrag); }
Recipe composeRecipe() { return plain("eye compositor", File::kComposeVert, File::kComposeFrag); }

Recipe denseRecipe(bool lit, bool preint, bool labels, bool lod) {
  return Recipe{lit ? "dense, lit" : "dense", Stage{{B, V, File::kVolumeVert}, std::nullopt},
                Stage{{B, V, File::kVolumePrelude, File::kDenseFrag}, volumeVariant(lit, preint, labels, lod)}};
}

Recipe naiveRecipe(bool lit, bool preint, bool labels) {
  return Recipe{lit ? "naive, lit" : "naive", Stage{{B, V, File::kVolumeVert}, std::nullopt},
                Stage{{B, V, File::kVolumePrelude, File::kNaiveFrag}, volumeVariant(lit, preint, labels, false)}};
}

Recipe proxyRecipe(bool regions, int border, bool lit, bool paged, bool labels) {
  Variant v = volumeVariant(lit, false, labels, false);
  v.set(Variant::kPaged, paged);
  v.border = border;
  const char* name = regions ? (lit ? "region, lit" : "region") : (lit ? "octant, lit" : "octant");
  return Recipe{name, Stage{{B, V, File::kVolumeVert}, std::nullopt},
                Stage{{B, V, File::kVolumePrelude, File::kProxyPrelude, regions ? File::kRegionFrag : File::kOctantFrag}, v}};
}

std::vector<Recipe> allRecipes() {
  std::vector<Recipe> out = {instrumentRecipe(), boundsRecipe(), maskRecipe(), resolveRecipe(), composeRecipe()};
  for (int b = 0; b < 16; ++b) {
    const bool lit = b & 1, preint = b & 2, labels = b & 4, lod = b & 8;
    out.push_back(denseRecipe(lit, preint, labels, lod));
    if (!lod) out.push_back(naiveRecipe(lit, preint, labels));
  }
  for (int b = 0; b < 16; ++b)
    for (bool regions : {false, true}) out.push_back(proxyRecipe(regions, b & 1, b & 2, b & 4, b & 8));
  return out;
}

}  // namespace microsim::shaders
