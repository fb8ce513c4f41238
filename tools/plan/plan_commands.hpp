#pragma once
// Subcommands of polibot-plan (tools/plan). Each returns the process exit code and throws
// std::runtime_error for bad arguments.
#include <ctime>
#include <initializer_list>
#include <map>
#include <string>
#include <vector>

namespace polibot::plan_tool {

struct Args {
  Args(int argc, char** argv, int first);
  bool has(const std::string& k) const;
  std::string str(const std::string& k, const std::string& def = "") const;
  // Numbers must be the whole argument and finite ("polibot-plan: --size: 'x' is not a finite
  // number", never "stod").
  double num(const std::string& k, double def = 0, bool required = false) const;
  std::vector<double> nums(const std::string& k, size_t n) const;
  // Throws std::runtime_error naming the first option not in `known` (a mistyped --downsampel
  // must not be ignored silently) and listing the known ones.
  void only(std::initializer_list<const char*> known) const;
  std::map<std::string, std::vector<std::string>> kv;
};

// Writes text to a file; throws std::runtime_error naming the path when it cannot be written.
void write_text_file(const std::string& path, const std::string& text);

int cmd_generate(const Args& args);
int cmd_plan(const Args& args);
int cmd_bench(const Args& args);
int cmd_drive(const Args& args);

}  // namespace polibot::plan_tool
