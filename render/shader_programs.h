#pragma once
// Every GL program the renderers build, as the files it is assembled from
// (render/shader_source.h), so that the renderers and the build's glslangValidator
// check (render/shaders/check_shaders.cpp, over allRecipes()) compile the same text.
// Setup time: allocates; no GL.
#include <vector>

#include "render/shader_source.h"

namespace microsim::shaders {

Recipe instrumentRecipe();
Recipe boundsRecipe();       // render/ray_bounds.h
Recipe maskRecipe();         // render/frame.h: where the volume is opaque, the instruments' depth is cleared
Recipe resolveRecipe();      // render/frame.h: the volume over the instruments
Recipe composeRecipe();      // render/screen_compose.h
// The volume programs. lit: MS_SHADING; preint: MS_PREINT; labels: MS_LABELS; lod: MS_LOD.
Recipe denseRecipe(bool lit, bool preint, bool labels, bool lod);
Recipe naiveRecipe(bool lit, bool preint, bool labels);
// The atlas proxies: regions (render/cell_table.h) or one per leaf; border: voxels of
// border per slot; paged: rays report the cells they enter; labels: the atlas has them.
Recipe proxyRecipe(bool regions, int border, bool lit, bool paged, bool labels);

// Each recipe above in every variant a renderer can ask for.
std::vector<Recipe> allRecipes();

}  // namespace microsim::shaders
