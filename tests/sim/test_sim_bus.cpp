// End to end over the user-space CAN bus (runs in a private network namespace): the polibot-sim
// process (realtime, 10x) receives MOTOR_CMD frames from this test through a CanTransport and its
// motor-controller firmware drives the tracks; the status frames it sends back decode with the
// codec and report the commanded motor speed.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <string>
#include <thread>

#include "polibot/can/polibot_codec.hpp"
#include "polibot/can_bus/can_transport.hpp"

extern char** environ;

TEST(SimBus, MotorCommandsOverTheBusDriveTheSimulatedMotors) {
  const std::string bus = "udpbus:239.255.76.68:7731";
  auto tx = polibot::can_bus::open_can_transport(bus);
  const std::string exe = std::string(POLIBOT_BINARY_DIR) + "/bin/polibot-sim";
  const std::string scen = std::string(POLIBOT_SOURCE_DIR) + "/sim/scenarios/mars_default.yaml";
  const char* argv[] = {exe.c_str(), "--scenario", scen.c_str(), "--can",    bus.c_str(),
                        "--lcm",     "none",       "--mode",     "realtime", "--speed-factor",
                        "5",         "--duration", "25",         nullptr};
  pid_t pid;
  ASSERT_EQ(posix_spawn(&pid, exe.c_str(), nullptr, nullptr, const_cast<char**>(argv), environ), 0);
  polibot::can::Encoder enc;
  polibot::can::Decoder dec;
  polibot::can::CanFrame rx[64];
  double speed_sum = 0.0;
  int speed_n = 0;
  int status_frames = 0;
  const auto t0 = std::chrono::steady_clock::now();
  auto next = t0;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5)) {
    if (std::chrono::steady_clock::now() >= next) {  // 10 Hz of sim time at 5x = every 20 ms
      polibot::can::MotorCommand cmd{{3.0, 3.0}, true, polibot::can::kModeSpeed};
      polibot::can::CanFrame f;
      ASSERT_TRUE(enc.encode(cmd, f));
      tx->send(f);
      next += std::chrono::milliseconds(20);
    }
    const int n = tx->receive(rx, 64, 5);
    for (int i = 0; i < n; ++i) {
      polibot::can::DecodedFrame d;
      if (dec.decode(rx[i], d) != polibot::can::Reject::None) continue;
      if (d.kind == polibot::can::FrameKind::MotorStatus1) {
        ++status_frames;
        if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(3)) {  // settled
          speed_sum += d.status1.motor_speed_rad_s;
          ++speed_n;
        }
      }
    }
  }
  kill(pid, SIGTERM);
  int st = 0;
  waitpid(pid, &st, 0);
  EXPECT_GT(status_frames, 100);
  // 3 rad/s at the sprocket = 90 rad/s at the motor (gearbox 30), held by the firmware PI.
  ASSERT_GT(speed_n, 10);
  EXPECT_NEAR(speed_sum / speed_n, 90.0, 9.0);
}
