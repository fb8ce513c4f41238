#pragma once
// Validation against the thesis (issue 3 item 7, issue 15): runs the thesis scenarios (static,
// bump 0.55, ditch 0.1, step 0.5, ISO F 0.5, strips 0.1 / 0.2) with the suspension unlocked and
// locked in lockstep, computes the thesis metrics from the hull CoG motion sampled at the IMU rate
// (100 Hz velocity differences, the signal an on-board IMU gives) inside a window around the
// obstacle, and writes them side by side with the thesis values read at run time from
// thesis-reference.json. Metric windows and definitions: validation.cpp; what the thesis does not
// document (window end and start, the output rate, the ditch length, the ISO F band and
// realisation) is also swept (window_sensitivity) so a reader sees how much a figure depends on
// that choice. Optionally one PNG per scenario (time series, thesis RMS levels).
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace polibot::sim {

struct ValidationOptions {
  std::string scenario_dir;    // folder with bump.yaml, ditch.yaml, ...
  std::string params_path;     // polibot_sim.yaml
  std::string reference_json;  // thesis-reference.json
  bool reduced = false;        // shorter ISO run, no ditch-length / ISO F sweeps (make test)
  bool verbose = true;         // print the table to stdout
  std::string png_dir;         // non-empty: write <png_dir>/validate_<scenario>.png
  // Variants for the trade-off table of polibot-bench-sim (defaults: as the files say).
  double physics_dt_s = -1.0;  // > 0: override every scenario's physics step
  int implicit_arms = -1;      // 0 / 1: override the params file's vehicle.implicit_arms
  bool sensitivity = true;     // window sweeps (full runs: + ditch length, ISO F band and seed)
  // Non-empty: only these scenarios ("static", "bump", "ditch", "step", "iso_f", "strips_0.1",
  // "strips_0.2"); an unknown name throws std::invalid_argument before anything runs.
  std::vector<std::string> only;
};

struct ValidationRow {
  std::string scenario, metric;
  double unlocked, locked, th_unlocked, th_locked;
  // False when that run did not get through its window (it stalled, or the scenario ended
  // first): its figure is then over a stuck rover, counts as not within and has the verdict
  // "incomplete".
  bool complete_unlocked = true, complete_locked = true;
};

// How one metric moves with an undocumented choice (window end margin / lead, output rate, ditch
// length, ISO F band and seed).
struct SensitivityRow {
  std::string scenario, metric, parameter;
  double value;  // the parameter's value, in the unit its name ends with (_m, _hz, ...)
  bool chosen;   // the value the main table uses
  double unlocked, locked;
};

// The goals of issue 15 as the rows give them: the RMS figures of Tables 4.14-4.17 within +-35 %
// of the thesis, the unlocked / locked RMS ratio of bump BA, ditch VA, step VA and ISO F VA (the
// suspension lowers the RMS where it is < 1), and the largest deviation from Table 4.7.
struct SuspensionRatio {
  std::string scenario, metric;
  double ours, thesis;   // unlocked / locked
  bool complete = true;  // both runs got through their windows (else the ratio measures nothing)
};
struct ValidationGoals {
  int rms_within = 0, rms_figures = 0;  // within +-35 % of the thesis, of the figures compared
  double static_max_deviation_pct = NAN;
  std::vector<SuspensionRatio> ratios;
};
ValidationGoals validation_goals(const std::vector<ValidationRow>& rows);

struct ValidationReport;

// Whether a miss is the window's or the model's (issue 15 item 3): every RMS figure of the goal
// against the range it takes over the undocumented choices that window_sensitivity sweeps, one
// at a time (window end and start, output rate, ditch length, ISO F window, band and seed).
// A reduced report sweeps fewer choices, so its ranges are narrower.
struct FigureVerdict {
  std::string scenario, metric, mode;  // metric as in the rows (..._rms); mode unlocked / locked
  double ours, thesis;                 // the main table's figure and the thesis's
  double lowest, highest;              // over the value used and every swept choice
  std::string verdict;  // "within" (+-35 % as used), "window" (within at some swept choice),
                        // "model" (at none: the window cannot explain the miss)
  std::string nearest;  // the choice that comes nearest the thesis: "parameter=value"
};
// The unlocked / locked ratio of a goal metric over the same choices (both runs at each).
struct RatioRange {
  std::string scenario, metric;
  double lowest, highest;
};
// One swept choice applied to every figure it applies to (the others as used): how many of
// the figures are then within +-35 %, i.e. whether one window explains several misses at once.
struct ChoiceCount {
  std::string parameter;
  double value;
  int within;
};
struct ValidationVerdicts {
  std::vector<FigureVerdict> figures;
  std::vector<RatioRange> ratios;
  std::vector<ChoiceCount> choices;                       // in the order the sweeps first give them
  int within = 0, window = 0, model = 0, incomplete = 0;  // counts of the verdicts
};
ValidationVerdicts validation_verdicts(const ValidationReport& report);

// Where a transient's RMS comes from: the share of a figure's mean square (sum of the squared
// deviations from the window's mean) in each phase of the obstacle crossing, by the position x
// of A, i.e. of the first and last road wheels W3 / W6: approach (W3 before the obstacle), front
// (W3 over it), straddle (W3 past it, W6 not yet on it; "front+rear" when the obstacle is longer
// than the wheelbase: both over it), rear (W6 over it), out (W6 past it). Shares of one figure
// sum to 1 (0 each for a flat signal).
struct PhaseShare {
  std::string scenario, metric, phase;
  double x0_m, x1_m;        // the phase's span of x_A
  double unlocked, locked;  // share of the mean square, 0..1
};
// Pure helper: share of sum((s - mean(s))^2) in each interval [edges[k], edges[k+1]) of x
// (edges ascending; samples outside every interval count in none). Returns edges.size() - 1
// shares (all 0 when the signal is constant or empty). Throws std::invalid_argument when x and
// s differ in length.
std::vector<double> mean_square_shares(const std::vector<double>& x, const std::vector<double>& s,
                                       const std::vector<double>& edges);

// How much the unlocked suspension works: the share of a run's window (the samples its figures
// are computed from) during which each spring of the left side sits at its top-out (within
// kTopOutMarginM of L_max: extended against the arm's travel stop, i.e. that arm carries its load
// through the stop, not the spring). Issue 15's diagnosis: in the shipped reconstruction the
// front spring S3 does this for most of every ride run.
constexpr double kTopOutMarginM = 0.0005;
struct SpringTopOut {
  std::string scenario;
  double share[3];  // S1 (bogie), S2 (rear), S3 (front), 0..1, unlocked run
};

// A run that did not reach the end of its window (x of A): the rover stalled on the obstacle or
// the scenario's duration ran out first. An open-ended window (ISO F) counts as incomplete when
// the rover averaged under half the commanded speed over it; its x_end_m is then NaN.
struct IncompleteWindow {
  std::string scenario, mode;  // mode: unlocked / locked
  double x_reached_m;          // farthest x of A after reaching the speed (NaN: never at speed)
  double x_end_m;              // the window's end
};

struct ValidationReport {
  bool reduced = false;
  std::vector<IncompleteWindow> incomplete_windows;
  double realtime_factor = 0.0;  // lockstep, wall clock, over all runs
  double cpu_realtime_factor = 0.0;
  std::vector<ValidationRow> rows;
  std::vector<SensitivityRow> sensitivity;
  std::vector<PhaseShare> phases;     // bump, ditch, step (the obstacle crossings)
  std::vector<SpringTopOut> top_out;  // every dynamic scenario
  // Static run's rest loads N3..N6 (left side), N: whether the rover rests on its four road
  // wheels as the thesis's baseline does (section 4.2.2, n_cont = 4). NaN without a static run.
  double static_normal_load_n[4] = {NAN, NAN, NAN, NAN};
  // Physics step of each scenario's main runs, s (the scenario's physics_dt_s, or --physics-dt).
  std::vector<std::pair<std::string, double>> physics_dt_s;
};

// Runs the scenarios. Throws on missing files.
ValidationReport validate_against_thesis(const ValidationOptions& options);
// The JSON document: realtime_factor, reduced, physics_dt_s.<name>,
// scenarios.<name>.<metric>_{unlocked,locked,thesis_unlocked,thesis_locked},
// static_normal_load_n[4], window_sensitivity[], phases[] (PhaseShare), spring_top_out[]
// (SpringTopOut), goals (validation_goals; plus figures[] and figure_verdicts from
// validation_verdicts, and lowest / highest per ratio).
std::string validation_json(const ValidationReport& report);
void print_validation_table(const ValidationReport& report);

// validate_against_thesis + the table on stdout when verbose; returns validation_json.
std::string run_validation(const ValidationOptions& options);

}  // namespace polibot::sim
