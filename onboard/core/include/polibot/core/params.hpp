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
#include <yaml-cpp/yaml.h>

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

class ParamReader {
 public:
  // Throws ParamError if the file is missing or is not a YAML mapping.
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
  // A path relative to the parameter file's folder becomes absolute.
  std::string get_path(const std::string& key,
                       std::optional<std::string> default_value = std::nullopt);
  // get_path of a file that must exist: a missing file throws ParamError naming the file, the
  // key and the path ("planner.yaml: parameter 'map.dtm': 'maps/x.tif' does not exist").
  std::string get_existing_path(const std::string& key);

  // Throws ParamError listing every key that was present but never read.
  void finish() const;

  const std::string& source() const { return source_; }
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
};

}  // namespace polibot::core
