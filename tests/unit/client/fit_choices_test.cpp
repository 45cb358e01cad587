// The commands that fit the runs themselves (plot, predict) honour the choices hopper fit sends
// the server: the same form, angle threshold and jammed runs give the same fit as GetFit's
// analysis::fit_sweep.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "analysis/sweep_fit.hpp"
#include "fit_command.hpp"

namespace {

constexpr double kD = 0.002, kT = 0.005, kG = 9.81, kRho = 1500;

// Outlet series at Bo = 0, 1, 2 whose C falls linearly with Bo (k = 1.5 d), and an angle series
// flat at 0.05 kg/s above 40 degrees rising 2% per degree below, with one jammed run.
std::vector<analysis::SweepRun> runs() {
  std::vector<analysis::SweepRun> out;
  for (double bond : {0.0, 1.0, 2.0}) {
    for (double width : {0.010, 0.012, 0.014, 0.016}) {
      const double c = 1.0 - 0.1 * bond;
      const double rate = c * kRho * std::sqrt(kG) * kT * std::pow(width - 1.5 * kD, 1.5);
      out.push_back({bond, width, 90, rate, kRho, kD, kT, kG, bond > 0 ? 0.01 : 0.0});
    }
  }
  for (double angle : {20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0}) {
    const double rate = 0.05 * (1 + 0.02 * std::max(0.0, 40.0 - angle));
    out.push_back({0, 0.02, angle, rate, kRho, kD, kT, kG});
  }
  analysis::SweepRun jammed = out.back();
  jammed.rate_kg_s *= 0.5;
  jammed.jammed = true;
  out.push_back(jammed);
  return out;
}

TEST(ClientFitChoices, TheFormThresholdAndJammedRunsReachTheFit) {
  const std::vector<analysis::SweepRun> all = runs();
  hopper::FitChoices choices;
  choices.form = "power_law";
  choices.angle_threshold = 0.2;
  choices.include_jammed = true;
  const analysis::SweepFit ours = hopper::fit_runs(all, choices);
  analysis::CriticalAngleOptions angle_options;
  angle_options.threshold_fraction = 0.2;
  const analysis::SweepFit servers = analysis::fit_sweep(
      all, analysis::CoefficientBondForm::power_law, angle_options, analysis::JammedRuns::included);
  EXPECT_EQ(ours.fitted_runs, servers.fitted_runs);
  EXPECT_EQ(ours.fitted_runs, all.size());
  ASSERT_TRUE(ours.coefficient_vs_bond && ours.coefficient_vs_bond->selected);
  EXPECT_EQ(ours.coefficient_vs_bond->candidates[*ours.coefficient_vs_bond->selected].form,
            analysis::CoefficientBondForm::power_law);
  EXPECT_FALSE(ours.coefficient_vs_bond->selected_by_aic);
  ASSERT_EQ(ours.angle_series.size(), 1u);
  ASSERT_TRUE(ours.angle_series[0].critical_angle.estimate);
  EXPECT_EQ(ours.angle_series[0].critical_angle.estimate->critical_angle_deg,
            servers.angle_series[0].critical_angle.estimate->critical_angle_deg);
  EXPECT_EQ(ours.angle_series[0].jammed_runs, 1);

  // The defaults are the server's: the best form by AIC, 10%, jammed runs left out.
  const analysis::SweepFit defaults = hopper::fit_runs(all, hopper::FitChoices{});
  EXPECT_EQ(defaults.fitted_runs, all.size() - 1);
  ASSERT_TRUE(defaults.coefficient_vs_bond);
  EXPECT_TRUE(defaults.coefficient_vs_bond->selected_by_aic);
  // 10% above the plateau on a 2%-per-degree rise is 5 degrees below the knee; 20% is 10 (with
  // the jammed run left out of the plateau).
  EXPECT_NEAR(defaults.angle_series[0].critical_angle.estimate->critical_angle_deg, 35.0, 1e-9);
  hopper::FitChoices higher_threshold;
  higher_threshold.angle_threshold = 0.2;
  EXPECT_NEAR(hopper::fit_runs(all, higher_threshold)
                  .angle_series[0]
                  .critical_angle.estimate->critical_angle_deg,
              30.0, 1e-9);
}

}  // namespace
