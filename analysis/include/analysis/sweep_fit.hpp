// The fits of a whole sweep (docs/physics.md, Correlations), from its runs: the Beverloo slot law
// per Bond number, the modified Beverloo C(Bo), and the critical half-angle per Bond number. One
// implementation, used by the client's `hopper fit` and `hopper demo`.
//
// Replicates (runs that differ only in their seed) are averaged first: a point's rate is the mean
// over its replicates, and its standard error the replicates' standard deviation over sqrt(n)
// when there are at least two (the honest uncertainty, see discharge_rate.hpp); single runs carry
// none, and a group whose points do not all carry one is fitted unweighted.
//
// A jammed run (an arch over the outlet stopped its flow) is left out of every fit unless asked
// for: its rate was measured while the arch formed, so it includes the slowdown before it and
// would bias the fits low. Each series says how many of its runs jammed, and the whole fit how
// many were left out.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "analysis/beverloo.hpp"
#include "analysis/critical_angle.hpp"
#include "analysis/modified_beverloo.hpp"

namespace analysis {

// One finished run of a sweep, with the quantities of its scene the fits need.
struct SweepRun {
  double bond_number = 0;  // 0 for a dry run
  double outlet_width_m = 0;
  double half_angle_deg = 0;
  double rate_kg_s = 0;
  double bulk_density_kg_m3 = 0;
  double particle_diameter_m = 0;
  double slot_thickness_m = 0;  // the hopper thickness T
  double gravity_m_s2 = 0;
  double liquid_content = 0;  // bridge volume over particle volume V/V_p; 0 for a dry run
  std::int64_t seed = 0;      // the fill's seed: runs that differ only in it are replicates
  bool jammed = false;        // the run ended in an arch over the outlet
  // The sweep's other varied parameters, which no fit models ("hopper.thickness_m=0.005"): the
  // fits pool runs of one condition only, so a sweep of several is not fitted.
  std::string condition{};
};

enum class JammedRuns { excluded, included };

// Runs of one Bond number, liquid content and half-angle: the outlet-width series.
struct OutletSeriesFit {
  double bond_number = 0;
  double liquid_content = 0;
  double half_angle_deg = 0;
  std::vector<BeverlooPoint> points;  // replicate means, by outlet width
  std::vector<int> replicates;        // runs averaged into each point
  SlotBeverlooSetup setup;            // bulk density: the mean over the series' runs
  BeverlooFitOutcome beverloo;        // C and k both fitted
  // C, k and the exponent n fitted together: whether the law's 3/2 holds on this series.
  BeverlooFreeExponentFitOutcome free_exponent;
  // C with k held at the cohesionless value (the modified Beverloo's first stage); set when a
  // cohesionless k exists at this half-angle.
  std::optional<DischargeCoefficientFitOutcome> coefficient_at_dry_k;
  int jammed_runs = 0;  // of this series: left out of its fit, or fitted with the rest if included
};

// Runs of one Bond number, liquid content and outlet width: the half-angle series.
struct AngleSeriesFit {
  double bond_number = 0;
  double liquid_content = 0;
  double outlet_width_m = 0;
  CriticalAngleOutcome critical_angle;  // from the replicate means at each angle
  // The breakpoint of the broken line through every run, with its bootstrap interval.
  BrokenLineAngleOutcome broken_line;
  // The replicates' spread of theta_c: theta_c estimated from each seed's runs alone, for every
  // seed that ran every angle of the series (by seed, ascending), and with two or more of them
  // their mean and its 95% half-width t(0.975, n - 1) s / sqrt(n), degrees. The mean of the
  // seeds' estimates is not critical_angle's estimate from the mean rates (the threshold crossing
  // is not linear in the rates), so the interval belongs to the mean. Absent with fewer than two
  // such seeds or where a seed's own estimate is refused; spread_error then says which.
  std::vector<double> critical_angle_per_seed_deg;
  std::optional<double> critical_angle_per_seed_mean_deg;
  std::optional<double> critical_angle_ci95_half_width_deg;
  std::string spread_error;
  int jammed_runs = 0;  // of this series: left out of its fit, or fitted with the rest if included
};

// The replicate mean of the runs at one liquid content.
struct ContentPoint {
  double liquid_content = 0;  // V/V_p
  double rate_kg_s = 0;
  std::optional<double> rate_standard_error_kg_s;  // over the replicates; none for a single run
  int replicates = 0;
};

// Runs of one Bond number, outlet width and half-angle at 3 or more liquid contents, and the
// least-squares slope of the rate against ln(V/V_p) over all of their runs: how much the rate
// changes, kg/s, per e-fold of liquid. Its 95% interval (Student t, runs - 2 degrees of freedom)
// says whether the trend is resolved; with fewer than 3 runs it is absent and error says why.
struct ContentSeriesFit {
  double bond_number = 0;
  double outlet_width_m = 0;
  double half_angle_deg = 0;
  std::vector<ContentPoint> points;  // by content
  std::optional<FittedParameter> slope_kg_s_per_ln_content;
  double intercept_kg_s =
      0;  // the line's rate at ln(V/V_p) = 0, with the slope: W = a + b ln(V/V_p)
  std::string error;
  int jammed_runs = 0;  // of this series: left out of its fit, or fitted with the rest if included
};

struct SweepFit {
  std::vector<OutletSeriesFit> outlet_series;    // series with at least 3 outlet widths
  std::vector<AngleSeriesFit> angle_series;      // series with at least 4 half-angles
  std::vector<ContentSeriesFit> content_series;  // series with at least 3 liquid contents
  // The series whose k is the cohesionless k held fixed for C(Bo), as an index into
  // outlet_series: the series of the smallest Bond number (0 when the sweep has dry runs) at the
  // same half-angle.
  std::optional<std::size_t> dry_k_series;
  // That series' k, multiples of d.
  std::optional<double> dry_empty_annulus_coefficient() const;
  std::optional<CoefficientBondFitOutcome> coefficient_vs_bond;  // set with 3 or more Bo values
  // The half-angle and liquid content of the series whose C make the C(Bo) curve.
  double coefficient_vs_bond_half_angle_deg = 0;
  double coefficient_vs_bond_liquid_content = 0;
  std::vector<std::string> notes;  // what could not be fitted from this sweep, and why
  std::size_t fitted_runs = 0;     // the runs the fits read
  JammedRuns jammed = JammedRuns::excluded;
  int jammed_runs = 0;  // of the whole sweep: left out of every fit, or fitted if included
};

SweepFit fit_sweep(std::span<const SweepRun> runs,
                   std::optional<CoefficientBondForm> forced_form = std::nullopt,
                   const CriticalAngleOptions& angle_options = {},
                   JammedRuns jammed = JammedRuns::excluded);

}  // namespace analysis
