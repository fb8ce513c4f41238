// polibot-plan: offline planning tool (generate / plan / bench / drive, see the usage text).
#include <cstdio>
#include <exception>
#include <string>

#include "plan_commands.hpp"

int main(int argc, char** argv) {
  using namespace polibot::plan_tool;
  const char* usage =
      "usage: polibot-plan generate --seed N --out DIR [--size M] [--resolution M]\n"
      "       polibot-plan plan (--dem FILE | --map FILE.map) --start X Y --goal X Y --json FILE "
      "[--png PREFIX] [--no-shorten]\n"
      "                         [--materials FILE] [--pixel-size M] [--png-scale M] [--downsample "
      "K]\n"
      "                         [--alpha DEG] [--headings N] [--weights W1 W2 W3 W4]\n"
      "                         [--progress-after S]   (phase lines + memory per cell after S s "
      "CPU)\n"
      "       polibot-plan bench (--map FILE.map [--scen FILE.scen] | --random N [--density D] | "
      "--maze N) --json FILE [--budget S] [--png PREFIX] [--no-ompl]\n"
      "       polibot-plan drive --seed N --out DIR [--rocks K] [--max-steps S]\n"
      "                          [--patch-keyframe-s S]   (0: full patches only, the default)\n";
  if (argc < 2) {
    std::fputs(usage, stderr);
    return 2;
  }
  try {
    const std::string cmd = argv[1];
    Args args(argc, argv, 2);
    if (cmd == "generate") return cmd_generate(args);
    if (cmd == "plan") return cmd_plan(args);
    if (cmd == "bench") return cmd_bench(args);
    if (cmd == "drive") return cmd_drive(args);
    std::fputs(usage, stderr);
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "polibot-plan: %s\n", e.what());
    return 1;
  }
}
