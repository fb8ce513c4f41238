#include "monitor_input.hpp"

#include <cmath>
#include <cstdio>

#include "polibot/core/lcm_decode.hpp"

namespace polibot::demo {

namespace {
bool finite(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}
bool finite_pose(const pose_t& p) {
  return finite(p.position_m, 3) && finite(p.orientation, 4) && finite(p.rpy_rad, 3) &&
         finite(p.velocity_m_s, 3) && finite(p.angular_velocity_rad_s, 3);
}

template <class M>
Reject decode_checked(M& out, const uint8_t* d, int size, bool (*strings_ok)(const uint8_t*, int)) {
  if (!d || size <= 0 || size > kMaxMessageBytes) return Reject::kUndecodable;
  if (strings_ok && !strings_ok(d, size)) return Reject::kUndecodable;
  if (core::decode_lcm(out, d, size) < 0) return Reject::kUndecodable;
  return check(out);
}
}  // namespace

const char* reject_name(Reject r) {
  switch (r) {
    case Reject::kNone:
      return "none";
    case Reject::kUndecodable:
      return "undecodable";
    case Reject::kNonFinite:
      return "non_finite";
    case Reject::kOutOfRange:
      return "out_of_range";
    case Reject::kBadString:
      return "bad_string";
    case Reject::kTime:
      return "time";
    case Reject::kTooMany:
      return "too_many_names";
    default:
      return "?";
  }
}

bool printable(const std::string& s, size_t max_chars, bool non_empty) {
  if (s.size() > max_chars || (non_empty && s.empty())) return false;
  for (unsigned char c : s)
    if (c < 0x20 || c > 0x7E) return false;
  return true;
}

Reject check(const health_t& m) {
  if (!printable(m.process, kMaxNameChars, true) || !printable(m.detail, kMaxDetailChars))
    return Reject::kBadString;
  if (m.state < health_t::STATE_STARTING || m.state > health_t::STATE_FAILED)
    return Reject::kOutOfRange;
  if (m.steps < 0 || m.overruns < 0 || m.max_rss_kb < 0 || m.heap_allocs_in_steps < 0 ||
      m.n_counters < 0)
    return Reject::kOutOfRange;
  if (!std::isfinite(m.cpu_s)) return Reject::kNonFinite;
  if (m.cpu_s < 0) return Reject::kOutOfRange;
  return Reject::kNone;
}

Reject check(const planner_status_t& m) {
  if (!printable(m.reason_detail, kMaxDetailChars)) return Reject::kBadString;
  if (m.state < planner_status_t::STATE_IDLE || m.state > planner_status_t::STATE_NO_PATH)
    return Reject::kOutOfRange;
  if (!finite(m.goal_m, 2) || !std::isfinite(m.distance_to_goal_m)) return Reject::kNonFinite;
  if (m.distance_to_goal_m < 0 || m.n_replans < 0) return Reject::kOutOfRange;
  return Reject::kNone;
}

Reject check(const terrain_class_t& m) {
  if (!printable(m.class_name, kMaxNameChars) || !printable(m.filtered_class_name, kMaxNameChars) ||
      !printable(m.reason_detail, kMaxDetailChars))
    return Reject::kBadString;
  if (m.class_id < terrain_class_t::CLASS_UNKNOWN || m.class_id >= 8 ||
      m.difficulty < terrain_class_t::DIFFICULTY_UNKNOWN ||
      m.difficulty > terrain_class_t::DIFFICULTY_HIGH || m.window_start_utime > m.utime)
    return Reject::kOutOfRange;
  return Reject::kNone;
}

Reject check(const sim_ground_truth_t& m) {
  if (!finite_pose(m.pose) || !std::isfinite(m.distance_travelled_m) || !finite(m.slip, 2))
    return Reject::kNonFinite;
  for (int8_t mat : m.material)
    if (mat < sim_ground_truth_t::MATERIAL_UNKNOWN || mat > sim_ground_truth_t::MATERIAL_SAND)
      return Reject::kOutOfRange;
  if (m.utime < 0) return Reject::kTime;
  return Reject::kNone;
}

Reject check(const suspension_state_t& m) {
  if (!printable(m.status_detail, kMaxDetailChars)) return Reject::kBadString;
  if (m.status < suspension_state_t::STATUS_OK || m.status > suspension_state_t::STATUS_NO_INPUT)
    return Reject::kOutOfRange;
  if (m.status != suspension_state_t::STATUS_OK) return Reject::kNone;  // figures not used
  if (!std::isfinite(m.pitch_predicted_rad) || !std::isfinite(m.pitch_measured_rad))
    return Reject::kNonFinite;
  for (const auto& s : m.side)
    if (!finite(s.tension_n, 2) || !std::isfinite(s.sigma_n)) return Reject::kNonFinite;
  return Reject::kNone;
}

Reject check(const path_t& m) {
  if (m.n_points < 0 || m.n_points > path_t::MAX_POINTS) return Reject::kOutOfRange;
  for (int i = 0; i < m.n_points; ++i)
    if (!std::isfinite(m.x_m[i]) || !std::isfinite(m.y_m[i])) return Reject::kNonFinite;
  return Reject::kNone;
}

Reject check(const pose_t& m) {
  return std::isfinite(m.position_m[0]) && std::isfinite(m.position_m[1]) ? Reject::kNone
                                                                          : Reject::kNonFinite;
}

Reject check(const odometry_state_t& m) {
  if (!printable(m.detail, kMaxDetailChars)) return Reject::kBadString;
  if (m.status < odometry_state_t::STATUS_INITIALIZING ||
      m.status > odometry_state_t::STATUS_DIVERGED || m.hazard_raised < 0)
    return Reject::kOutOfRange;
  if (!finite(m.slip, 2) || !finite(m.track_speed_m_s, 2) || !finite(m.encoder_pose, 3) ||
      !finite(m.encoder_gyro_pose, 3))
    return Reject::kNonFinite;
  return Reject::kNone;
}

Reject decode_and_check(health_t& out, const uint8_t* d, int size) {
  return decode_checked(out, d, size, &core::health_strings_ok);
}
Reject decode_and_check(planner_status_t& out, const uint8_t* d, int size) {
  return decode_checked(out, d, size, &core::planner_status_strings_ok);
}
Reject decode_and_check(terrain_class_t& out, const uint8_t* d, int size) {
  return decode_checked(out, d, size, &core::terrain_class_strings_ok);
}
Reject decode_and_check(sim_ground_truth_t& out, const uint8_t* d, int size) {
  return decode_checked(out, d, size, nullptr);
}
Reject decode_and_check(suspension_state_t& out, const uint8_t* d, int size) {
  return decode_checked(out, d, size, &core::status_detail_strings_ok);
}
Reject decode_and_check(path_t& out, const uint8_t* d, int size) {
  return decode_checked(out, d, size, nullptr);
}
Reject decode_and_check(pose_t& out, const uint8_t* d, int size) {
  return decode_checked(out, d, size, nullptr);
}
Reject decode_and_check(odometry_state_t& out, const uint8_t* d, int size) {
  return decode_checked(out, d, size, &core::status_detail_strings_ok);
}

int64_t InputRejects::count(const std::string& channel, Reject r) const {
  auto it = counts_.find(channel);
  return it == counts_.end() ? 0 : it->second[static_cast<int>(r)];
}

int64_t InputRejects::total() const {
  int64_t n = 0;
  for (const auto& [channel, c] : counts_)
    for (int64_t v : c) n += v;
  return n;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7F) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

JsonWriter::JsonWriter() {
  out_.setf(std::ios::fixed);
  out_.precision(4);
  out_ << "{";
}

void JsonWriter::key(const char* k) {
  bool& first = first_[depth_ < 8 ? depth_ : 7];
  if (depth_ == 1)
    out_ << (first ? "\n  " : ",\n  ");
  else if (!first)
    out_ << ", ";
  first = false;
  out_ << json_string(k) << ": ";
}

JsonWriter& JsonWriter::field(const char* k, double v) {
  key(k);
  if (std::isfinite(v))
    out_ << v;
  else
    out_ << "null";
  return *this;
}

JsonWriter& JsonWriter::field(const char* k, int64_t v) {
  key(k);
  out_ << v;
  return *this;
}

JsonWriter& JsonWriter::field(const char* k, bool v) {
  key(k);
  out_ << (v ? "true" : "false");
  return *this;
}

JsonWriter& JsonWriter::field(const char* k, const std::string& v) {
  key(k);
  out_ << json_string(v);
  return *this;
}

JsonWriter& JsonWriter::begin(const char* k) {
  key(k);
  out_ << "{";
  ++depth_;
  if (depth_ < 8) first_[depth_] = true;
  return *this;
}

JsonWriter& JsonWriter::end() {
  out_ << "}";
  if (depth_ > 1) --depth_;
  return *this;
}

JsonWriter& JsonWriter::begin_array(const char* k) {
  key(k);
  out_ << "[";
  ++depth_;
  if (depth_ < 8) first_[depth_] = true;
  return *this;
}

JsonWriter& JsonWriter::begin_item() {
  bool& first = first_[depth_ < 8 ? depth_ : 7];
  out_ << (first ? "\n    {" : ",\n    {");
  first = false;
  ++depth_;
  if (depth_ < 8) first_[depth_] = true;
  return *this;
}

JsonWriter& JsonWriter::end_array() {
  out_ << (first_[depth_ < 8 ? depth_ : 7] ? "]" : "\n  ]");
  if (depth_ > 1) --depth_;
  return *this;
}

std::string JsonWriter::text() {
  if (!closed_) out_ << "\n}\n";
  closed_ = true;
  return out_.str();
}

}  // namespace polibot::demo
