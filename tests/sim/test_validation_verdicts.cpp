// validation_verdicts (issue 15 item 3): a figure's verdict says whether some undocumented
// choice swept in window_sensitivity would bring it within +-35 % of the thesis.
#include <gtest/gtest.h>

#include "polibot/sim/validation.hpp"

namespace polibot::sim {
namespace {

ValidationReport report_with(double ours_u, double ours_l, double swept_u, double swept_l) {
  ValidationReport rep;
  rep.rows.push_back({"ditch", "VA_rms", ours_u, ours_l, 1.0, 1.0});
  rep.sensitivity.push_back({"ditch", "VA_rms", "window_end_margin_m", 0.9, true, ours_u, ours_l});
  rep.sensitivity.push_back(
      {"ditch", "VA_rms", "window_end_margin_m", 0.2, false, swept_u, swept_l});
  rep.sensitivity.push_back({"ditch", "VA_p2p", "output_rate_hz", 20, false, 1.0, 1.0});  // not RMS
  return rep;
}

const FigureVerdict& figure(const ValidationVerdicts& v, const std::string& mode) {
  for (const FigureVerdict& f : v.figures)
    if (f.mode == mode) return f;
  throw std::runtime_error("no figure " + mode);
}

TEST(ValidationVerdicts, WithinAsUsedIsWithin) {
  const ValidationVerdicts v = validation_verdicts(report_with(1.2, 0.9, 3.0, 3.0));
  EXPECT_EQ(figure(v, "unlocked").verdict, "within");
  EXPECT_EQ(figure(v, "locked").verdict, "within");
  EXPECT_EQ(v.within, 2);
}

TEST(ValidationVerdicts, MissReachedBySweptChoiceIsWindow) {
  const ValidationVerdicts v = validation_verdicts(report_with(0.5, 0.5, 0.8, 0.5));
  const FigureVerdict& u = figure(v, "unlocked");
  EXPECT_EQ(u.verdict, "window");
  EXPECT_EQ(u.nearest, "window_end_margin_m=0.2");
  EXPECT_DOUBLE_EQ(u.lowest, 0.5);
  EXPECT_DOUBLE_EQ(u.highest, 0.8);
  EXPECT_EQ(figure(v, "locked").verdict, "model");
  EXPECT_EQ(v.window, 1);
  EXPECT_EQ(v.model, 1);
}

TEST(ValidationVerdicts, MissAtEveryChoiceIsModel) {
  const ValidationVerdicts v = validation_verdicts(report_with(0.2, 2.0, 0.3, 1.9));
  EXPECT_EQ(figure(v, "unlocked").verdict, "model");
  EXPECT_EQ(figure(v, "locked").verdict, "model");
}

TEST(ValidationVerdicts, RatioRangeSpansTheSweptChoices) {
  const ValidationVerdicts v = validation_verdicts(report_with(2.0, 1.0, 0.6, 1.2));
  ASSERT_EQ(v.ratios.size(), 1u);  // the ditch VA ratio (the only goal metric in the rows)
  EXPECT_DOUBLE_EQ(v.ratios[0].highest, 2.0);
  EXPECT_DOUBLE_EQ(v.ratios[0].lowest, 0.5);
}

TEST(ValidationVerdicts, ChoiceCountAppliesOneChoiceWhereItHasARow) {
  ValidationReport rep = report_with(0.5, 0.5, 0.8, 0.5);  // ditch: the 0.2 m margin helps unlocked
  rep.rows.push_back({"step", "VA_rms", 1.0, 3.0, 1.0, 1.0});  // step: no margin row, as used
  const ValidationVerdicts v = validation_verdicts(rep);
  ASSERT_EQ(v.choices.size(), 1u);  // the p2p row is no figure's choice
  EXPECT_EQ(v.choices[0].parameter, "window_end_margin_m");
  EXPECT_DOUBLE_EQ(v.choices[0].value, 0.2);
  EXPECT_EQ(v.choices[0].within, 2);  // ditch unlocked at 0.2 m + step unlocked as used
}

TEST(ValidationVerdicts, NotAGoalFigureIsIgnored) {
  ValidationReport rep = report_with(1.0, 1.0, 1.0, 1.0);
  rep.rows.push_back({"strips_0.1", "VA_rms", 5.0, 5.0, 0.049, NAN});
  rep.rows.push_back({"static", "theta_deg", 4.0, 4.0, 4.02, NAN});
  EXPECT_EQ(validation_verdicts(rep).figures.size(), 2u);
}

// A run that did not get through its window (stalled) measures nothing: its figure is never
// within, its verdict is "incomplete", and a ratio over it is marked incomplete.
TEST(ValidationVerdicts, StalledRunIsIncompleteNotWithin) {
  ValidationReport rep = report_with(1.1, 0.9, 1.0, 1.0);  // both within +-35 % of 1.0
  rep.rows[0].complete_locked = false;
  const ValidationVerdicts v = validation_verdicts(rep);
  EXPECT_EQ(figure(v, "unlocked").verdict, "within");
  EXPECT_EQ(figure(v, "locked").verdict, "incomplete");
  EXPECT_EQ(v.within, 1);
  EXPECT_EQ(v.incomplete, 1);
  const ValidationGoals g = validation_goals(rep.rows);
  EXPECT_EQ(g.rms_figures, 2);
  EXPECT_EQ(g.rms_within, 1);
  ASSERT_EQ(g.ratios.size(), 1u);
  EXPECT_FALSE(g.ratios[0].complete);
}

TEST(ValidationVerdicts, CompletedRunsCountAsBefore) {
  const ValidationReport rep = report_with(1.1, 0.9, 1.0, 1.0);
  const ValidationGoals g = validation_goals(rep.rows);
  EXPECT_EQ(g.rms_within, 2);
  ASSERT_EQ(g.ratios.size(), 1u);
  EXPECT_TRUE(g.ratios[0].complete);
  EXPECT_EQ(validation_verdicts(rep).incomplete, 0);
}

}  // namespace
}  // namespace polibot::sim
