#pragma once
// Field readers that only device configs need (HID maps, USB and Falcon configs), on
// top of the strict reader every config uses (scene/config_reader.h). Each failure
// throws InputError naming the file, the field and what was wrong. Setup time only
// (allocates, throws).
#include <glm/glm.hpp>
#include <string_view>

#include "scene/config_reader.h"

namespace microsim::cfg {

// A 16-bit id given as a number or a string such as "0x0403"; required.
uint16_t deviceId(const Object& o, std::string_view key);
// "workspace_mm": [[x0, y0, z0], [x1, y1, z1]] when present (max > min per axis);
// leaves min_mm and max_mm as they are when absent.
void workspace(const Object& o, glm::dvec3& min_mm, glm::dvec3& max_mm);

}  // namespace microsim::cfg
