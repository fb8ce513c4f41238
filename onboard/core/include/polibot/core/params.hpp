#pragma once
// Validated YAML parameters. Every process reads one YAML file at start; every key is declared
// with its type and range. Unknown keys, missing keys, wrong types and out-of-range values throw
// ParamError naming the file and the full key path. Never read parameters per tick.
//
//   ParamReader r = ParamReader::from_file("proprio.yaml");
//   double window_s = r.get_double("window_s", 0.1, 60.0);
//   int hop = r.get_int("hop_samples", 1, 10000, 50);        // optional, default 50
//   ParamReader svm = r.child("svm");  std::string f = svm.get_string("model_file");
//   svm.finish(); r.finish();                                  // throws on unknown keys
//
// Overlays (from_file only): a file whose top level has `base: FILE` is that base file with the
// rest of the file deep-merged on top, so a site or a run changes a few keys of a shipped file
// without a copy of it:
//   base: planner.yaml                 # the shipped file of the config folder
//   replan: {terrain_feedback: false}  # every other key as in the base
// - FILE: absolute as given; relative: beside the overlay file, else in the config folder
//   (config_dir()), else in the share folder (share_dir()); the first regular file wins.
// - The base may itself have a `base:` (at most 8 nested bases); a file met twice on the chain
//   is a cycle. A missing base, a base that is not a mapping (or has a syntax error), a cycle and
//   a too deep chain throw ParamError naming the overlay and the base (cycle: the whole chain).
// - Merge: mappings merge key by key, recursively; a scalar, a list or a null in the overlay
//   replaces the base's value whole (lists are never concatenated; there is no key deletion).
// - `base` is consumed (finish() does not list it); every other key is checked as usual, so an
//   unknown key in the overlay or in a base is still rejected by finish(), and a key given twice
//   in either file is an error.
// - Relative paths (get_path, get_existing_path, source_of for resolve_resource) resolve beside
//   the file that gave the value: a path from the base stays relative to the base's folder, one
//   the overlay sets is relative to the overlay's. source() stays the overlay file (messages
//   name it; a value from a base is reported as "(from BASE)").
// - from_string does not read `base:` (no folder to resolve it from): it is an unknown key there.
#include <yaml-cpp/yaml.h>

#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace polibot::core {

class ParamError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
// Full key ("map.dtm", "list[2].file") -> the file of an overlay chain that gave its value.
using ParamOrigins = std::map<std::string, std::string>;
}  // namespace detail

class ParamReader {
 public:
  // Throws ParamError if the file (or a base of it) is missing, is not a regular file or is not
  // a YAML mapping; merges its `base:` chain (see the file comment).
  static ParamReader from_file(const std::string& path);
  static ParamReader from_string(const std::string& yaml_text, const std::string& source_name);
  ParamReader(YAML::Node node, std::string source, std::string prefix);

  // Required (no default) or optional (with default) scalars, range-checked, inclusive.
  double get_double(const std::string& key, double min, double max,
                    std::optional<double> default_value = std::nullopt);
  int64_t get_int(const std::string& key, int64_t min, int64_t max,
                  std::optional<int64_t> default_value = std::nullopt);
  bool get_bool(const std::string& key, std::optional<bool> default_value = std::nullopt);
  std::string get_string(const std::string& key,
                         std::optional<std::string> default_value = std::nullopt);
  // One of the allowed strings.
  std::string get_enum(const std::string& key, const std::vector<std::string>& allowed,
                       std::optional<std::string> default_value = std::nullopt);
  // A list of numbers; expected_size < 0 means any length >= 1.
  std::vector<double> get_double_list(const std::string& key, double min, double max,
                                      int expected_size = -1);
  // A list of strings (e.g. a command line).
  std::vector<std::string> get_string_list(const std::string& key);
  // A list of mappings; each element must be finish()ed too. Element keys read "key[i].sub".
  std::vector<ParamReader> get_map_list(const std::string& key);
  // A nested mapping. The child must be finish()ed too.
  ParamReader child(const std::string& key);
  bool has(const std::string& key) const;
  // A path relative to the folder of the file that gave the value (source_of) becomes absolute.
  std::string get_path(const std::string& key,
                       std::optional<std::string> default_value = std::nullopt);
  // get_path of a file that must exist: a missing file throws ParamError naming the file, the
  // key and the path ("planner.yaml: parameter 'map.dtm': 'maps/x.tif' does not exist").
  std::string get_existing_path(const std::string& key);

  // Throws ParamError listing every key that was present but never read.
  void finish() const;

  const std::string& source() const { return source_; }
  // The file that gave `key`'s value: the base file for a value an overlay did not set, else
  // source(). For resolve_resource's base folder of a path key.
  std::string source_of(const std::string& key) const;
  std::string full_key(const std::string& key) const;
  // Throws ParamError "<file>: parameter '<full key>': <what>" (for checks done by the caller,
  // e.g. a loader's error about the file a path key names).
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;

 private:
  YAML::Node lookup(const std::string& key, bool required);

  YAML::Node node_;
  std::string source_;
  std::string prefix_;
  std::set<std::string> read_keys_;
  // Null unless the file had a base: then the origin of every value (shared with children).
  std::shared_ptr<const detail::ParamOrigins> origins_;
};

}  // namespace polibot::core
