#pragma once
// Input checks and JSON output of polibot-demo-monitor (issue 16: validate at the edge, then
// trust). Every LCM message the monitor reads is decoded into a scratch copy (the string lengths
// checked first, polibot::core::decode_lcm), checked (finite numbers, enumerations and counts in
// range, strings printable ASCII of bounded length, time monotonic within a bound), and only then
// applied; each rejection is counted per channel and reason (InputRejects, in summary.json).
// JsonWriter writes summary.json: strings escaped, non-finite numbers as null.
#include <array>
#include <cstdint>
#include <map>
#include <polibot/health_t.hpp>
#include <polibot/odometry_state_t.hpp>
#include <polibot/path_t.hpp>
#include <polibot/planner_status_t.hpp>
#include <polibot/pose_t.hpp>
#include <polibot/sim_ground_truth_t.hpp>
#include <polibot/suspension_state_t.hpp>
#include <polibot/terrain_class_t.hpp>
#include <sstream>
#include <string>

namespace polibot::demo {

enum class Reject {
  kNone,
  kUndecodable,  // too large, a string length out of the message, or decode() failed
  kNonFinite,    // a NaN or infinite number the monitor uses
  kOutOfRange,   // an enumeration, index or count outside its declared range
  kBadString,    // a string that is empty where a name is needed, too long or not printable
  kTime,         // a time stamp backwards or jumping further than kMaxTimeJumpUs
  kTooMany,      // a new name (process) beyond the bounded table
  kCount
};
const char* reject_name(Reject r);

constexpr int kMaxMessageBytes = 64 * 1024;   // every type the monitor reads is far smaller
constexpr size_t kMaxNameChars = 64;          // process and class names
constexpr size_t kMaxDetailChars = 256;       // reasons and details
constexpr int64_t kMaxTimeJumpUs = 60000000;  // simulation truth: at most 60 s forward per message
constexpr int kMaxProcesses = 32;             // distinct health processes kept
constexpr int kMaxReasons = 32;               // distinct unknown-window reasons kept

// Printable ASCII (0x20..0x7E) only, at most max_chars; empty allowed unless non_empty.
bool printable(const std::string& s, size_t max_chars, bool non_empty = false);

// Semantic checks of a decoded message (kNone when it may be applied).
Reject check(const health_t& m);
Reject check(const planner_status_t& m);
Reject check(const terrain_class_t& m);
Reject check(const sim_ground_truth_t& m);
Reject check(const suspension_state_t& m);
Reject check(const path_t& m);
Reject check(const pose_t& m);
Reject check(const odometry_state_t& m);

// Decodes bytes into `out` (size bound, string layout, decode_lcm) and checks it.
Reject decode_and_check(health_t& out, const uint8_t* d, int size);
Reject decode_and_check(planner_status_t& out, const uint8_t* d, int size);
Reject decode_and_check(terrain_class_t& out, const uint8_t* d, int size);
Reject decode_and_check(sim_ground_truth_t& out, const uint8_t* d, int size);
Reject decode_and_check(suspension_state_t& out, const uint8_t* d, int size);
Reject decode_and_check(path_t& out, const uint8_t* d, int size);
Reject decode_and_check(pose_t& out, const uint8_t* d, int size);
Reject decode_and_check(odometry_state_t& out, const uint8_t* d, int size);

// Rejections per channel and reason (channels are the monitor's own constants: bounded).
class InputRejects {
 public:
  void add(const std::string& channel, Reject r) { ++counts_[channel][static_cast<int>(r)]; }
  int64_t count(const std::string& channel, Reject r) const;
  int64_t total() const;
  const std::map<std::string, std::array<int64_t, static_cast<int>(Reject::kCount)>>& all() const {
    return counts_;
  }

 private:
  std::map<std::string, std::array<int64_t, static_cast<int>(Reject::kCount)>> counts_;
};

// A JSON string literal: quotes, backslash and control characters escaped.
std::string json_string(const std::string& s);

// summary.json writer. Top-level fields one per line, nested objects on the line of their key,
// array items one per line.
//   JsonWriter j; j.field("a", 1.0).begin("b").field("c", "x").end(); j.text();
//   j.begin_array("r").begin_item().field("t", 1.0).end().end_array();
class JsonWriter {
 public:
  JsonWriter();
  JsonWriter& field(const char* key, double v);  // non-finite -> null
  JsonWriter& field(const char* key, int64_t v);
  JsonWriter& field(const char* key, int v) { return field(key, static_cast<int64_t>(v)); }
  JsonWriter& field(const char* key, bool v);
  JsonWriter& field(const char* key, const std::string& v);
  JsonWriter& field(const char* key, const char* v) { return field(key, std::string(v)); }
  JsonWriter& begin(const char* key);  // "key": {
  JsonWriter& end();                   // }
  JsonWriter& begin_array(const char* key);  // "key": [
  JsonWriter& begin_item();                  // { (an object in the open array)
  JsonWriter& end_array();                   // ]
  std::string text();                  // closes the top-level object (once)

 private:
  void key(const char* k);
  std::ostringstream out_;
  int depth_ = 1;
  bool first_[8] = {true, true, true, true, true, true, true, true};
  bool closed_ = false;
};

}  // namespace polibot::demo
