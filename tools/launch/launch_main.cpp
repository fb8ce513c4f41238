// polibot-launch: starts the processes of a stack description, restarts those that die, stops
// them all cleanly on SIGINT/SIGTERM (SIGTERM, then SIGKILL after a grace period).
//
//   polibot-launch STACK.yaml [--bin-dir DIR] [--log-dir DIR]
//
// STACK.yaml:
//   grace_period_s: 3          # SIGTERM -> SIGKILL delay at shutdown
//   stop_when: sim             # optional: when this process exits on its own, stop the stack
//   world: world.yaml          # optional: the one world description of the stack (relative to
//                              # this file, then the config folder); passed as --world to every
//                              # process that reads it (polibot-planner, -suspension, -sim, or
//                              # `world: true`); a process given another --world is an error
//   processes:
//     - name: proprio
//       command: [polibot-proprio, --clock, sim]   # bare names resolve in --bin-dir (build/bin)
//       restart: true          # restart when it dies (default true)
//       max_restarts: 5        # then give up on it
//       required: false        # true: giving up on it (or it dying with restart: false) stops
//                              # the stack; false: the other processes keep running
//       restart_delay_s: 0.5   # first restart delay; doubles per restart (crash-loop backoff)
//       max_restart_delay_s: 10
//       log: proprio.log       # optional: stdout+stderr to this file (relative to --log-dir)
//       env: ["KEY=VALUE"]     # optional extra environment
//       world: true            # optional: pass the stack's --world (default: by program name)
//       sched: normal          # optional Linux scheduling policy of the process: normal
//                              # (SCHED_OTHER, default), batch (SCHED_BATCH: a woken process does
//                              # not preempt the running one) or idle (SCHED_IDLE); no privilege
//                              # needed. A policy the kernel refuses: a warning in the process's
//                              # log, and it runs on the normal one.
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "polibot/core/params.hpp"
#include "polibot/core/resources.hpp"

namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct Process {
  std::string name;
  std::vector<std::string> command;
  std::vector<std::string> env;
  std::string log_path;
  int sched_policy = SCHED_OTHER;  // sched_setscheduler policy, set in the child before exec
  bool restart = true;
  bool required = false;
  int max_restarts = 5;
  double restart_delay_s = 0.5;
  double max_restart_delay_s = 10.0;
  bool restart_pending = false;
  std::chrono::steady_clock::time_point restart_at{};
  pid_t pid = -1;
  int restarts = 0;
  bool finished = false;
};

// The programs that read the world description (gravity, soils, geometry, vehicle).
bool reads_world(const std::vector<std::string>& command) {
  if (command.empty()) return false;
  const std::string exe = std::filesystem::path(command[0]).filename().string();
  return exe == "polibot-planner" || exe == "polibot-suspension" || exe == "polibot-sim";
}

// The stack's `world:` file, resolved beside the stack file, then in the config folder; "" if
// the stack names none (each process then reads the config folder's world.yaml: still one file).
std::string stack_world(polibot::core::ParamReader& r) {
  if (!r.has("world")) return "";
  const std::string w = r.get_string("world");
  const std::filesystem::path beside = std::filesystem::path(r.source()).parent_path() / w;
  if (std::filesystem::path(w).is_absolute()) return w;
  if (std::filesystem::exists(beside))
    return std::filesystem::absolute(beside).lexically_normal().string();
  const std::filesystem::path conf = std::filesystem::path(polibot::core::config_dir()) / w;
  if (!std::filesystem::exists(conf))
    throw polibot::core::ParamError(r.source() + ": world: " + w + " not found (looked in " +
                                    beside.string() + ", " + conf.string() + ")");
  return conf.string();
}

// Appends --world FILE; a process that already names a different world is a configuration error
// (the planner and the suspension estimator must not disagree on gravity, soils or geometry).
void add_world(Process& p, const std::string& world, const std::string& stack_path) {
  for (size_t i = 0; i + 1 < p.command.size(); ++i)
    if (p.command[i] == "--world") {
      if (std::filesystem::weakly_canonical(p.command[i + 1]) !=
          std::filesystem::weakly_canonical(world))
        throw polibot::core::ParamError(stack_path + ": process '" + p.name + "' uses --world " +
                                        p.command[i + 1] + " but the stack's world is " + world);
      return;
    }
  p.command.push_back("--world");
  p.command.push_back(world);
}

// `sched:` of a process: normal | batch | idle (the policies an unprivileged process may take).
int sched_policy(const std::string& v, const std::string& stack_path, const std::string& name) {
  if (v == "normal") return SCHED_OTHER;
  if (v == "batch") return SCHED_BATCH;
  if (v == "idle") return SCHED_IDLE;
  throw polibot::core::ParamError(stack_path + ": process '" + name + "': sched must be normal, " +
                                  "batch or idle, not '" + v + "'");
}

pid_t spawn(const Process& p) {
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    setpgid(0, 0);
    if (!p.log_path.empty()) {
      const int fd = open(p.log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (fd >= 0) {
        dup2(fd, 1);
        dup2(fd, 2);
        close(fd);
      }
    }
    for (const auto& e : p.env) putenv(const_cast<char*>(e.c_str()));
    if (p.sched_policy != SCHED_OTHER) {
      sched_param sp{};  // priority 0: the only one SCHED_BATCH / SCHED_IDLE take
      if (sched_setscheduler(0, p.sched_policy, &sp) != 0)
        std::fprintf(stderr, "polibot-launch: %s: scheduling policy refused (%s); normal policy\n",
                     p.name.c_str(), std::strerror(errno));
    }
    std::vector<char*> argv;
    for (const auto& a : p.command) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    std::fprintf(stderr, "polibot-launch: cannot exec %s: %s\n", argv[0], std::strerror(errno));
    _exit(127);
  }
  setpgid(pid, pid);
  return pid;
}

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("killed by signal ") + strsignal(WTERMSIG(status));
  return "stopped";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help") {
    std::fprintf(stderr, "usage: polibot-launch STACK.yaml [--bin-dir DIR] [--log-dir DIR]\n");
    return argc < 2 ? 2 : 0;
  }
  std::string stack_path = argv[1];
  std::string bin_dir = polibot::core::executable_dir();  // programs installed beside this one
  std::string log_dir = ".";
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--bin-dir" && i + 1 < argc)
      bin_dir = argv[++i];
    else if (a == "--log-dir" && i + 1 < argc)
      log_dir = argv[++i];
    else {
      std::fprintf(stderr, "polibot-launch: unknown argument '%s'\n", a.c_str());
      return 2;
    }
  }

  std::vector<Process> procs;
  double grace_s = 3.0;
  std::string stop_when;
  try {
    auto r = polibot::core::ParamReader::from_file(stack_path);
    grace_s = r.get_double("grace_period_s", 0.1, 60.0, 3.0);
    stop_when = r.get_string("stop_when", std::string());
    const std::string world = stack_world(r);
    for (auto& pr : r.get_map_list("processes")) {
      Process p;
      p.name = pr.get_string("name");
      p.command = pr.get_string_list("command");
      p.restart = pr.get_bool("restart", true);
      p.max_restarts = static_cast<int>(pr.get_int("max_restarts", 0, 1000, 5));
      p.required = pr.get_bool("required", false);
      p.restart_delay_s = pr.get_double("restart_delay_s", 0.0, 600.0, 0.5);
      p.max_restart_delay_s = pr.get_double("max_restart_delay_s", p.restart_delay_s, 3600.0,
                                            std::max(p.restart_delay_s, 10.0));
      const std::string log = pr.get_string("log", std::string());
      if (!log.empty()) p.log_path = (std::filesystem::path(log_dir) / log).string();
      if (pr.has("env")) p.env = pr.get_string_list("env");
      p.sched_policy = sched_policy(pr.get_string("sched", "normal"), stack_path, p.name);
      const bool wants_world = pr.get_bool("world", reads_world(p.command));
      pr.finish();
      if (!world.empty() && wants_world) add_world(p, world, stack_path);
      if (p.command.empty())
        throw polibot::core::ParamError(stack_path + ": process '" + p.name +
                                        "' has an empty command");
      const std::string exe = p.command[0];
      if (exe.find('/') == std::string::npos &&
          std::filesystem::exists(std::filesystem::path(bin_dir) / exe))
        p.command[0] = (std::filesystem::path(bin_dir) / exe).string();
      for (const auto& q : procs)
        if (q.name == p.name)
          throw polibot::core::ParamError(stack_path + ": duplicate process name '" + p.name + "'");
      procs.push_back(p);
    }
    r.finish();
    if (!stop_when.empty()) {
      bool found = false;
      for (const auto& p : procs) found |= p.name == stop_when;
      if (!found)
        throw polibot::core::ParamError(stack_path + ": stop_when names unknown process '" +
                                        stop_when + "'");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "polibot-launch: configuration error: %s\n", e.what());
    return 2;
  }
  std::filesystem::create_directories(log_dir);

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  for (auto& p : procs) {
    p.pid = spawn(p);
    std::printf("[launch] started %s (pid %d): %s\n", p.name.c_str(), p.pid, p.command[0].c_str());
  }
  std::fflush(stdout);
  int exit_code = 0;
  bool stopping = false;
  while (!stopping) {
    if (g_stop) {
      std::printf("[launch] signal received: stopping the stack\n");
      break;
    }
    // Restarts that are due (crash-loop backoff: never in the same instant as the death).
    const auto now = std::chrono::steady_clock::now();
    for (auto& p : procs) {
      if (!p.restart_pending || now < p.restart_at) continue;
      p.restart_pending = false;
      p.pid = spawn(p);
      std::printf("[launch] %s restarted (pid %d)\n", p.name.c_str(), p.pid);
      std::fflush(stdout);
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid <= 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      bool any_running = false;
      for (const auto& p : procs) any_running |= p.pid > 0 || p.restart_pending;
      if (!any_running) break;
      continue;
    }
    for (auto& p : procs) {
      if (p.pid != pid) continue;
      p.pid = -1;
      const bool clean = WIFEXITED(status) && WEXITSTATUS(status) == 0;
      const char* stop_or_continue =
          p.required ? "stopping the stack (required)" : "the rest of the stack keeps running";
      if (p.name == stop_when) {
        std::printf("[launch] %s %s: stopping the stack (stop_when)\n", p.name.c_str(),
                    describe_status(status).c_str());
        if (!clean) exit_code = 1;
        stopping = true;
      } else if (clean || !p.restart) {
        std::printf("[launch] %s %s%s%s\n", p.name.c_str(), describe_status(status).c_str(),
                    clean ? "" : ": ", clean ? "" : stop_or_continue);
        if (!clean) {
          exit_code = 1;
          stopping = p.required;
        }
      } else if (p.restarts >= p.max_restarts) {
        std::printf("[launch] %s %s; restarted %d times already: giving up, %s\n", p.name.c_str(),
                    describe_status(status).c_str(), p.restarts, stop_or_continue);
        exit_code = 1;
        stopping = p.required;
      } else {
        const double delay = std::min(p.max_restart_delay_s,
                                      p.restart_delay_s * std::pow(2.0, std::min(p.restarts, 30)));
        ++p.restarts;
        p.restart_pending = true;
        p.restart_at = std::chrono::steady_clock::now() +
                       std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                           std::chrono::duration<double>(delay));
        std::printf("[launch] %s %s: restart %d/%d in %.2f s\n", p.name.c_str(),
                    describe_status(status).c_str(), p.restarts, p.max_restarts, delay);
      }
    }
    std::fflush(stdout);
  }
  // Shutdown: SIGTERM every process group, SIGKILL what is left after the grace period.
  for (auto& p : procs)
    if (p.pid > 0) kill(-p.pid, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(grace_s);
  while (std::chrono::steady_clock::now() < deadline) {
    bool any = false;
    for (auto& p : procs) {
      if (p.pid <= 0) continue;
      int status = 0;
      if (waitpid(p.pid, &status, WNOHANG) == p.pid) {
        std::printf("[launch] %s stopped (%s)\n", p.name.c_str(), describe_status(status).c_str());
        p.pid = -1;
      } else {
        any = true;
      }
    }
    if (!any) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (auto& p : procs) {
    if (p.pid <= 0) continue;
    std::printf("[launch] %s did not stop in %.1f s: SIGKILL\n", p.name.c_str(), grace_s);
    kill(-p.pid, SIGKILL);
    waitpid(p.pid, nullptr, 0);
  }
  std::printf("[launch] restarts:");
  for (const auto& p : procs) std::printf(" %s=%d", p.name.c_str(), p.restarts);
  std::printf("\n");
  return exit_code;
}
