#include "rt/sim/simulator.h"

#include <algorithm>
#include <cmath>

#include "rt/sim/session.h"
#include "rt/sim/view_setup.h"
#include "scene/error.h"
#include "scene/llo_encode.h"
#include "scene/llo_file.h"

namespace microsim {

Llo loadScenarioLlo(const Scenario& sc) {
  return sc.volume.size() > 4 && sc.volume.compare(sc.volume.size() - 4, 4, ".llo") == 0
             ? loadLlo(sc.volume, sc.spare_nodes, sc.spare_bricks)
             : encodeLlo(loadVolume(sc.volume, sc.source), sc.encode, nullptr, sc.spare_nodes, sc.spare_bricks);
}

RenderLoopConfig sceneRenderConfig(const Scenario& sc, const Llo::Meta& meta, bool headless, const Lighting& lighting,
                                   int width, int height) {
  RenderLoopConfig rc;
  rc.headless = headless;
  ViewSpec micro = sc.microscope, super = sc.supervisor;
  if (width > 0) {
    micro.width = width;
    micro.height = height;
  }
  rc.microscope = cameraFor(micro, meta);
  rc.supervisor = cameraFor(super, meta);
  rc.stereo_base_mm = micro.stereo_base_mm;
  rc.step_mm = stepMm({}, meta);
  // Operating: the surgical (opaque) transfer function where the scenario names one.
  ViewArgs va;
  va.tf = sc.microscope_tf.empty() ? sc.tf : sc.microscope_tf;
  rc.tf = makeTransferFunction(va);
  rc.lighting = lighting;
  rc.tool = sc.tool;
  rc.atlas_borders = sc.atlas_borders;
  rc.classification = sc.classification;
  if (sc.texture_budget_mb > 0) rc.texture_budget = size_t(sc.texture_budget_mb * 1048576.0);
  rc.tool_size = {sc.tool_radius_mm, sc.tool_shaft_radius_mm, sc.tool_shaft_length_mm};
  rc.worn_bricks = sc.spare_bricks;
  for (size_t i = 1; i < sc.tools.size(); ++i)
    rc.other_tools.push_back({sc.tools[i].kind, {sc.tools[i].radius_mm, sc.tools[i].shaft_radius_mm, sc.tools[i].shaft_length_mm}});
  return rc;
}

void toolsInto(HapticConfig& hc, const Scenario& sc, const Llo::Meta& meta) {
  hc.tools = int(std::max<size_t>(1, std::min(sc.tools.size(), kMaxTools)));
  for (int i = 0; i < hc.tools; ++i) hc.instruments[size_t(i)] = sc.tools[size_t(i)].spec;
  // For a device that reports no orientation, the shaft comes in beside the optics: up the
  // microscope's axis, leaning 12 degrees to the right of its picture, as a surgeon holds
  // an instrument under the microscope. Along the axis itself it would fill the view;
  // leaning further it would meet the walls of a bone window at the tumour's depth.
  const Camera micro = cameraFor(sc.microscope, meta);
  const glm::dvec3 f = micro.forward(), right = glm::normalize(glm::cross(f, micro.up));
  const double lean = 12.0 * 3.14159265358979323846 / 180.0;
  hc.tool_axis = glm::normalize(-f * std::cos(lean) + right * std::sin(lean));
  hc.worn_bricks = sc.spare_bricks;
}

Camera cameraFor(const ViewSpec& v, const Llo::Meta& meta) {
  return frameVolume(Projection::kPerspective, v.has_target ? std::optional(v.target_mm) : std::nullopt, v.azimuth_deg,
                     v.elevation_deg, v.distance_mm, v.fov_deg, {v.width, v.height}, meta);
}

FieldConfig fieldConfigFor(const Scenario& sc, int64_t period_ns) {
  FieldConfig fc = sc.bleeding;
  fc.period_s = double(period_ns) * 1e-9;
  return fc;
}

SimResult runSimulation(const SimOptions& o) {
  SimSession session(o);
  session.build();
  session.start();
  session.render().run([&] { return session.onFrame(); });
  return session.harvest();
}

}  // namespace microsim
