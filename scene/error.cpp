#include "scene/error.h"

namespace microsim {

InputError::InputError(std::string source, const std::string& what)
    : std::runtime_error(source + ": " + what), source_(std::move(source)) {}

}  // namespace microsim
