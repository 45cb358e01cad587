// Report figures as standalone SVG documents (and PNG where a converter is installed), for
// `hopper plot` and the dashboard: discharge curves M(t), rate against outlet width or half-angle,
// C against Bond number. Only the standard library, so the client needs no plotting package.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace hopper::plot {

struct Series {
  enum class Style { line, markers, line_and_markers };

  std::string label;            // empty: left out of the legend
  std::vector<double> x, y;     // points past the shorter of the two are ignored
  std::vector<double> y_error;  // empty, or one ± half-width per point (else ignored)
  // Empty, or a short text per point (else ignored) written beside its marker, e.g. the index
  // of a setting that the report's table describes.
  std::vector<std::string> point_labels;
  Style style = Style::line;
  // Drawn in the previous series' colour, not the cycle's next: a fitted line beside its points.
  bool colour_of_previous = false;
};

// A dashed vertical line across the plot, e.g. the critical half-angle.
struct VerticalMarker {
  double x = 0;
  std::string label;
};

struct Figure {
  std::string title;
  std::string x_label, y_label;  // with units, e.g. "outlet width W_o (m)"
  std::vector<Series> series;    // coloured in order from a ten-colour cycle (colour_of_previous)
  std::vector<VerticalMarker> markers;
  // Fixed axis ranges. Without one the axis spans the data, error bars and vertical markers,
  // rounded out to tick values; a range that is not finite, not increasing or narrower than
  // 1e-9 of its values counts as none. A fixed x range limits an automatic y range to the
  // points it shows.
  std::optional<std::pair<double, double>> x_range, y_range;
  bool y_from_zero = false;  // an automatic y range includes 0
};

// The figure as an SVG 1.1 document of 640 x 420 px. Points with a non-finite coordinate are
// left out (a line breaks there); a figure without any finite point shows its axes and "no data".
std::string render_svg(const Figure& figure);

// Writes render_svg(figure) to `path`, creating its directory. On failure returns false and,
// where `error` is given, says why.
bool write_svg(const Figure& figure, const std::filesystem::path& path, std::string* error);

// The figure's data as CSV, one row per point with a finite x and y: the series' label, x and y in
// the axes' units, and y's error bar where the series has one; a vertical marker is a row of its
// label and x. The header names the axes as the figure labels them; text is quoted, numbers are
// the shortest decimals that read back exactly.
std::string render_csv(const Figure& figure);

// Writes render_csv(figure) to `path`, as write_svg does.
bool write_csv(const Figure& figure, const std::filesystem::path& path, std::string* error);

// Converts `svg` to a PNG beside it (same name, extension .png) at twice the SVG's size with the
// first of rsvg-convert or ImageMagick's convert on PATH that succeeds. Returns whether a PNG was
// written; `note`, where given, says which converter wrote it or why none did. A missing PNG is
// never an error for the caller: the SVG is the figure.
bool write_png_if_possible(const std::filesystem::path& svg, std::string* note);

}  // namespace hopper::plot
