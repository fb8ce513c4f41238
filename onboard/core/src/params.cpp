#include "polibot/core/params.hpp"

#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

#include "polibot/core/resources.hpp"

namespace polibot::core {
namespace {
using Origins = detail::ParamOrigins;

// More nested base files than this is an error (a chain that long is a mistake, not a design).
constexpr size_t kMaxBaseDepth = 8;

// A file with its bases merged; origins only when it had a base (see ParamReader::origins_).
struct Loaded {
  YAML::Node node;
  Origins origins;
  bool merged = false;
};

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

// A parameter file's own top-level mapping (no `base:` handling).
YAML::Node load_mapping(const std::string& path) {
  // A FIFO, a device or a folder named as a file would block or read forever: regular files only.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw ParamError(path + ": cannot open parameter file");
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
  return node;
}

std::string join_key(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

// Every value under `prefix` (mapping entries, lists and their elements) came from `file`.
void record_origins(const YAML::Node& n, const std::string& prefix, const std::string& file,
                    Origins& o) {
  o[prefix] = file;
  if (n.IsMap()) {
    for (auto it = n.begin(); it != n.end(); ++it)
      record_origins(it->second, join_key(prefix, it->first.Scalar()), file, o);
  } else if (n.IsSequence()) {
    for (size_t i = 0; i < n.size(); ++i)
      record_origins(n[i], prefix + "[" + std::to_string(i) + "]", file, o);
  }
}

// A value replaced wholesale: the origins of what it replaced (and its sub-keys) go.
void erase_origins(const std::string& prefix, Origins& o) {
  for (auto it = o.lower_bound(prefix); it != o.end();) {
    const std::string& k = it->first;
    if (k.compare(0, prefix.size(), prefix) != 0) break;
    const bool sub =
        k.size() == prefix.size() || k[prefix.size()] == '.' || k[prefix.size()] == '[';
    it = sub ? o.erase(it) : std::next(it);
  }
}

// Deep merge, in place: mappings key by key (recursively), anything else in `overlay` replaces.
void merge_into(YAML::Node base, const YAML::Node& overlay, const std::string& prefix,
                const std::string& overlay_file, Origins& o) {
  for (auto it = overlay.begin(); it != overlay.end(); ++it) {
    const std::string k = it->first.Scalar();
    const std::string full = join_key(prefix, k);
    const YAML::Node& const_base = base;
    const YAML::Node existing = const_base[k];
    if (existing && existing.IsMap() && it->second.IsMap()) {
      merge_into(base[k], it->second, full, overlay_file, o);
    } else {
      erase_origins(full, o);
      base[k] = YAML::Clone(it->second);
      record_origins(it->second, full, overlay_file, o);
    }
  }
}

std::string chain_text(const std::vector<std::string>& chain, const std::string& last) {
  std::string s;
  for (const auto& c : chain) s += c + " -> ";
  return s + last;
}

// `base: FILE` of the overlay `overlay_path`: absolute as given; relative: beside the overlay,
// then in the config folder, then in the share folder (the first regular file wins).
std::string resolve_base(const YAML::Node& spec, const std::string& overlay_path) {
  if (!spec.IsScalar() || spec.Scalar().empty())
    throw ParamError(overlay_path + ": parameter 'base': expected a parameter file name");
  const std::filesystem::path rel(spec.Scalar());
  std::vector<std::filesystem::path> cands;
  if (rel.is_absolute()) {
    cands.push_back(rel);
  } else {
    cands.push_back(std::filesystem::path(overlay_path).parent_path() / rel);
    try {
      cands.push_back(std::filesystem::path(config_dir()) / rel);
    } catch (const std::runtime_error&) {  // no config folder: not a candidate
    }
    try {
      cands.push_back(std::filesystem::path(share_dir()) / rel);
    } catch (const std::runtime_error&) {
    }
  }
  std::string looked;
  std::error_code ec;
  for (const auto& c : cands) {
    if (std::filesystem::is_regular_file(c, ec)) return c.lexically_normal().string();
    looked += (looked.empty() ? "" : ", ") + c.lexically_normal().string();
  }
  throw ParamError(overlay_path + ": base '" + spec.Scalar() + "' not found (looked in " + looked +
                   ")");
}
// `path` with its `base:` chain merged under it. `chain` is the overlays above it (cycle check).
Loaded load_with_bases(const std::string& path, std::vector<std::string>& chain) {
  std::error_code ec;
  const std::string id = std::filesystem::weakly_canonical(path, ec).string();
  for (const auto& c : chain) {
    if (std::filesystem::weakly_canonical(c, ec).string() == id)
      throw ParamError(chain.front() + ": base files form a cycle: " + chain_text(chain, path));
  }
  if (chain.size() > kMaxBaseDepth)
    throw ParamError(chain.front() + ": more than " + std::to_string(kMaxBaseDepth) +
                     " nested base files: " + chain_text(chain, path));
  Loaded l;
  YAML::Node own = load_mapping(path);
  const YAML::Node& own_const = own;
  if (!own_const["base"]) {
    l.node = own;
    return l;
  }
  const std::string base_spec = own_const["base"].IsScalar() ? own_const["base"].Scalar() : "";
  const std::string base_path = resolve_base(own_const["base"], path);
  chain.push_back(path);
  Loaded b;
  try {
    b = load_with_bases(base_path, chain);
  } catch (const ParamError& e) {
    const std::string what = e.what();
    // Cycle and depth errors already name the whole chain.
    if (what.rfind(chain.front() + ":", 0) == 0) throw;
    throw ParamError(path + ": base '" + base_spec + "': " + what);
  }
  chain.pop_back();
  own.remove("base");
  if (!b.merged) record_origins(b.node, "", base_path, b.origins);
  merge_into(b.node, own, "", path, b.origins);
  b.origins.erase("");
  b.merged = true;
  return b;
}
}  // namespace

ParamReader ParamReader::from_file(const std::string& path) {
  std::vector<std::string> chain;
  Loaded l = load_with_bases(path, chain);
  ParamReader r(l.node, path, "");
  if (l.merged) r.origins_ = std::make_shared<const Origins>(std::move(l.origins));
  return r;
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

std::string ParamReader::source_of(const std::string& key) const {
  if (origins_) {
    const auto it = origins_->find(full_key(key));
    if (it != origins_->end()) return it->second;
  }
  return source_;
}

void ParamReader::fail(const std::string& key, const std::string& what) const {
  // A value a base file gave is reported by the overlay's name and the base's (it is in neither
  // alone as the process sees it).
  const std::string from = source_of(key);
  const std::string where = from == source_ ? "" : " (from " + from + ")";
  throw ParamError(source_ + ": parameter '" + full_key(key) + "'" + where + ": " + what);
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
    out.back().origins_ = origins_;
  }
  return out;
}

ParamReader ParamReader::child(const std::string& key) {
  YAML::Node v = lookup(key, true);
  if (!v.IsMap()) fail(key, "expected a mapping");
  ParamReader c(v, source_, full_key(key));
  c.origins_ = origins_;
  return c;
}

std::string ParamReader::get_path(const std::string& key,
                                  std::optional<std::string> default_value) {
  std::string p = get_string(key, default_value);
  if (p.empty()) return p;
  std::filesystem::path path(p);
  if (path.is_relative()) {
    std::filesystem::path base = std::filesystem::path(source_of(key)).parent_path();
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
