#pragma once
// The tool as the views draw it (ToolState, published through the scene buffer each
// tick), derived from the tick's outcome. Haptic thread; noexcept, no allocation.
#include "rt/scene_buffer.h"
#include "rt/tick_outcome.h"

namespace microsim {

ToolState toolStateOf(const TickOutcome& t) noexcept;

}  // namespace microsim
