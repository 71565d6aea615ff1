// The texture units, one per sampler, shared by the C++ that binds them
// (glBindTextureUnit) and the GLSL that reads them (layout(binding = ...)): this file is
// included by render/*.cpp and put before every shader stage (render/shader_programs).
// Plain #defines, valid in both languages. Every unit is distinct, so that no two sampler
// types ever share one, whichever programs run.
#ifndef MS_BINDINGS_H
#define MS_BINDINGS_H

// The volume programs (render/octant_renderer.h, the naive one)
#define MS_UNIT_LUT 0            // the transfer function: intensity x label
#define MS_UNIT_TMAX 1           // per pixel: the distance to the nearest instrument
#define MS_UNIT_SAMPLES 2        // the scan (dense) or the brick atlas
#define MS_UNIT_LABELS 3         // their labels
#define MS_UNIT_BOUNDS 4         // dense: the rays' entry and exit (render/ray_bounds.h)
#define MS_UNIT_CELLS 5          // atlas: the cell table (render/cell_table.h)
#define MS_UNIT_MATERIAL 6       // lighting: the labels' materials
#define MS_UNIT_PREINT 7         // pre-integration: the table,
#define MS_UNIT_PREINT_ROWS 8    //   its row per label,
#define MS_UNIT_PREINT_DEPTH 9   //   and its depth per level
#define MS_UNIT_FLUID 10         // dense: the blood (render/fluid_volume.h)
#define MS_UNIT_GRADIENTS 11     // dense, lit: the gradients

// The frame's passes (render/frame.h) and the eyes' compositor (render/screen_compose.h)
#define MS_UNIT_FRAME_VOLUME 12
#define MS_UNIT_FRAME_INSTRUMENTS 13
#define MS_UNIT_EYE_LEFT 14
#define MS_UNIT_EYE_RIGHT 15

// Uniform buffers
#define MS_BLOCK_VIEW 0    // the volume programs' per-draw view (render/view_block.h)
#define MS_BLOCK_VOLUME 1  // their backend's per-draw figures (render/view_block.h)

#endif
