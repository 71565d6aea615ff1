// The per-draw view of the volume programs: one std140 uniform buffer, written once a
// draw (render/view_block.h mirrors it in C++; a test holds the two layouts equal).
layout(std140, binding = MS_BLOCK_VIEW) uniform ViewBlock {
  mat4 u_view_proj;
  vec3 u_eye;
  float u_tan_half_fov;
  vec3 u_right;
  float u_aspect;
  vec3 u_up;
  float u_ortho_half_h;
  vec3 u_forward;
  float u_near;
  vec3 u_spacing;   // [mm per voxel]
  float u_step;     // [mm]
  vec3 u_light;     // towards a directional light (world), when lit
  int u_perspective;
  vec2 u_viewport;  // [pixels]
  int u_coaxial;    // 1: the light sits at the eye and shines along each ray
};

// The volume's own per-draw figures, for the backend that draws it (render/view_block.h's
// VolumeBlockData): each program reads its kind's members.
layout(std140, binding = MS_BLOCK_VOLUME) uniform VolumeBlock {
  vec3 u_dims;             // dense, naive: the scan's extent [voxels]
  float u_voxel_mm;        // dense, level of detail: level 0's voxel, its widest side [mm]
  vec3 u_texels;           // dense: the texture's extent, the scan and a layer of padding
  float u_min_lod;         // dense: the coarsest level that holds the scan's detail
  vec3 u_atlas_size;       // atlas: [texels]
  float u_max_lod;         // dense: the coarsest level this view samples
  float u_level_rows;      // dense: pre-integration rows per level (levels stack)
  int u_from_near;         // dense: 1 where a visible block crosses the near plane; rays start there
  int u_has_fluid;         // dense: 0 until the operating field holds any blood
  int u_early_termination; // naive: stop once opaque
  int u_slot_edge;         // atlas: a slot's edge, the brick and its borders [texels]
  int u_cells_axis;        // atlas: cells per axis of the cell table
  int u_brick_edge;        // atlas: a cell's edge [voxels]
};
