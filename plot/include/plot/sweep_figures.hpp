// A sweep's report figures, as `hopper plot` writes them and the dashboard serves them: M(t) of
// every run, rate against outlet width with the Beverloo fits, C against Bo with the C(Bo) fit,
// rate against half-angle with the critical angles, rate against liquid content; each only where
// the sweep gives it.
#pragma once

#include <string>
#include <vector>

#include "hopper/v1/fit.pb.h"
#include "hopper/v1/service.pb.h"
#include "plot/svg_plot.hpp"

namespace hopper::plot {

struct NamedFigure {
  std::string name;  // a file stem: "rate-vs-outlet-width"
  Figure figure;
};

// The figures of `results` (their curves) and of `fit`, the service's fit of the same results
// (GetFit's answer), so that a figure shows the numbers `hopper fit` prints.
std::vector<NamedFigure> sweep_figures(const hopper::v1::GetResultsResponse& results,
                                       const hopper::v1::SweepFit& fit);

}  // namespace hopper::plot
