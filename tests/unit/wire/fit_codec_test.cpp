// wire::sweep_runs and wire::to_proto: the server's GetFit reads a sweep's results into runs and
// puts analysis::fit_sweep's answer on the wire. Every number must arrive unchanged.
#include "wire/fit_codec.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "minimal_scene.hpp"
#include "wire/scene_codec.hpp"
#include "wire/scene_values.hpp"

namespace {

namespace v1 = hopper::v1;
using ::testing::HasSubstr;

v1::JobResult succeeded_job(std::int64_t job_id, const dem::RawScene& keys, double rate_kg_s) {
  v1::JobResult r;
  r.mutable_job()->set_job_id(job_id);
  EXPECT_TRUE(wire::scene_from_keys(keys, *r.mutable_scene()).empty());
  const dem::SceneParseResult parsed = wire::parse_wire_scene(r.scene());
  EXPECT_TRUE(parsed.scene);
  if (parsed.scene) *r.mutable_job()->mutable_values() = wire::scene_values(*parsed.scene);
  r.mutable_result()->mutable_summary()->set_discharge_rate_kg_s(rate_kg_s);
  r.mutable_result()->mutable_summary()->set_bulk_density_kg_m3(1500);
  return r;
}

TEST(WireSweepRuns, SucceededJobsBecomeRunsWithTheirScenesQuantities) {
  v1::GetResultsResponse results;
  dem::RawScene dry = hopper_test::minimal_scene_keys();
  *results.add_results() = succeeded_job(1, dry, 0.02);
  v1::JobResult failed;
  failed.mutable_job()->set_job_id(2);
  *failed.mutable_scene() = results.results(0).scene();
  *results.add_results() = failed;  // no result: not a run
  dem::RawScene wet = dry;
  wet["hopper.outlet_width_m"] = "0.012";
  wet["liquid.bond_number"] = "3.5";
  wet["liquid.content"] = "0.01";
  wet["liquid.viscosity_pa_s"] = "0";
  *results.add_results() = succeeded_job(3, wet, 0.015);

  const wire::SweepRuns out = wire::sweep_runs(results);
  ASSERT_EQ(out.error, "");
  ASSERT_EQ(out.runs.size(), 2u);
  EXPECT_EQ(out.runs[0].bond_number, 0.0);
  EXPECT_EQ(out.runs[0].outlet_width_m, 0.01);
  EXPECT_EQ(out.runs[0].half_angle_deg, 60.0);
  EXPECT_EQ(out.runs[0].rate_kg_s, 0.02);
  EXPECT_EQ(out.runs[0].bulk_density_kg_m3, 1500.0);
  EXPECT_EQ(out.runs[0].particle_diameter_m, 0.002);
  EXPECT_EQ(out.runs[0].slot_thickness_m, 0.005);
  EXPECT_EQ(out.runs[0].gravity_m_s2, 9.81);
  EXPECT_EQ(out.runs[1].bond_number, 3.5);
  EXPECT_EQ(out.runs[1].outlet_width_m, 0.012);
  EXPECT_EQ(out.runs[0].seed, 1);  // the schema's default
}

// A parameter that no fit models (here the thickness boundary) is each run's condition, and the
// fits do not pool runs of two conditions.
TEST(WireSweepRuns, RunsOfTwoConditionsAreNotPooledIntoOneFit) {
  v1::GetResultsResponse results;
  const dem::RawScene keys = hopper_test::minimal_scene_keys();
  std::int64_t job = 0;
  for (const char* boundary : {"periodic", "walls"}) {
    for (double width : {0.010, 0.012, 0.014}) {
      dem::RawScene scene = keys;
      scene["hopper.outlet_width_m"] = std::to_string(width);
      scene["hopper.thickness_boundary"] = boundary;
      v1::JobResult r = succeeded_job(++job, scene, width);
      auto add = [&r](const char* key, double value) {
        v1::Parameter* p = r.mutable_job()->add_parameters();
        p->set_key(key);
        p->set_value(value);
      };
      add("hopper.outlet_width_m", width);
      add("hopper.thickness_boundary", std::string(boundary) == "walls" ? 1 : 0);
      add("seed", 1);
      *results.add_results() = r;
    }
  }
  const wire::SweepRuns out = wire::sweep_runs(results);
  ASSERT_EQ(out.runs.size(), 6u);
  EXPECT_EQ(out.runs[0].condition, "hopper.thickness_boundary=periodic");
  EXPECT_EQ(out.runs[5].condition, "hopper.thickness_boundary=walls");

  const analysis::SweepFit mixed = analysis::fit_sweep(out.runs);
  EXPECT_TRUE(mixed.outlet_series.empty());
  EXPECT_EQ(mixed.fitted_runs, 0u);
  ASSERT_EQ(mixed.notes.size(), 1u);
  EXPECT_THAT(mixed.notes[0],
              HasSubstr("the runs differ in parameters that no fit models "
                        "(hopper.thickness_boundary=periodic; hopper.thickness_boundary=walls)"));
  // One condition alone is fitted.
  const std::vector<analysis::SweepRun> periodic(out.runs.begin(), out.runs.begin() + 3);
  EXPECT_EQ(analysis::fit_sweep(periodic).outlet_series.size(), 1u);
}

TEST(WireSweepRuns, AJammedRunIsMarkedAndItsCountsReachTheWire) {
  v1::GetResultsResponse results;
  const dem::RawScene keys = hopper_test::minimal_scene_keys();
  for (std::int64_t job = 1; job <= 3; ++job) {
    dem::RawScene scene = keys;
    scene["hopper.outlet_width_m"] = std::to_string(0.008 + 0.002 * static_cast<double>(job));
    *results.add_results() = succeeded_job(job, scene, 0.01 * static_cast<double>(job));
    results.mutable_results(static_cast<int>(job - 1))
        ->mutable_result()
        ->mutable_summary()
        ->set_status(job == 2 ? v1::RUN_STATUS_JAMMED : v1::RUN_STATUS_COMPLETED);
  }
  const wire::SweepRuns out = wire::sweep_runs(results);
  ASSERT_EQ(out.runs.size(), 3u);
  EXPECT_FALSE(out.runs[0].jammed);
  EXPECT_TRUE(out.runs[1].jammed);
  EXPECT_FALSE(out.runs[2].jammed);

  const v1::SweepFit left_out = wire::to_proto(analysis::fit_sweep(out.runs));
  EXPECT_EQ(left_out.runs(), 2);
  EXPECT_EQ(left_out.jammed_runs(), 1);
  EXPECT_FALSE(left_out.jammed_included());
  const v1::SweepFit included = wire::to_proto(
      analysis::fit_sweep(out.runs, std::nullopt, {}, analysis::JammedRuns::included));
  EXPECT_EQ(included.runs(), 3);
  EXPECT_EQ(included.jammed_runs(), 1);
  EXPECT_TRUE(included.jammed_included());
  ASSERT_EQ(included.beverloo_size(), 1);  // three widths: one outlet series
  EXPECT_EQ(included.beverloo(0).jammed_runs(), 1);
  EXPECT_FALSE(included.beverloo(0).has_free_exponent());
  EXPECT_THAT(included.beverloo(0).free_exponent_error(),
              HasSubstr("at least 4 distinct outlet widths"));
}

// A job from a server older than SceneValues, or whose stored scene no longer parsed when the
// store gave the jobs before them theirs, is named rather than fitted at guessed values.
TEST(WireSweepRuns, AJobWithoutSceneValuesIsNamed) {
  v1::GetResultsResponse results;
  *results.add_results() = succeeded_job(6, hopper_test::minimal_scene_keys(), 0.01);
  v1::JobResult r = succeeded_job(7, hopper_test::minimal_scene_keys(), 0.01);
  r.mutable_job()->clear_values();
  *results.add_results() = r;
  const wire::SweepRuns out = wire::sweep_runs(results);
  EXPECT_TRUE(out.runs.empty());
  EXPECT_THAT(out.error, HasSubstr("job 7 carries no scene values"));
}

constexpr double kD = 0.002, kT = 0.005, kG = 9.81, kRho = 1500;

double law_rate(double c, double k, double width) {
  return c * kRho * std::sqrt(kG) * kT * std::pow(width - k * kD, 1.5);
}

void expect_same(const analysis::FittedParameter& from, const v1::FittedParameter& to) {
  EXPECT_EQ(to.value(), from.value);
  EXPECT_EQ(to.standard_error(), from.standard_error);
  EXPECT_EQ(to.ci95_lower(), from.ci95_lower);
  EXPECT_EQ(to.ci95_upper(), from.ci95_upper);
}

TEST(WireFitToProto, EverySeriesCandidateAndNoteArrivesUnchanged) {
  std::vector<analysis::SweepRun> runs;
  for (double bond : {0.0, 1.0, 3.0, 6.0}) {
    for (double width : {0.010, 0.012, 0.014, 0.016}) {
      for (double scatter : {1.02, 0.99}) {
        runs.push_back({bond, width, 90, law_rate(std::exp(-bond / 4), 1.4, width) * scatter, kRho,
                        kD, kT, kG});
      }
    }
  }
  const analysis::SweepFit fit = analysis::fit_sweep(runs);
  const v1::SweepFit wire = wire::to_proto(fit);

  EXPECT_EQ(wire.runs(), 32);
  ASSERT_EQ(wire.beverloo_size(), 4);
  for (int i = 0; i < 4; ++i) {
    const analysis::OutletSeriesFit& from = fit.outlet_series[static_cast<std::size_t>(i)];
    const v1::OutletSeries& to = wire.beverloo(i);
    EXPECT_EQ(to.bond_number(), from.bond_number);
    EXPECT_EQ(to.half_angle_deg(), 90.0);
    EXPECT_EQ(to.bulk_density_kg_m3(), kRho);
    ASSERT_TRUE(from.beverloo.fit && to.has_beverloo());
    expect_same(from.beverloo.fit->discharge_coefficient, to.beverloo().discharge_coefficient());
    expect_same(from.beverloo.fit->empty_annulus_coefficient,
                to.beverloo().empty_annulus_coefficient());
    EXPECT_EQ(to.beverloo().r_squared(), from.beverloo.fit->r_squared);
    EXPECT_EQ(to.beverloo().weighted(), from.beverloo.fit->weighted);
    ASSERT_TRUE(from.free_exponent.fit && to.has_free_exponent()) << from.free_exponent.error;
    expect_same(from.free_exponent.fit->exponent, to.free_exponent().exponent());
    expect_same(from.free_exponent.fit->discharge_coefficient,
                to.free_exponent().discharge_coefficient());
    expect_same(from.free_exponent.fit->empty_annulus_coefficient,
                to.free_exponent().empty_annulus_coefficient());
    EXPECT_EQ(to.free_exponent().r_squared(), from.free_exponent.fit->r_squared);
    EXPECT_EQ(to.free_exponent_error(), "");
    ASSERT_EQ(to.points_size(), 4);
    for (int p = 0; p < 4; ++p) {
      const auto q = static_cast<std::size_t>(p);
      EXPECT_EQ(to.points(p).outlet_width_m(), from.points[q].outlet_width_m);
      EXPECT_EQ(to.points(p).rate_kg_s(), from.points[q].rate_kg_s);
      ASSERT_TRUE(to.points(p).has_rate_standard_error_kg_s());
      EXPECT_EQ(to.points(p).rate_standard_error_kg_s(), *from.points[q].rate_standard_error_kg_s);
      EXPECT_EQ(to.points(p).replicates(), 2);
      EXPECT_EQ(to.points(p).residual_kg_s(), from.beverloo.fit->residuals_kg_s[q]);
    }
    ASSERT_TRUE(from.coefficient_at_dry_k && from.coefficient_at_dry_k->fit);
    expect_same(from.coefficient_at_dry_k->fit->discharge_coefficient, to.coefficient_at_dry_k());
  }
  ASSERT_TRUE(wire.has_dry_k());
  EXPECT_EQ(wire.dry_k(), *fit.dry_empty_annulus_coefficient());

  ASSERT_TRUE(wire.has_coefficient_vs_bond());
  const auto& outcome = *fit.coefficient_vs_bond;
  const v1::CoefficientVsBond& c = wire.coefficient_vs_bond();
  ASSERT_EQ(c.candidates_size(), 3);
  EXPECT_EQ(c.candidates(0).form(), "linear");
  EXPECT_EQ(c.candidates(1).bond_parameter_name(), "Bo_c");
  ASSERT_TRUE(outcome.selected.has_value() && c.has_selected());
  EXPECT_EQ(static_cast<std::size_t>(c.selected()), *outcome.selected);
  EXPECT_TRUE(c.selected_by_aic());
  const auto& chosen = outcome.candidates[*outcome.selected];
  expect_same(chosen.fit->bond_parameter, c.candidates(c.selected()).bond_parameter());
  EXPECT_EQ(c.candidates(c.selected()).aic(), chosen.fit->aic);
  EXPECT_THAT(c.candidates(c.selected()).residuals(),
              ::testing::ElementsAreArray(chosen.fit->residuals));

  EXPECT_EQ(wire.critical_angle_size(), 0);
  ASSERT_EQ(wire.notes_size(), 1);
  EXPECT_EQ(wire.notes(0), fit.notes[0]);
}

// The critical angle travels with its spread over the seeds.
TEST(WireFitToProto, CriticalAngleCarriesItsSpreadOverTheSeeds) {
  std::vector<analysis::SweepRun> runs;
  for (std::int64_t seed : {1, 2}) {
    for (double angle : {20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0}) {
      const double knee = seed == 1 ? 40 : 50;
      runs.push_back({0, 0.02, angle, 0.05 * (1 + 0.02 * std::max(0.0, knee - angle)), kRho, kD, kT,
                      kG, 0, seed});
    }
  }
  const analysis::SweepFit fit = analysis::fit_sweep(runs);
  ASSERT_EQ(fit.angle_series.size(), 1u);
  ASSERT_TRUE(fit.angle_series[0].critical_angle_ci95_half_width_deg);
  const v1::SweepFit wire = wire::to_proto(fit);
  ASSERT_EQ(wire.critical_angle_size(), 1);
  const v1::AngleSeries& series = wire.critical_angle(0);
  EXPECT_THAT(series.critical_angle_per_seed_deg(),
              ::testing::ElementsAreArray(fit.angle_series[0].critical_angle_per_seed_deg));
  ASSERT_TRUE(series.has_critical_angle_per_seed_mean_deg());
  EXPECT_EQ(series.critical_angle_per_seed_mean_deg(),
            *fit.angle_series[0].critical_angle_per_seed_mean_deg);
  ASSERT_TRUE(series.has_critical_angle_ci95_half_width_deg());
  EXPECT_EQ(series.critical_angle_ci95_half_width_deg(),
            *fit.angle_series[0].critical_angle_ci95_half_width_deg);
  EXPECT_EQ(series.spread_error(), "");
  const auto& line = fit.angle_series[0].broken_line.estimate;
  ASSERT_TRUE(line) << fit.angle_series[0].broken_line.error;
  ASSERT_TRUE(series.has_broken_line());
  EXPECT_EQ(series.broken_line().critical_angle_deg(), line->critical_angle_deg);
  EXPECT_EQ(series.broken_line().plateau_rate_kg_s(), line->plateau_rate_kg_s);
  EXPECT_EQ(series.broken_line().slope_kg_s_per_deg(), line->slope_kg_s_per_deg);
  EXPECT_EQ(series.broken_line().residual_standard_deviation_kg_s(),
            line->residual_standard_deviation_kg_s);
  EXPECT_EQ(series.broken_line().at_search_edge(), line->at_search_edge);
  EXPECT_EQ(series.broken_line().ci95_lower_deg(), line->ci95_lower_deg);
  EXPECT_EQ(series.broken_line().ci95_upper_deg(), line->ci95_upper_deg);
  EXPECT_EQ(series.broken_line().ci95_open_below(), line->ci95_open_below);
  EXPECT_EQ(series.broken_line().ci95_open_above(), line->ci95_open_above);
  EXPECT_EQ(series.broken_line_error(), "");
}

TEST(WireFitToProto, ARefusedBrokenLineCarriesItsReason) {
  std::vector<analysis::SweepRun> runs;
  for (double angle : {30.0, 50.0, 70.0, 90.0}) {
    runs.push_back({0, 0.02, angle, 0.05 + 1e-4 * angle, kRho, kD, kT, kG});
  }
  const analysis::SweepFit fit = analysis::fit_sweep(runs);
  ASSERT_EQ(fit.angle_series.size(), 1u);
  ASSERT_FALSE(fit.angle_series[0].broken_line.estimate);
  const v1::SweepFit wire = wire::to_proto(fit);
  ASSERT_EQ(wire.critical_angle_size(), 1);
  EXPECT_FALSE(wire.critical_angle(0).has_broken_line());
  EXPECT_EQ(wire.critical_angle(0).broken_line_error(), fit.angle_series[0].broken_line.error);
  EXPECT_THAT(wire.critical_angle(0).broken_line_error(),
              ::testing::HasSubstr("does not rise toward small angles"));
}

TEST(WireFitToProto, RefusalsCarryTheirReasons) {
  // Two widths: too few for C and k, and no Bo series for C(Bo).
  std::vector<analysis::SweepRun> runs = {{0, 0.010, 90, 0.02, kRho, kD, kT, kG},
                                          {0, 0.012, 90, 0.03, kRho, kD, kT, kG},
                                          {0, 0.014, 90, 0.04, kRho, kD, kT, kG}};
  runs.pop_back();
  const analysis::SweepFit fit = analysis::fit_sweep(runs);
  const v1::SweepFit wire = wire::to_proto(fit);
  EXPECT_EQ(wire.beverloo_size(), static_cast<int>(fit.outlet_series.size()));
  EXPECT_FALSE(wire.has_coefficient_vs_bond());
  EXPECT_FALSE(wire.has_dry_k());
  ASSERT_EQ(wire.notes_size(), static_cast<int>(fit.notes.size()));
  ASSERT_GE(wire.notes_size(), 1);
  for (int i = 0; i < wire.notes_size(); ++i)
    EXPECT_EQ(wire.notes(i), fit.notes[static_cast<std::size_t>(i)]);
}

}  // namespace
