#include "terrain_dataset.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <polibot/sim_ground_truth_t.hpp>
#include <sstream>
#include <stdexcept>

#include "polibot/msgs/channels.hpp"

namespace fs = std::filesystem;
using namespace polibot::proprio;

namespace polibot::terrain {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t\r\n\""), b = s.find_last_not_of(" \t\r\n\"");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

}  // namespace

std::vector<int> Dataset::available_features() const {
  std::vector<int> f;
  for (int i = 0; i < kNumFeatures; ++i)
    if (signal_mask & (1u << feature_signal(i))) f.push_back(i);
  return f;
}

int64_t Dataset::dropped_total() const {
  int64_t n = 0;
  for (const auto& [k, v] : windows_dropped) n += v;
  return n;
}

std::string reason_key(Reason r) {
  std::string k = reason_name(r);
  for (char& c : k)
    if (c == ' ' || c == '-') c = '_';
  if (k == "warm_up") k = "warmup";
  return k;
}

void Dataset::append(const Dataset& o) {
  if (class_names.empty()) {
    *this = o;
    return;
  }
  if (o.class_names != class_names || o.window_samples != window_samples ||
      o.hop_samples != hop_samples || o.rate_hz != rate_hz)
    throw std::runtime_error("dataset append: classes or window differ");
  const int base = static_cast<int>(run_names.size());
  run_names.insert(run_names.end(), o.run_names.begin(), o.run_names.end());
  run_speed_m_s.insert(run_speed_m_s.end(), o.run_speed_m_s.begin(), o.run_speed_m_s.end());
  signal_mask &= o.signal_mask;
  for (Window w : o.windows) {
    w.run += base;
    windows.push_back(w);
  }
  for (const auto& [k, v] : o.windows_dropped) windows_dropped[k] += v;
  for (const auto& [k, r] : o.input_rate_hz) {
    auto it = input_rate_hz.find(k);
    if (it == input_rate_hz.end()) {
      input_rate_hz[k] = r;
    } else {
      it->second.first = std::min(it->second.first, r.first);
      it->second.second = std::max(it->second.second, r.second);
    }
  }
  warnings.insert(warnings.end(), o.warnings.begin(), o.warnings.end());
  extraction_s += o.extraction_s;
  samples += o.samples;
}

void Dataset::save_csv(const std::string& path) const {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << "# polibot-terrain dataset v2\n";
  out << "# classes=";
  for (size_t i = 0; i < class_names.size(); ++i) out << (i ? "," : "") << class_names[i];
  out << "\n# runs=";
  char buf[64];
  for (size_t i = 0; i < run_names.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.17g", run_speed_m_s[i]);
    out << (i ? "," : "") << run_names[i] << "@" << buf;
  }
  out << "\n# signal_mask=" << signal_mask << "\n# window_samples=" << window_samples
      << "\n# hop_samples=" << hop_samples;
  std::snprintf(buf, sizeof buf, "%.17g", rate_hz);
  out << "\n# rate_hz=" << buf << "\n# windows_dropped=";
  bool first_reason = true;
  for (const auto& [k, v] : windows_dropped) {
    out << (first_reason ? "" : ",") << k << ":" << v;
    first_reason = false;
  }
  out << "\n# input_rate_hz=";
  first_reason = true;
  for (const auto& [k, r] : input_rate_hz) {
    std::snprintf(buf, sizeof buf, "%.17g:%.17g", r.first, r.second);
    out << (first_reason ? "" : ",") << k << ":" << buf;
    first_reason = false;
  }
  out << "\n# samples=" << samples;
  std::snprintf(buf, sizeof buf, "%.17g", extraction_s);
  out << "\n# extraction_s=" << buf << "\n";
  const std::vector<int> feats = available_features();
  out << "run,label,start_us,end_us";
  char name[8];
  for (int f : feats) {
    feature_name(f, name);
    out << "," << name;
  }
  out << "\n";
  for (const Window& w : windows) {
    out << w.run << "," << w.label << "," << w.start_us << "," << w.end_us;
    for (int f : feats) {
      std::snprintf(buf, sizeof buf, "%.17g", w.features[f]);  // round-trips exactly
      out << "," << buf;
    }
    out << "\n";
  }
}

Dataset Dataset::load_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open dataset");
  Dataset d;
  std::string line;
  std::map<std::string, std::string> meta;
  std::vector<int> feats;
  while (std::getline(in, line)) {
    if (line.rfind("# ", 0) == 0) {
      const size_t eq = line.find('=');
      if (eq != std::string::npos) meta[line.substr(2, eq - 2)] = line.substr(eq + 1);
      continue;
    }
    if (line.rfind("run,", 0) == 0) {
      std::stringstream ss(line);
      std::string cell;
      for (int i = 0; i < 4; ++i) std::getline(ss, cell, ',');
      while (std::getline(ss, cell, ',')) {
        const int f = parse_feature_name(trim(cell).c_str());
        if (f < 0) throw std::runtime_error(path + ": bad feature column " + cell);
        feats.push_back(f);
      }
      continue;
    }
    if (trim(line).empty()) continue;
    std::stringstream ss(line);
    std::string cell;
    Window w;
    std::getline(ss, cell, ',');
    w.run = std::stoi(cell);
    std::getline(ss, cell, ',');
    w.label = std::stoi(cell);
    std::getline(ss, cell, ',');
    w.start_us = std::stoll(cell);
    std::getline(ss, cell, ',');
    w.end_us = std::stoll(cell);
    for (int f : feats) {
      if (!std::getline(ss, cell, ',')) throw std::runtime_error(path + ": short row");
      w.features[f] = std::strtod(cell.c_str(), nullptr);
    }
    d.windows.push_back(w);
  }
  auto split = [](const std::string& s) {
    std::vector<std::string> v;
    std::stringstream ss(s);
    std::string c;
    while (std::getline(ss, c, ',')) v.push_back(c);
    return v;
  };
  if (!meta.count("classes") || !meta.count("window_samples"))
    throw std::runtime_error(path + ": not a polibot-terrain dataset (header missing)");
  d.class_names = split(meta["classes"]);
  for (const std::string& r : split(meta["runs"])) {
    const size_t at = r.rfind('@');
    d.run_names.push_back(r.substr(0, at));
    d.run_speed_m_s.push_back(at == std::string::npos ? NAN
                                                      : std::strtod(r.c_str() + at + 1, nullptr));
  }
  d.signal_mask = static_cast<uint32_t>(std::stoul(meta["signal_mask"]));
  d.window_samples = std::stoi(meta["window_samples"]);
  d.hop_samples = std::stoi(meta["hop_samples"]);
  d.rate_hz = std::strtod(meta["rate_hz"].c_str(), nullptr);
  for (const std::string& kv : split(meta["windows_dropped"])) {  // "reason:n"
    const size_t c = kv.rfind(':');
    if (c == std::string::npos)
      throw std::runtime_error(path + ": bad windows_dropped entry " + kv);
    d.windows_dropped[kv.substr(0, c)] = std::stoll(kv.substr(c + 1));
  }
  for (const std::string& kv : split(meta["input_rate_hz"])) {  // "stream:min:max"
    const size_t c2 = kv.rfind(':'), c1 = c2 == std::string::npos ? c2 : kv.rfind(':', c2 - 1);
    if (c1 == std::string::npos) throw std::runtime_error(path + ": bad input_rate_hz entry " + kv);
    d.input_rate_hz[kv.substr(0, c1)] = {std::strtod(kv.c_str() + c1 + 1, nullptr),
                                         std::strtod(kv.c_str() + c2 + 1, nullptr)};
  }
  d.samples = std::stoll(meta["samples"]);
  d.extraction_s = std::strtod(meta["extraction_s"].c_str(), nullptr);
  for (const Window& w : d.windows)
    if (w.label < 0 || w.label >= static_cast<int>(d.class_names.size()) || w.run < 0 ||
        w.run >= static_cast<int>(d.run_names.size()))
      throw std::runtime_error(path + ": window with bad label or run");
  return d;
}

const std::vector<std::string>& sim_class_names() {
  static const std::vector<std::string> names = {"paved", "gravel", "sand"};  // MATERIAL_* order
  return names;
}

bool parse_candump_line(const std::string& line, can::CanFrame& f) {
  // "(1700000000.123456) vcan0 110#0011223344556677"
  const size_t lp = line.find('('), rp = line.find(')');
  if (lp == std::string::npos || rp == std::string::npos || rp < lp) return false;
  const std::string ts = line.substr(lp + 1, rp - lp - 1);
  const size_t dot = ts.find('.');
  if (dot == std::string::npos) return false;
  std::string frac = ts.substr(dot + 1);
  frac = (frac + "000000").substr(0, 6);
  f.timestamp_us = std::stoll(ts.substr(0, dot)) * 1000000 + std::stoll(frac);
  std::stringstream ss(line.substr(rp + 1));
  std::string iface, body;
  ss >> iface >> body;
  const size_t hash = body.find('#');
  if (hash == std::string::npos) return false;
  const std::string id = body.substr(0, hash);
  f.flags = id.size() > 3 ? can::CanFrame::kFlagExtended : 0;
  f.id = static_cast<uint32_t>(std::stoul(id, nullptr, 16));
  std::string data = body.substr(hash + 1);
  if (!data.empty() && (data[0] == 'R' || data[0] == 'r')) {
    f.flags |= can::CanFrame::kFlagRemote;
    f.dlc = 0;
    return true;
  }
  if (data.size() % 2 != 0 || data.size() > 16) return false;
  f.dlc = static_cast<uint8_t>(data.size() / 2);
  for (int i = 0; i < 8; ++i) f.data[i] = 0;
  for (int i = 0; i < f.dlc; ++i)
    f.data[i] = static_cast<uint8_t>(std::stoul(data.substr(2 * i, 2), nullptr, 16));
  return true;
}

void replay_frames(const std::vector<can::CanFrame>& frames, const ProprioConfig& config,
                   const Model* model, const std::function<void(int64_t)>& on_tick,
                   const std::function<void(const WindowReport&)>& on_window) {
  if (frames.empty()) return;
  CanSampler sampler(config.sampler);
  TerrainPipeline pipe(config.pipeline, model);
  const int64_t period = static_cast<int64_t>(std::llround(1e6 / config.pipeline.rate_hz));
  size_t i = 0;
  WindowReport rep;
  SignalInputs in;
  const int64_t t_end = frames.back().timestamp_us;
  for (int64_t tick = frames.front().timestamp_us; tick <= t_end; tick += period) {
    while (i < frames.size() && frames[i].timestamp_us <= tick) sampler.on_frame(frames[i++]);
    if (on_tick) on_tick(tick);
    uint32_t ever = 0;
    sampler.sample(tick, in, ever);
    if (pipe.push(in, ever, tick, rep)) on_window(rep);
  }
}

std::vector<SimRun> read_manifest(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open manifest");
  std::vector<SimRun> runs;
  std::string line;
  const fs::path base = fs::path(path).parent_path();
  while (std::getline(in, line)) {
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    std::stringstream ss(t);
    SimRun r;
    std::string speed;
    ss >> r.candump_path >> r.lcm_path >> speed;
    if (r.lcm_path.empty()) throw std::runtime_error(path + ": line needs 'candump lcm [speed]'");
    auto abs = [&](std::string& p) {
      if (fs::path(p).is_relative()) p = (base / p).lexically_normal().string();
    };
    abs(r.candump_path);
    abs(r.lcm_path);
    r.speed_m_s = speed.empty() ? NAN : std::stod(speed);
    r.name = fs::path(r.candump_path).stem().string();
    runs.push_back(r);
  }
  return runs;
}

Dataset dataset_from_sim_run(const SimRun& run, const ProprioConfig& config) {
  std::vector<can::CanFrame> frames;
  {
    std::ifstream in(run.candump_path);
    if (!in) throw std::runtime_error(run.candump_path + ": cannot open candump log");
    std::string line;
    can::CanFrame f;
    while (std::getline(in, line))
      if (parse_candump_line(line, f)) frames.push_back(f);
    std::stable_sort(frames.begin(), frames.end(),
                     [](const can::CanFrame& a, const can::CanFrame& b) {
                       return a.timestamp_us < b.timestamp_us;
                     });
  }
  // Ground truth: (utime, material left, material right), in time order.
  std::vector<std::array<int64_t, 3>> truth;
  {
    lcm::LogFile log(run.lcm_path, "r");
    if (!log.good()) throw std::runtime_error(run.lcm_path + ": cannot open LCM log");
    const lcm::LogEvent* ev;
    while ((ev = log.readNextEvent()) != nullptr) {
      if (ev->channel != msgs::kSimTruth) continue;
      sim_ground_truth_t msg;
      if (msg.decode(ev->data, 0, ev->datalen) < 0) continue;
      truth.push_back({msg.utime, msg.material[0], msg.material[1]});
    }
    std::stable_sort(truth.begin(), truth.end());
  }
  if (truth.empty()) throw std::runtime_error(run.lcm_path + ": no POLIBOT_SIM_TRUTH messages");
  Dataset d;
  d.class_names = sim_class_names();
  d.run_names.push_back(run.name);
  d.run_speed_m_s.push_back(run.speed_m_s);
  d.signal_mask = signals_from_inputs(kAllInputs);
  d.window_samples = config.pipeline.window_samples;
  d.hop_samples = config.pipeline.hop_samples;
  d.rate_hz = config.pipeline.rate_hz;
  std::vector<int> sample_label(d.window_samples, -1);  // ring of per-sample labels
  int64_t n = 0;
  size_t ti = 0;
  const int nclass = static_cast<int>(d.class_names.size());
  const auto t_start = std::chrono::steady_clock::now();
  replay_frames(
      frames, config, nullptr,
      [&](int64_t tick) {
        while (ti + 1 < truth.size() && truth[ti + 1][0] <= tick) ++ti;
        int label = -1;
        if (truth[ti][0] <= tick && truth[ti][1] == truth[ti][2] && truth[ti][1] >= 0 &&
            truth[ti][1] < nclass)
          label = static_cast<int>(truth[ti][1]);
        sample_label[n % d.window_samples] = label;
        ++n;
      },
      [&](const WindowReport& rep) {
        if (rep.data_reason != Reason::kOk) {
          ++d.windows_dropped[reason_key(rep.data_reason)];
          return;
        }
        const int l = sample_label[0];
        for (int v : sample_label)
          if (v != l || v < 0) {
            ++d.windows_dropped["mixed_ground_truth"];
            return;
          }
        Window w;
        std::copy(rep.features, rep.features + kNumFeatures, w.features.begin());
        w.label = l;
        w.run = 0;
        w.start_us = rep.start_us;
        w.end_us = rep.end_us;
        d.windows.push_back(w);
      });
  d.extraction_s = seconds_since(t_start);
  d.samples = n;
  return d;
}

}  // namespace polibot::terrain
