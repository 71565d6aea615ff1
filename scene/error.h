#pragma once
// Errors for bad outside input. Setup paths only: the haptic tick never throws.
#include <stdexcept>
#include <string>

namespace microsim {

// Bad outside input (a volume, an .llo/.dllo file, a config): names the source
// (file, and field where there is one) and what was wrong. The CLI maps it to exit 2.
class InputError : public std::runtime_error {
 public:
  InputError(std::string source, const std::string& what);
  const std::string& source() const noexcept { return source_; }

 private:
  std::string source_;
};

}  // namespace microsim
