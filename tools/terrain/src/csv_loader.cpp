#include "csv_loader.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace fs = std::filesystem;
using namespace polibot::proprio;

namespace polibot::terrain {
namespace {

std::string trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t\r\n\""), b = s.find_last_not_of(" \t\r\n\"");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

// One CSV file: named columns, rows with increasing time.
struct Table {
  std::string path;
  std::vector<std::string> names;
  std::vector<std::vector<double>> cols;
  int time_col = -1;
  int64_t rows_bad = 0, rows_not_increasing = 0;
  double median_dt = 0;
  int column(const std::vector<std::string>& aliases) const {
    for (const auto& a : aliases)
      for (size_t i = 0; i < names.size(); ++i)
        if (names[i] == a) return static_cast<int>(i);
    return -1;
  }
  const std::vector<double>& time() const { return cols[time_col]; }
};

bool parse_row(const std::string& line, std::vector<double>& v) {
  std::stringstream ls(line);
  std::string cell;
  size_t c = 0;
  while (std::getline(ls, cell, ',') && c < v.size()) {
    const std::string t = trim(cell);
    char* end = nullptr;
    v[c] = std::strtod(t.c_str(), &end);
    if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(v[c])) return false;
    ++c;
  }
  return c == v.size();
}

Table read_table(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  Table t;
  t.path = path;
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ": empty file");
  std::stringstream hs(line);
  std::string cell;
  while (std::getline(hs, cell, ',')) t.names.push_back(trim(cell));
  t.time_col = t.column({"time", "t", "timestamp", "time_s", "Time"});
  if (t.time_col < 0) throw std::runtime_error(path + ": no time column (time, t, timestamp)");
  t.cols.resize(t.names.size());
  std::vector<double> row(t.names.size());
  while (std::getline(in, line)) {
    if (trim(line).empty()) continue;
    if (!parse_row(line, row)) {
      ++t.rows_bad;
      continue;
    }
    if (!t.cols[t.time_col].empty() && !(row[t.time_col] > t.cols[t.time_col].back())) {
      ++t.rows_not_increasing;
      continue;
    }
    for (size_t c = 0; c < row.size(); ++c) t.cols[c].push_back(row[c]);
  }
  if (t.time().size() < 2) throw std::runtime_error(path + ": fewer than 2 valid rows");
  std::vector<double> dt(t.time().size() - 1);
  for (size_t i = 0; i + 1 < t.time().size(); ++i) dt[i] = t.time()[i + 1] - t.time()[i];
  std::nth_element(dt.begin(), dt.begin() + dt.size() / 2, dt.end());
  t.median_dt = dt[dt.size() / 2];
  return t;
}

// Resamples one column onto monotonically increasing clock instants.
class Resampler {
 public:
  Resampler(const Table* t, int col, double clock_period)
      : t_(t), col_(col), period_(clock_period) {
    box_ = t && t->median_dt * 1.5 < clock_period;  // input > 1.5x faster than the clock
    gap_s_ = t ? std::max(2.5 * t->median_dt, 1.5 * clock_period) : 0;
  }
  bool valid() const { return t_ != nullptr && col_ >= 0; }
  // Value at q; gap set if q lies inside a timestamp gap of this input.
  double at(double q, bool& gap) {
    const auto& T = t_->time();
    const auto& Y = t_->cols[col_];
    while (i_ + 2 < T.size() && T[i_ + 1] < q) ++i_;
    if (T[i_ + 1] - T[i_] > gap_s_ && q > T[i_] && q < T[i_ + 1]) gap = true;
    if (box_) {  // mean of the samples in (q - P/2, q + P/2]
      while (lo_ < T.size() && T[lo_] <= q - period_ / 2) ++lo_;
      double s = 0;
      int n = 0;
      for (size_t j = lo_; j < T.size() && T[j] <= q + period_ / 2; ++j, ++n) s += Y[j];
      if (n > 0) return s / n;
    }
    if (q <= T[i_]) return Y[i_];
    if (q >= T[i_ + 1]) return Y[i_ + 1];
    const double a = (q - T[i_]) / (T[i_ + 1] - T[i_]);
    return Y[i_] + a * (Y[i_ + 1] - Y[i_]);
  }

 private:
  const Table* t_;
  int col_;
  double period_;
  bool box_ = false;
  double gap_s_ = 0;
  size_t i_ = 0, lo_ = 0;
};

struct RunFiles {
  std::string id, imu, pro;
};

// "007" -> "7" for all-digit IDs, else the ID itself.
std::string canonical_id(const std::string& id) {
  if (id.empty() || !std::all_of(id.begin(), id.end(), ::isdigit)) return id;
  const size_t nz = id.find_first_not_of('0');
  return nz == std::string::npos ? "0" : id.substr(nz);
}

bool id_less(const std::string& a, const std::string& b) {
  const bool na = std::all_of(a.begin(), a.end(), ::isdigit) && !a.empty();
  const bool nb = std::all_of(b.begin(), b.end(), ::isdigit) && !b.empty();
  if (na && nb && a.size() != b.size()) return a.size() < b.size();
  return a < b;
}

std::vector<RunFiles> find_runs(const fs::path& cdir, std::vector<std::string>& warnings) {
  std::map<std::string, RunFiles> by_id;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(cdir))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const fs::path& p : files) {
    const std::string n = p.filename().string();
    if (p.extension() != ".csv" || n.size() < 9) continue;
    const std::string kind = n.substr(0, 4), id = n.substr(4, n.size() - 8);
    if (kind != "imu_" && kind != "pro_") continue;
    RunFiles& r = by_id[canonical_id(id)];
    std::string& slot = kind == "imu_" ? r.imu : r.pro;
    if (!slot.empty()) {
      warnings.push_back(p.string() + ": same run as " + slot + " (ID " + id + "), skipped");
      continue;
    }
    slot = p.string();
    r.id = canonical_id(id);
  }
  std::vector<RunFiles> runs;
  for (auto& [id, r] : by_id) {
    if (r.imu.empty() || r.pro.empty()) {
      warnings.push_back((r.imu.empty() ? r.pro : r.imu) + ": no matching " +
                         (r.imu.empty() ? "imu_" : "pro_") + id + ".csv, run skipped");
      continue;
    }
    runs.push_back(r);
  }
  std::sort(runs.begin(), runs.end(),
            [](const RunFiles& a, const RunFiles& b) { return id_less(a.id, b.id); });
  return runs;
}

// The inputs a run provides, by column name.
struct Columns {
  struct Src {
    const Table* t = nullptr;
    int col = -1;
  };
  Src gyro[3], acc[3], vel_l, vel_r, cur_l, pwm_l, bus_l, fx, fz, td;
  uint32_t inputs = 0;
  Columns(const Table& imu, const Table& pro) {
    auto find = [&](const std::vector<std::string>& aliases) {
      for (const Table* t : {&imu, &pro}) {
        const int c = t->column(aliases);
        if (c >= 0) return Src{t, c};
      }
      return Src{};
    };
    gyro[0] = find({"wx", "gyro_x"});
    gyro[1] = find({"wy", "gyro_y"});
    gyro[2] = find({"wz", "gyro_z"});
    acc[0] = find({"ax", "accel_x"});
    acc[1] = find({"ay", "accel_y"});
    acc[2] = find({"az", "accel_z"});
    vel_l = find({"velL", "speed_left"});
    vel_r = find({"velR", "speed_right"});
    cur_l = find({"curL", "current_left"});
    pwm_l = find({"pwmL", "pwm_left"});
    bus_l = find({"voltL", "bus_voltage_left"});
    fx = find({"Fx", "fx"});
    fz = find({"Fz", "fz"});
    td = find({"Td", "td"});
    if (gyro[0].t && gyro[1].t && gyro[2].t) inputs |= kInGyro;
    if (acc[0].t && acc[1].t && acc[2].t) inputs |= kInAccel;
    if (vel_l.t) inputs |= kInSpeedLeft;
    if (vel_r.t) inputs |= kInSpeedRight;
    if (cur_l.t) inputs |= kInCurrent;
    if (pwm_l.t) inputs |= kInPwm;
    if (bus_l.t) inputs |= kInBusVoltage;
    if (fx.t && fz.t && td.t) inputs |= kInLoadCell;
  }
};

PipelineConfig csv_pipeline_config(const ProprioConfig& config, double rate_hz, uint32_t inputs) {
  PipelineConfig pc = config.pipeline;
  const double window_s = config.pipeline.window_samples / config.pipeline.rate_hz;
  const double hop_s = config.pipeline.hop_samples / config.pipeline.rate_hz;
  pc.rate_hz = rate_hz;
  pc.window_samples = static_cast<int>(std::lround(window_s * rate_hz));
  pc.hop_samples = static_cast<int>(std::lround(hop_s * rate_hz));
  pc.required_inputs = inputs;
  return pc;
}

// Streams one run through the pipeline; appends its windows to d.
void process_run(const Table& imu, const Table& pro, int label, const ProprioConfig& config,
                 Dataset& d) {
  const Columns cols(imu, pro);
  const uint32_t inputs = cols.inputs;
  const double period = 1.0 / d.rate_hz;
  const PipelineConfig pc = csv_pipeline_config(config, d.rate_hz, inputs);
  d.window_samples = pc.window_samples;
  d.hop_samples = pc.hop_samples;
  TerrainPipeline pipe(pc, nullptr);
  auto mk = [&](const Columns::Src& s) { return Resampler(s.t, s.col, period); };
  Resampler g[3] = {mk(cols.gyro[0]), mk(cols.gyro[1]), mk(cols.gyro[2])};
  Resampler a[3] = {mk(cols.acc[0]), mk(cols.acc[1]), mk(cols.acc[2])};
  Resampler vl = mk(cols.vel_l), vr = mk(cols.vel_r), cl = mk(cols.cur_l), pw = mk(cols.pwm_l);
  Resampler bu = mk(cols.bus_l), fx = mk(cols.fx), fz = mk(cols.fz), td = mk(cols.td);
  const double t0 = std::max(imu.time().front(), pro.time().front());
  const double t1 = std::min(imu.time().back(), pro.time().back());
  const int64_t n = t1 > t0 ? static_cast<int64_t>(std::floor((t1 - t0) * d.rate_hz)) + 1 : 0;
  std::vector<uint8_t> gap_ring(pc.window_samples, 0);
  int gaps_in_window = 0;
  const int run_id = static_cast<int>(d.run_names.size()) - 1;
  WindowReport rep;
  for (int64_t k = 0; k < n; ++k) {
    const double t = t0 + k * period;
    SignalInputs in;
    in.inputs = inputs;
    bool gap = false;
    auto val = [&](Resampler& r) { return r.valid() ? r.at(t, gap) : 0.0; };
    for (int i = 0; i < 3; ++i) {
      in.gyro_rad_s[i] = val(g[i]);
      in.accel_m_s2[i] = val(a[i]);
    }
    in.speed_rad_s[0] = val(vl);
    in.speed_rad_s[1] = val(vr);
    in.current_a = val(cl);
    in.pwm = val(pw);
    in.bus_v = val(bu);
    in.fx_n = val(fx);
    in.fz_n = val(fz);
    in.td_nm = val(td);
    uint8_t& slot = gap_ring[k % pc.window_samples];
    gaps_in_window += static_cast<int>(gap) - slot;
    slot = gap;
    const int64_t t_us = static_cast<int64_t>(std::llround(t * 1e6));
    if (!pipe.push(in, inputs, t_us, rep)) continue;
    if (rep.data_reason == Reason::kWarmup) {
      ++d.windows_dropped[reason_key(rep.data_reason)];
    } else if (gaps_in_window > 0) {
      ++d.windows_dropped["timestamp_gap"];
    } else if (rep.data_reason != Reason::kOk) {
      ++d.windows_dropped[reason_key(rep.data_reason)];
    } else {
      Window w;
      std::copy(rep.features, rep.features + kNumFeatures, w.features.begin());
      w.label = label;
      w.run = run_id;
      w.start_us = rep.start_us;
      w.end_us = rep.end_us;
      d.windows.push_back(w);
    }
  }
  d.samples += n;
  const uint32_t sig = signals_from_inputs(inputs);
  d.signal_mask = run_id == 0 ? sig : (d.signal_mask & sig);
}

void note_rate(Dataset& d, const std::string& stream, double hz) {
  auto it = d.input_rate_hz.find(stream);
  if (it == d.input_rate_hz.end()) {
    d.input_rate_hz[stream] = {hz, hz};
  } else {
    it->second.first = std::min(it->second.first, hz);
    it->second.second = std::max(it->second.second, hz);
  }
}

void warn_rows(const Table& t, std::vector<std::string>& w) {
  if (t.rows_bad)
    w.push_back(t.path + ": " + std::to_string(t.rows_bad) +
                " rows with a non-numeric cell skipped");
  if (t.rows_not_increasing)
    w.push_back(t.path + ": " + std::to_string(t.rows_not_increasing) +
                " rows with a timestamp not after the previous one skipped");
}

}  // namespace

Dataset dataset_from_csv_dir(const std::string& dir, const ProprioConfig& config, double rate_hz,
                             const Progress& progress) {
  if (!fs::is_directory(dir)) throw std::runtime_error(dir + ": not a directory");
  Dataset d;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory()) d.class_names.push_back(e.path().filename().string());
  std::sort(d.class_names.begin(), d.class_names.end());
  if (d.class_names.size() < 2) throw std::runtime_error(dir + ": needs >= 2 class folders");
  // Read every run first: the window clock may depend on all input rates.
  struct Run {
    int label;
    std::string name;
    Table imu, pro;
  };
  std::vector<Run> runs;
  for (size_t label = 0; label < d.class_names.size(); ++label)
    for (const RunFiles& f : find_runs(fs::path(dir) / d.class_names[label], d.warnings)) {
      Run r{static_cast<int>(label), d.class_names[label] + "/" + f.id, read_table(f.imu),
            read_table(f.pro)};
      warn_rows(r.imu, d.warnings);
      warn_rows(r.pro, d.warnings);
      note_rate(d, "imu", 1.0 / r.imu.median_dt);
      note_rate(d, "pro", 1.0 / r.pro.median_dt);
      runs.push_back(std::move(r));
    }
  if (progress)
    for (const std::string& w : d.warnings) progress("warning: " + w);
  if (runs.empty()) throw std::runtime_error(dir + ": no run (pairs imu_<ID>.csv + pro_<ID>.csv)");
  // Classes are the folders that hold at least one run.
  std::vector<int> remap(d.class_names.size(), -1);
  std::vector<std::string> names;
  for (const Run& r : runs)
    if (remap[r.label] < 0) remap[r.label] = 0;
  for (size_t c = 0; c < remap.size(); ++c) {
    if (remap[c] < 0) {
      d.warnings.push_back(d.class_names[c] + ": class folder without a complete run, left out");
      if (progress) progress("warning: " + d.warnings.back());
      continue;
    }
    remap[c] = static_cast<int>(names.size());
    names.push_back(d.class_names[c]);
  }
  for (Run& r : runs) r.label = remap[r.label];
  d.class_names = names;
  if (d.class_names.size() < 2) throw std::runtime_error(dir + ": runs of fewer than 2 classes");
  d.rate_hz = rate_hz > 0
                  ? rate_hz
                  : std::max<double>(1.0, std::round(std::max(d.input_rate_hz["imu"].second,
                                                              d.input_rate_hz["pro"].second)));
  for (const Run& r : runs) {
    const auto t_start = std::chrono::steady_clock::now();
    d.run_names.push_back(r.name);
    d.run_speed_m_s.push_back(NAN);
    const size_t before = d.windows.size();
    process_run(r.imu, r.pro, r.label, config, d);
    d.extraction_s +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    if (progress)
      progress("dataset: " + r.name + ": " + std::to_string(d.windows.size() - before) +
               " windows (imu " + std::to_string(std::lround(1.0 / r.imu.median_dt)) + " Hz, pro " +
               std::to_string(std::lround(1.0 / r.pro.median_dt)) + " Hz)");
  }
  // Features of signals a run lacks must not be used: zero them everywhere for clarity.
  for (Window& w : d.windows)
    for (int f = 0; f < kNumFeatures; ++f)
      if (!(d.signal_mask & (1u << feature_signal(f)))) w.features[f] = 0;
  return d;
}

}  // namespace polibot::terrain
