#pragma once
// Where a process finds the files it reads, with no path of the source or build tree compiled in.
// The same binary runs from the build tree, from an install prefix and from the Debian package:
//
//   layout           executable            config (params)          data (models, maps, scenarios)
//   build tree       build/bin/X           build/etc/polibot/       build/share/polibot/
//   make install     PREFIX/bin/X          PREFIX/etc/polibot/      PREFIX/share/polibot/
//   Debian package   /usr/bin/X            /etc/polibot/            /usr/share/polibot/
//
// Search order (first existing folder wins):
//   config: $POLIBOT_CONFIG_DIR, <exe>/../etc/polibot, <exe>/../../etc/polibot (/usr/bin -> /etc)
//   data:   $POLIBOT_SHARE_DIR,   <exe>/../share/polibot
// A path named in a params file is resolved by resolve_resource(): absolute as given; relative:
// first beside the params file (of an overlay, the file that gave the value:
// ParamReader::source_of), then under the share folder. Every function throws
// std::runtime_error naming each place it looked when nothing is found (init-time only: these
// touch the filesystem and allocate, never call them from a real-time step).
#include <string>
#include <vector>

namespace polibot::core {

// Folder of the running executable (/proc/self/exe), e.g. "/usr/bin".
std::string executable_dir();

// The config / share folders (see the search order above); throw if none exists.
std::string config_dir();
std::string share_dir();

// config_dir()/name, e.g. find_config("planner.yaml"); throws naming the candidates.
std::string find_config(const std::string& name);
// share_dir()/relative, e.g. find_share("scenarios/mars_default.yaml"); throws naming the candidates.
std::string find_share(const std::string& relative);

// A resource named in a params file: absolute -> as is (must exist); relative -> base_dir/rel
// if it exists, else share_dir()/rel. `what` names the key in the error text.
std::string resolve_resource(const std::string& path, const std::string& base_dir,
                             const std::string& what);

// The candidate folders, in search order (for error messages and `--print-paths`).
std::vector<std::string> config_dir_candidates();
std::vector<std::string> share_dir_candidates();

}  // namespace polibot::core
