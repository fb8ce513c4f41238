// The live node runner over real LCM (UDP multicast inside a private network namespace).
#include <gtest/gtest.h>

#include <atomic>
#include <lcm/lcm-cpp.hpp>
#include <polibot/clock_t.hpp>
#include <polibot/health_t.hpp>
#include <thread>
#include <vector>

#include "polibot/core/node_runner.hpp"
#include "polibot/msgs/channels.hpp"

namespace msgs = polibot::msgs;

namespace {

const char* kUrl = "udpm://239.255.76.67:7667?ttl=0";

class CountingNode : public polibot::core::Node {
 public:
  const char* name() const override { return "test_node"; }
  int64_t period_us() const override { return 10000; }
  std::vector<std::string> lcm_channels() const override { return {"TEST_IN"}; }
  void on_lcm(const char*, const uint8_t*, int, int64_t) override { ++received; }
  void step(int64_t now_us, polibot::core::NodeOutputs&) override {
    if (step_times.size() < step_times.capacity()) step_times.push_back(now_us);
  }
  int counters(polibot::core::Counter* out, int max) const override {
    if (max < 1) return 0;
    out[0] = {"received", received.load()};
    return 1;
  }
  std::atomic<int64_t> received{0};
  std::vector<int64_t> step_times = [] {
    std::vector<int64_t> v;
    v.reserve(10000);
    return v;
  }();
};

// The runner's options of these tests: the test network, no mlock, `duration_s` of the clock.
polibot::core::NodeRunnerOptions options(double duration_s, bool sim_clock = false) {
  polibot::core::NodeRunnerOptions opt;
  opt.lcm_url = kUrl;
  opt.sim_clock = sim_clock;
  opt.duration_s = duration_s;
  opt.lock_memory = false;
  return opt;
}

struct HealthListener {
  static void on_health(const lcm_recv_buf_t* rbuf, const char*, void* self) {
    polibot::health_t msg;
    if (msg.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) > 0)
      static_cast<HealthListener*>(self)->messages.push_back(msg);
  }
  std::vector<polibot::health_t> messages;
};

}  // namespace

TEST(NodeRunner, SystemClockStepsPeriodicallyAndPublishesHealth) {
  CountingNode node;
  const polibot::core::NodeRunnerOptions opt = options(2.2);
  lcm::LCM listener(kUrl);
  ASSERT_TRUE(listener.good());
  HealthListener h;
  lcm_subscribe(listener.getUnderlyingLCM(), msgs::kHealth, &HealthListener::on_health, &h);
  std::thread runner([&] { polibot::core::run_node(node, opt); });
  lcm::LCM pub(kUrl);
  for (int i = 0; i < 20; ++i) {
    uint8_t payload[4] = {1, 2, 3, 4};
    pub.publish("TEST_IN", payload, 4);
    listener.handleTimeout(100);
  }
  while (listener.handleTimeout(300) > 0) {
  }
  runner.join();
  while (listener.handleTimeout(50) > 0) {
  }
  // 2.2 s at 100 Hz: about 220 steps, each 10 ms apart on the system clock.
  ASSERT_GT(node.step_times.size(), 150u);
  for (size_t i = 1; i < node.step_times.size(); ++i)
    EXPECT_EQ(node.step_times[i] - node.step_times[i - 1], 10000);
  EXPECT_GE(node.received.load(), 15);
  ASSERT_GE(h.messages.size(), 1u);
  const auto& last = h.messages.back();
  EXPECT_EQ(last.process, "test_node");
  EXPECT_EQ(last.heap_allocs_in_steps, 0);
  EXPECT_GT(last.steps, 50);
  ASSERT_GE(last.n_counters, 1);
  EXPECT_EQ(last.counter_names[0], "received");
}

// A step that stalls (a global replan, a descheduled process) must not lose what arrived
// meanwhile: liblcm keeps 30 messages per subscription by default and drops the rest silently
// (the planner counted 1 of 20 NaN poses on a loaded host); the runner sets each subscription's
// queue to msgs::subscriber_queue_capacity.
class StallingNode : public CountingNode {
 public:
  void step(int64_t, polibot::core::NodeOutputs&) override {
    // Not the first step: liblcm starts its receive thread (which empties the socket into the
    // per-subscription queues) at the runner's first wait for input.
    if (++steps < 10 || stalled.exchange(true)) return;
    in_stall = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(600));
    in_stall = false;
  }
  std::atomic<bool> stalled{false}, in_stall{false};
  int steps = 0;
};

TEST(NodeRunner, MessagesArrivingDuringALongStepAreAllDelivered) {
  StallingNode node;
  const polibot::core::NodeRunnerOptions opt = options(2.0);
  std::thread runner([&] { polibot::core::run_node(node, opt); });
  while (!node.in_stall) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  lcm::LCM pub(kUrl);
  // 17x liblcm's default queue, at 2 kHz (the kernel's socket buffer is not what is tested)
  constexpr int kSent = 500;
  for (int i = 0; i < kSent; ++i) {
    uint8_t payload[4] = {1, 2, 3, 4};
    pub.publish("TEST_IN", payload, 4);
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  const bool sent_within_stall = node.in_stall;
  runner.join();
  ASSERT_TRUE(sent_within_stall) << "the publisher was too slow for the stall; test inconclusive";
  EXPECT_EQ(node.received.load(), kSent);
}

TEST(NodeRunner, SimClockStepsOnSimulatedTime) {
  CountingNode node;
  const polibot::core::NodeRunnerOptions opt = options(0.5, true);  // of simulated time
  std::thread runner([&] { polibot::core::run_node(node, opt); });
  lcm::LCM pub(kUrl);
  // Simulated time runs 10 ms per message, much faster than wall time.
  for (int i = 1; i <= 80 && node.step_times.size() < 51; ++i) {
    polibot::clock_t c;
    c.utime = 1000000 + i * 10000;
    c.realtime_factor = 10;
    pub.publish(msgs::kClock, &c);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  runner.join();
  ASSERT_GE(node.step_times.size(), 40u);
  EXPECT_GE(node.step_times.front(), 1000000);
  for (size_t i = 1; i < node.step_times.size(); ++i)
    EXPECT_EQ(node.step_times[i] - node.step_times[i - 1], 10000);
  // The runner stops after 0.5 s of simulated time.
  EXPECT_LE(node.step_times.back() - node.step_times.front(), 510000);
}

// Issue 16: one POLIBOT_CLOCK far in the future made the old runner step through the gap (and
// count every later, correct clock as "backwards"). Now it is rejected and stepping continues on
// the correct clocks.
TEST(NodeRunner, SimClockIgnoresAFarFutureClock) {
  CountingNode node;
  const polibot::core::NodeRunnerOptions opt = options(0.5, true);
  std::thread runner([&] { polibot::core::run_node(node, opt); });
  lcm::LCM pub(kUrl);
  for (int i = 1; i <= 120 && node.step_times.size() < 51; ++i) {
    polibot::clock_t c;
    c.utime = i == 20 ? 10000000000000LL : 1000000 + i * 10000;
    c.realtime_factor = 10;
    pub.publish(msgs::kClock, &c);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  runner.join();
  ASSERT_GE(node.step_times.size(), 45u);
  for (size_t i = 1; i < node.step_times.size(); ++i)
    EXPECT_EQ(node.step_times[i] - node.step_times[i - 1], 10000);
  // Never beyond the last correct clock that was published.
  EXPECT_LE(node.step_times.back(), 1000000 + 120 * 10000);
  EXPECT_GE(node.step_times.back() - node.step_times.front(), 490000);
}

// A restarted simulator (clock back to near zero): the old runner froze until the old time came
// back. Now ten consistent clocks are a new time base and stepping resumes there.
TEST(NodeRunner, SimClockResynchronisesAfterASimulatorRestart) {
  CountingNode node;
  const polibot::core::NodeRunnerOptions opt = options(1.0, true);
  std::thread runner([&] { polibot::core::run_node(node, opt); });
  lcm::LCM pub(kUrl);
  int64_t t = 50000000;  // 50 s
  for (int i = 1; i <= 300; ++i) {
    if (i == 20) t = 10000;  // the restart
    t += 10000;
    polibot::clock_t c;
    c.utime = t;
    c.realtime_factor = 10;
    pub.publish(msgs::kClock, &c);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  runner.join();
  ASSERT_FALSE(node.step_times.empty());
  EXPECT_LT(node.step_times.back(), 10000000) << "no step after the restart";
  size_t after = 0;
  for (const int64_t s : node.step_times) after += s < 10000000 ? 1 : 0;
  // duration 1 s of node time counts across the restart: 0.19 s before it, the rest after.
  EXPECT_GE(after, 60u);
}
