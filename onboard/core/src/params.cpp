#include "polibot/core/params.hpp"

#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

namespace polibot::core {
namespace {
// yaml-cpp keeps both entries of a repeated key and the lookup silently takes the first: reject.
void check_duplicate_keys(const YAML::Node& node, const std::string& source,
                          const std::string& prefix) {
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string k = it->first.IsScalar() ? it->first.Scalar() : "<complex key>";
      const std::string full = prefix.empty() ? k : prefix + "." + k;
      if (!seen.insert(k).second)
        throw ParamError(source + ": parameter '" + full + "': key given twice");
      check_duplicate_keys(it->second, source, full);
    }
  } else if (node.IsSequence()) {
    for (size_t i = 0; i < node.size(); ++i)
      check_duplicate_keys(node[i], source, prefix + "[" + std::to_string(i) + "]");
  }
}
}  // namespace

ParamReader ParamReader::from_file(const std::string& path) {
  YAML::Node node;
  try {
    node = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ParamError(path + ": cannot open parameter file");
  } catch (const YAML::Exception& e) {
    throw ParamError(path + ": YAML syntax error: " + e.what());
  }
  if (!node.IsMap()) throw ParamError(path + ": top level must be a mapping of key: value");
  check_duplicate_keys(node, path, "");
  return ParamReader(node, path, "");
}

ParamReader ParamReader::from_string(const std::string& yaml_text, const std::string& source_name) {
  YAML::Node node;
  try {
    node = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ParamError(source_name + ": YAML syntax error: " + e.what());
  }
  if (!node.IsMap()) throw ParamError(source_name + ": top level must be a mapping of key: value");
  check_duplicate_keys(node, source_name, "");
  return ParamReader(node, source_name, "");
}

ParamReader::ParamReader(YAML::Node node, std::string source, std::string prefix)
    : node_(std::move(node)), source_(std::move(source)), prefix_(std::move(prefix)) {}

std::string ParamReader::full_key(const std::string& key) const {
  return prefix_.empty() ? key : prefix_ + "." + key;
}

void ParamReader::fail(const std::string& key, const std::string& what) const {
  throw ParamError(source_ + ": parameter '" + full_key(key) + "': " + what);
}

bool ParamReader::has(const std::string& key) const { return static_cast<bool>(node_[key]); }

YAML::Node ParamReader::lookup(const std::string& key, bool required) {
  read_keys_.insert(key);
  YAML::Node value = node_[key];
  if (!value && required) fail(key, "missing (required)");
  return value;
}

double ParamReader::get_double(const std::string& key, double min, double max,
                               std::optional<double> default_value) {
  YAML::Node v = lookup(key, !default_value.has_value());
  if (!v) return *default_value;
  double x = 0.0;
  if (!v.IsScalar()) fail(key, "expected a number");
  try {
    x = v.as<double>();
  } catch (const YAML::Exception&) {
    fail(key, "expected a number, got '" + v.Scalar() + "'");
  }
  if (!std::isfinite(x)) fail(key, "must be finite");
  if (x < min || x > max) {
    std::ostringstream s;
    s << "value " << x << " out of range [" << min << ", " << max << "]";
    fail(key, s.str());
  }
  return x;
}

int64_t ParamReader::get_int(const std::string& key, int64_t min, int64_t max,
                             std::optional<int64_t> default_value) {
  YAML::Node v = lookup(key, !default_value.has_value());
  if (!v) return *default_value;
  int64_t x = 0;
  if (!v.IsScalar()) fail(key, "expected an integer");
  try {
    x = v.as<int64_t>();
  } catch (const YAML::Exception&) {
    fail(key, "expected an integer, got '" + v.Scalar() + "'");
  }
  if (x < min || x > max) {
    std::ostringstream s;
    s << "value " << x << " out of range [" << min << ", " << max << "]";
    fail(key, s.str());
  }
  return x;
}

bool ParamReader::get_bool(const std::string& key, std::optional<bool> default_value) {
  YAML::Node v = lookup(key, !default_value.has_value());
  if (!v) return *default_value;
  if (!v.IsScalar()) fail(key, "expected true or false");
  try {
    return v.as<bool>();
  } catch (const YAML::Exception&) {
    fail(key, "expected true or false, got '" + v.Scalar() + "'");
  }
}

std::string ParamReader::get_string(const std::string& key,
                                    std::optional<std::string> default_value) {
  YAML::Node v = lookup(key, !default_value.has_value());
  if (!v) return *default_value;
  if (!v.IsScalar()) fail(key, "expected a string");
  return v.Scalar();
}

std::string ParamReader::get_enum(const std::string& key, const std::vector<std::string>& allowed,
                                  std::optional<std::string> default_value) {
  std::string s = get_string(key, default_value);
  for (const auto& a : allowed)
    if (a == s) return s;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  fail(key, "'" + s + "' is not one of: " + list);
}

std::vector<double> ParamReader::get_double_list(const std::string& key, double min, double max,
                                                 int expected_size) {
  YAML::Node v = lookup(key, true);
  if (!v.IsSequence()) fail(key, "expected a list of numbers");
  if (expected_size >= 0 && static_cast<int>(v.size()) != expected_size)
    fail(key,
         "expected " + std::to_string(expected_size) + " values, got " + std::to_string(v.size()));
  if (v.size() == 0) fail(key, "list is empty");
  std::vector<double> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    double x = 0.0;
    try {
      x = v[i].as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "element " + std::to_string(i) + " is not a number");
    }
    if (!std::isfinite(x) || x < min || x > max) {
      std::ostringstream s;
      s << "element " << i << " = " << x << " out of range [" << min << ", " << max << "]";
      fail(key, s.str());
    }
    out.push_back(x);
  }
  return out;
}

std::vector<std::string> ParamReader::get_string_list(const std::string& key) {
  YAML::Node v = lookup(key, true);
  if (!v.IsSequence()) fail(key, "expected a list of strings");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].IsScalar()) fail(key, "element " + std::to_string(i) + " is not a string");
    out.push_back(v[i].Scalar());
  }
  return out;
}

std::vector<ParamReader> ParamReader::get_map_list(const std::string& key) {
  YAML::Node v = lookup(key, true);
  if (!v.IsSequence()) fail(key, "expected a list of mappings");
  std::vector<ParamReader> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].IsMap()) fail(key, "element " + std::to_string(i) + " is not a mapping");
    out.emplace_back(v[i], source_, full_key(key) + "[" + std::to_string(i) + "]");
  }
  return out;
}

ParamReader ParamReader::child(const std::string& key) {
  YAML::Node v = lookup(key, true);
  if (!v.IsMap()) fail(key, "expected a mapping");
  return ParamReader(v, source_, full_key(key));
}

std::string ParamReader::get_path(const std::string& key,
                                  std::optional<std::string> default_value) {
  std::string p = get_string(key, default_value);
  if (p.empty()) return p;
  std::filesystem::path path(p);
  if (path.is_relative()) {
    std::filesystem::path base = std::filesystem::path(source_).parent_path();
    if (!base.empty()) path = base / path;
  }
  return path.lexically_normal().string();
}

std::string ParamReader::get_existing_path(const std::string& key) {
  const std::string p = get_path(key);
  std::error_code ec;
  if (p.empty()) fail(key, "empty path");
  if (!std::filesystem::is_regular_file(p, ec)) fail(key, "'" + p + "' does not exist");
  return p;
}

void ParamReader::finish() const {
  std::string unknown;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string k = it->first.Scalar();
    if (!read_keys_.count(k)) unknown += (unknown.empty() ? "" : ", ") + full_key(k);
  }
  if (!unknown.empty()) throw ParamError(source_ + ": unknown parameter(s): " + unknown);
}

}  // namespace polibot::core
