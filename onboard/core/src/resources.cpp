#include "polibot/core/resources.hpp"

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace polibot::core {
namespace fs = std::filesystem;

namespace {

std::string env_or_empty(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::string(v) : std::string();
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

std::string first_dir(const std::vector<std::string>& candidates, const char* what,
                      const char* env) {
  for (const auto& c : candidates) {
    std::error_code ec;
    if (fs::is_directory(c, ec)) return c;
  }
  throw std::runtime_error(std::string("no ") + what + " folder found (looked in: " +
                           join(candidates) + "); set " + env);
}

}  // namespace

std::string executable_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot read /proc/self/exe: " + ec.message());
  return exe.parent_path().string();
}

std::vector<std::string> config_dir_candidates() {
  const std::string env = env_or_empty("POLIBOT_CONFIG_DIR");
  if (!env.empty()) return {env};  // an explicit override is the only candidate
  const fs::path exe = executable_dir();
  return {(exe / ".." / "etc" / "polibot").lexically_normal().string(),
          (exe / ".." / ".." / "etc" / "polibot").lexically_normal().string()};
}

std::vector<std::string> share_dir_candidates() {
  const std::string env = env_or_empty("POLIBOT_SHARE_DIR");
  if (!env.empty()) return {env};
  return {(fs::path(executable_dir()) / ".." / "share" / "polibot").lexically_normal().string()};
}

std::string config_dir() {
  return first_dir(config_dir_candidates(), "config", "POLIBOT_CONFIG_DIR");
}

std::string share_dir() { return first_dir(share_dir_candidates(), "share", "POLIBOT_SHARE_DIR"); }

std::string find_config(const std::string& name) {
  std::vector<std::string> tried;
  for (const auto& d : config_dir_candidates()) {
    const fs::path p = fs::path(d) / name;
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return p.lexically_normal().string();
    tried.push_back(p.string());
  }
  throw std::runtime_error("config file " + name + " not found (looked in: " + join(tried) +
                           "); pass --params FILE or set POLIBOT_CONFIG_DIR");
}

std::string find_share(const std::string& relative) {
  std::vector<std::string> tried;
  for (const auto& d : share_dir_candidates()) {
    const fs::path p = fs::path(d) / relative;
    std::error_code ec;
    if (fs::exists(p, ec)) return p.lexically_normal().string();
    tried.push_back(p.string());
  }
  throw std::runtime_error("file " + relative + " not found (looked in: " + join(tried) +
                           "); set POLIBOT_SHARE_DIR");
}

std::string resolve_resource(const std::string& path, const std::string& base_dir,
                             const std::string& what) {
  if (path.empty()) throw std::runtime_error(what + ": empty path");
  const fs::path p(path);
  std::error_code ec;
  if (p.is_absolute()) {
    if (fs::exists(p, ec)) return p.lexically_normal().string();
    throw std::runtime_error(what + ": " + path + " does not exist");
  }
  std::vector<std::string> tried;
  if (!base_dir.empty()) {
    const fs::path beside = fs::path(base_dir) / p;
    if (fs::exists(beside, ec)) return beside.lexically_normal().string();
    tried.push_back(beside.lexically_normal().string());
  }
  for (const auto& d : share_dir_candidates()) {
    const fs::path under = fs::path(d) / p;
    if (fs::exists(under, ec)) return under.lexically_normal().string();
    tried.push_back(under.lexically_normal().string());
  }
  throw std::runtime_error(what + ": " + path + " not found (looked in: " + join(tried) + ")");
}

}  // namespace polibot::core
