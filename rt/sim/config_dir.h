#pragma once
// Where the shipped config folder (scenarios, tissues, transfer functions, device
// configs, instruments) is found, in this order:
//   1. --config-dir DIR (setConfigDir);
//   2. the MICROSIM_CONFIG environment variable;
//   3. beside the running binary: <bin>/../share/microsim/config, as `cmake --install`
//      lays it out (a build tree carries the same link: build/share/microsim/config).
// Never the working directory, and never a path fixed when the binary was built, so a
// copied or installed binary reads its own tree, not the checkout it came from.
// Setup time (main thread); configPath() allocates, never throws, never blocks.
#include <string>

namespace microsim {

// From --config-dir: an InputError naming the option when dir is not a folder.
void setConfigDir(const std::string& dir);
// The folder in use (absolute where the binary's own folder was found), and what chose
// it: "--config-dir", "MICROSIM_CONFIG" or "beside the binary". An InputError naming
// MICROSIM_CONFIG when that variable names something that is not a folder.
std::string configDir();
std::string configDirSource();
// relative inside the config folder: configDir() / relative (for a caller that looks).
std::string configPath(const std::string& relative);
// The same for a default the command needs (the default scenario, a device's config): an
// InputError saying where it looked and how to choose, when the folder is missing.
std::string shippedConfig(const std::string& relative);

}  // namespace microsim
