// `hopper plot ID --out DIR`: the figures of a sweep as SVG (and PNG where a converter is
// installed): M(t) of every run, rate vs outlet width with the Beverloo fits, C vs Bo with the
// C(Bo) fit, rate vs half-angle with the critical angles; each only where the sweep gives it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <ostream>
#include <string>

#include "fit_command.hpp"
#include "plot/svg_plot.hpp"
#include "service_commands.hpp"

namespace hopper {

// The figures draw the fit that `hopper fit` prints for the same choices.
int plot_command(const Connection& connection, std::int64_t sweep_id, const std::string& out_dir,
                 const FitChoices& choices);

// Writes `figure` to `svg`, its data as CSV beside it (same name, .csv) and, where a converter is
// installed, a PNG beside it, saying so on `log`; while `say_png_note` is true a missing PNG's
// reason is said too, once (it is then set false). On failure says why on stderr and returns false.
bool write_figure_files(const plot::Figure& figure, const std::filesystem::path& svg,
                        std::ostream& log, bool& say_png_note);

}  // namespace hopper
