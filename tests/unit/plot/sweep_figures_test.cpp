// plot::sweep_figures draws the service's fit (GetFit's hopper.v1.SweepFit): every fitted curve
// must be the law evaluated at the constants the fit found, with the measured quantities the
// analysis used, and every point the fit's own. The fits come from analysis::fit_sweep on
// synthetic runs and reach the figures through wire::to_proto, as on the server.
#include "plot/sweep_figures.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "analysis/sweep_fit.hpp"
#include "synthetic_runs.hpp"
#include "wire/fit_codec.hpp"

namespace {

namespace v1 = hopper::v1;
using hopper::plot::Figure;
using hopper::plot::NamedFigure;
using hopper::plot::Series;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

using synthetic::run;

constexpr auto* law_rate = &synthetic::beverloo_rate_kg_s;

const Figure& figure_named(const std::vector<NamedFigure>& figures, const std::string& name) {
  const auto found = std::find_if(figures.begin(), figures.end(),
                                  [&](const NamedFigure& f) { return f.name == name; });
  if (found == figures.end()) throw std::runtime_error("no figure " + name);
  return found->figure;
}

// Outlet series at three Bond numbers (two replicates 1% either side of the law) and a half-angle
// series of the dry runs at one width.
std::vector<analysis::SweepRun> outlet_and_angle_runs() {
  std::vector<analysis::SweepRun> runs;
  for (double bond : {0.0, 2.0, 4.0}) {
    const double c = 0.6 * std::exp(-bond / 4);
    for (double width : {0.010, 0.012, 0.014, 0.016}) {
      runs.push_back(run(bond, width, 90, law_rate(c, 1.4, width) * 1.01));
      runs.push_back(run(bond, width, 90, law_rate(c, 1.4, width) * 0.99));
    }
  }
  for (double angle : {20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0}) {
    runs.push_back(
        run(0, 0.012, angle, law_rate(0.6, 1.4, 0.012) * (1 + 0.02 * std::max(0.0, 40.0 - angle))));
  }
  return runs;
}

TEST(SweepFigures, FittedCurvesAreTheLawsAtTheFitsConstants) {
  const analysis::SweepFit fit = analysis::fit_sweep(outlet_and_angle_runs());
  ASSERT_EQ(fit.outlet_series.size(), 3u);
  ASSERT_EQ(fit.angle_series.size(), 1u);
  const std::vector<NamedFigure> figures =
      hopper::plot::sweep_figures(v1::GetResultsResponse(), wire::to_proto(fit));
  std::vector<std::string> names;
  for (const NamedFigure& f : figures) names.push_back(f.name);
  EXPECT_THAT(names, ElementsAre("discharge-curves", "rate-vs-outlet-width", "coefficient-vs-bond",
                                 "rate-vs-half-angle"));

  // Rate against outlet width: per series its replicate means with their errors, then the
  // Beverloo curve through the series' own setup (bulk density, g, T, d).
  const Figure& outlet = figure_named(figures, "rate-vs-outlet-width");
  ASSERT_EQ(outlet.series.size(), 6u);
  for (std::size_t s = 0; s < fit.outlet_series.size(); ++s) {
    const analysis::OutletSeriesFit& series = fit.outlet_series[s];
    const Series& points = outlet.series[2 * s];
    const Series& curve = outlet.series[2 * s + 1];
    ASSERT_EQ(points.x.size(), series.points.size());
    ASSERT_EQ(points.y_error.size(), series.points.size());
    for (std::size_t i = 0; i < series.points.size(); ++i) {
      EXPECT_EQ(points.x[i], series.points[i].outlet_width_m);
      EXPECT_EQ(points.y[i], series.points[i].rate_kg_s);
      ASSERT_TRUE(series.points[i].rate_standard_error_kg_s);  // two replicates each
      EXPECT_EQ(points.y_error[i], *series.points[i].rate_standard_error_kg_s);
    }
    ASSERT_TRUE(series.beverloo.fit);
    const double c = series.beverloo.fit->discharge_coefficient.value;
    const double k = series.beverloo.fit->empty_annulus_coefficient.value;
    ASSERT_GT(curve.x.size(), 10u);
    for (std::size_t i = 0; i < curve.x.size(); ++i) {
      EXPECT_EQ(curve.y[i], analysis::beverloo_slot_rate_kg_s(c, k, curve.x[i], series.setup));
    }
    EXPECT_THAT(curve.label, HasSubstr("C = "));
  }

  // C against Bo: the C at the dry k of each series, and the selected form's curve.
  const Figure& coefficient = figure_named(figures, "coefficient-vs-bond");
  ASSERT_EQ(coefficient.series.size(), 2u);
  ASSERT_TRUE(fit.coefficient_vs_bond && fit.coefficient_vs_bond->selected);
  const analysis::CoefficientBondCandidate& selected =
      fit.coefficient_vs_bond->candidates[*fit.coefficient_vs_bond->selected];
  EXPECT_THAT(coefficient.series[0].x, ElementsAre(0.0, 2.0, 4.0));
  for (std::size_t s = 0; s < 3; ++s) {
    EXPECT_EQ(coefficient.series[0].y[s],
              fit.outlet_series[s].coefficient_at_dry_k->fit->discharge_coefficient.value);
  }
  const Series& c_curve = coefficient.series[1];
  EXPECT_EQ(c_curve.label, std::string(analysis::to_string(selected.form)) + " fit");
  for (std::size_t i = 0; i < c_curve.x.size(); ++i) {
    EXPECT_EQ(c_curve.y[i],
              analysis::coefficient_at_bond(selected.form, selected.fit->dry_coefficient.value,
                                            selected.fit->bond_parameter.value, c_curve.x[i]));
  }

  // Rate against half-angle: the mean rate at each angle, theta_c's marker, the broken line.
  const Figure& angle = figure_named(figures, "rate-vs-half-angle");
  const analysis::CriticalAngle& estimate = *fit.angle_series[0].critical_angle.estimate;
  ASSERT_EQ(angle.series.size(), 2u);
  ASSERT_EQ(angle.series[0].x.size(), estimate.angles.size());
  for (std::size_t i = 0; i < estimate.angles.size(); ++i) {
    EXPECT_EQ(angle.series[0].x[i], estimate.angles[i].half_angle_deg);
    EXPECT_EQ(angle.series[0].y[i], estimate.angles[i].mean_rate_kg_s);
  }
  ASSERT_EQ(angle.markers.size(), 1u);
  EXPECT_EQ(angle.markers[0].x, estimate.critical_angle_deg);
  const analysis::BrokenLineAngle& line = *fit.angle_series[0].broken_line.estimate;
  EXPECT_THAT(angle.series[1].x, ElementsAre(20.0, line.critical_angle_deg, 90.0));
  EXPECT_EQ(angle.series[1].y[1], line.plateau_rate_kg_s);
}

TEST(SweepFigures, ContentFigureIsTheFittedLineInLnContent) {
  std::vector<analysis::SweepRun> runs;
  for (double content : {0.001, 0.01, 0.05}) {
    for (double scatter : {1.01, 0.99}) {
      analysis::SweepRun r = run(3.5, 0.025, 90, (0.07 - 0.002 * std::log(content)) * scatter);
      r.liquid_content = content;
      runs.push_back(r);
    }
  }
  const analysis::SweepFit fit = analysis::fit_sweep(runs);
  ASSERT_EQ(fit.content_series.size(), 1u);
  const analysis::ContentSeriesFit& series = fit.content_series[0];
  ASSERT_TRUE(series.slope_kg_s_per_ln_content) << series.error;
  const std::vector<NamedFigure> figures =
      hopper::plot::sweep_figures(v1::GetResultsResponse(), wire::to_proto(fit));
  const Figure& figure = figure_named(figures, "rate-vs-liquid-content");
  ASSERT_EQ(figure.series.size(), 2u);
  ASSERT_EQ(figure.series[0].x.size(), series.points.size());
  ASSERT_EQ(figure.series[0].y.size(), series.points.size());
  for (std::size_t i = 0; i < series.points.size(); ++i) {
    EXPECT_EQ(figure.series[0].x[i], std::log10(series.points[i].liquid_content));
    EXPECT_EQ(figure.series[0].y[i], series.points[i].rate_kg_s);
  }
  for (std::size_t i = 0; i < figure.series[1].x.size(); ++i) {
    EXPECT_EQ(figure.series[1].y[i],
              series.intercept_kg_s +
                  series.slope_kg_s_per_ln_content->value * figure.series[1].x[i] * std::log(10.0));
  }
}

// An older server's fit, without the fields the curves need (g, T, d; the angles' mean rates),
// gives the outlet figure its points only and no angle figure, rather than curves drawn from
// zeros or an angle series read past its end.
TEST(SweepFigures, AnOlderServersFitDrawsItsPointsOnly) {
  v1::SweepFit fit = wire::to_proto(analysis::fit_sweep(outlet_and_angle_runs()));
  for (v1::OutletSeries& series : *fit.mutable_beverloo()) {
    series.clear_gravity_m_s2();
    series.clear_slot_thickness_m();
    series.clear_particle_diameter_m();
  }
  for (v1::AngleSeries& series : *fit.mutable_critical_angle()) series.clear_angles();
  const std::vector<NamedFigure> figures =
      hopper::plot::sweep_figures(v1::GetResultsResponse(), fit);
  std::vector<std::string> names;
  for (const NamedFigure& f : figures) names.push_back(f.name);
  EXPECT_THAT(names,
              ElementsAre("discharge-curves", "rate-vs-outlet-width", "coefficient-vs-bond"));
  const Figure& outlet = figure_named(figures, "rate-vs-outlet-width");
  ASSERT_EQ(outlet.series.size(), 3u);
  for (const Series& series : outlet.series) EXPECT_THAT(series.label, HasSubstr("(runs)"));
}

// A form this build does not know (a newer server's answer) leaves the points without a curve.
TEST(SweepFigures, AnUnknownCoefficientFormDrawsNoCurve) {
  v1::SweepFit fit = wire::to_proto(analysis::fit_sweep(outlet_and_angle_runs()));
  ASSERT_TRUE(fit.coefficient_vs_bond().has_selected());
  fit.mutable_coefficient_vs_bond()
      ->mutable_candidates(fit.coefficient_vs_bond().selected())
      ->set_form("quadratic");
  const std::vector<NamedFigure> figures =
      hopper::plot::sweep_figures(v1::GetResultsResponse(), fit);
  const Figure& coefficient = figure_named(figures, "coefficient-vs-bond");
  ASSERT_EQ(coefficient.series.size(), 1u);
  EXPECT_EQ(coefficient.series[0].x.size(), 3u);
}

}  // namespace
