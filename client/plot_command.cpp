#include "plot_command.hpp"

#include <iostream>

#include "fit_command.hpp"
#include "plot/svg_plot.hpp"
#include "plot/sweep_figures.hpp"

namespace hopper {

int plot_command(const Connection& connection, std::int64_t sweep_id, const std::string& out_dir,
                 const FitChoices& choices) {
  const auto results = fetch_results(connection, sweep_id, "plot");
  if (!results) return 1;
  const auto fit = fetch_fit(connection, sweep_id, choices, "plot");
  if (!fit) return 1;

  int written = 0;
  bool say_png_note = true;
  for (const auto& [name, figure] : plot::sweep_figures(*results, *fit)) {
    if (!write_figure_files(figure, std::filesystem::path(out_dir) / (name + ".svg"), std::cout,
                            say_png_note))
      return 1;
    ++written;
  }
  return written > 0 ? 0 : 1;
}

bool write_figure_files(const plot::Figure& figure, const std::filesystem::path& svg,
                        std::ostream& log, bool& say_png_note) {
  std::string error;
  std::filesystem::path csv = svg;
  csv.replace_extension(".csv");
  if (!plot::write_svg(figure, svg, &error) || !plot::write_csv(figure, csv, &error)) {
    std::cerr << "error: " << error << '\n';
    return false;
  }
  std::string note;
  const bool png = plot::write_png_if_possible(svg, &note);
  log << "wrote " << svg.string() << (png ? " (and .png)" : "") << ", its data in "
      << csv.filename().string() << '\n';
  if (!png && say_png_note) {
    log << "  " << note << '\n';
    say_png_note = false;
  }
  return true;
}

}  // namespace hopper
