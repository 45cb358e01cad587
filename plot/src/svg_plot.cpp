#include "plot/svg_plot.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <string_view>
#include <system_error>

#include "text/markup.hpp"
#include "text/number_text.hpp"

namespace hopper::plot {
namespace {

constexpr double kWidthPx = 640, kHeightPx = 420;
constexpr double kMarginTopPx = 40, kMarginTopUntitledPx = 16;
constexpr double kMarginBottomPx = 56, kMarginRightPx = 16;
constexpr double kTickFontPx = 11, kLabelFontPx = 13, kTitleFontPx = 15, kLegendFontPx = 12;
constexpr double kBoldWidthFactor = 1.1;  // bold glyphs are wider than the average estimate
constexpr double kTitleEdgePx = 8;        // the least gap between the title and the document's edge
constexpr double kMarkerLabelLinePx = 15;  // a vertical marker label's line, below the one before
constexpr double kTickLengthPx = 5;
constexpr double kMarkerRadiusPx = 3, kCapHalfWidthPx = 3;
// Lines are clipped a little outside the frame so that the SVG clip path, not the geometry,
// makes the visible cut (no gap at the frame); this also keeps far-away points from turning
// into huge coordinates.
constexpr double kClipSlackPx = 4;
// Narrower x tick spacing than this crowds the labels; y labels are one line high.
constexpr double kMinXTickSpacingPx = 70, kMinYTickSpacingPx = 45;
constexpr double kLegendRowPx = 18, kLegendSwatchPx = 22, kLegendPaddingPx = 6;
constexpr double kLegendGapPx = 6;  // between swatch and label
// Beside the plot the legend takes at most this width; inside it, at most this share of the
// plot's width and height.
constexpr double kLegendOutsideMaxWidthPx = 220, kLegendInsideMaxShare = 0.5;

// Tableau 10: hues that stay apart on screen, in print and for most colour-blind readers. A
// series past the tenth reuses a colour, dashed.
constexpr std::array<const char*, 10> kColours = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                                                  "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
                                                  "#bcbd22", "#17becf"};

using text::escape_markup;

bool is_utf8_lead_byte(char c) {
  return (static_cast<unsigned char>(c) & 0xC0) != 0x80;
}

std::size_t character_count(std::string_view text) {
  return static_cast<std::size_t>(std::count_if(text.begin(), text.end(), is_utf8_lead_byte));
}

// There are no font metrics here: sans-serif text averages about 0.58 em per character (digits
// a little more, lower case a little less), and the layout reserves room from that.
constexpr double kAverageCharacterEm = 0.58;

double text_width_px(std::string_view text, double font_px) {
  return kAverageCharacterEm * font_px * static_cast<double>(character_count(text));
}

// `text` cut to `max_characters` (an ellipsis included), never inside a UTF-8 sequence.
std::string truncated(const std::string& text, std::size_t max_characters) {
  if (character_count(text) <= max_characters) return text;
  std::size_t kept = 0;
  std::size_t end = 0;
  for (; end < text.size(); ++end) {
    if (is_utf8_lead_byte(text[end]) && kept++ == max_characters - 1) break;
  }
  std::string cut = text.substr(0, end);
  cut += "\u2026";
  return cut;
}

// Pixel coordinates to 0.1 px: finer is invisible and would triple the size of long curves.
std::string px(double value) {
  const double tenths = std::round(value * 10);
  if (tenths == 0) return "0";  // never "-0"
  char buffer[32];
  const auto result =
      std::to_chars(buffer, buffer + sizeof buffer, tenths / 10, std::chars_format::fixed, 1);
  std::string text(buffer, result.ptr);
  if (text.ends_with(".0")) text.resize(text.size() - 2);
  return text;
}

// Removes the zeros that end a decimal fraction, and the point if nothing follows it.
void strip_trailing_zeros(std::string& number) {
  if (number.find('.') == std::string::npos) return;
  number.erase(number.find_last_not_of('0') + 1);
  if (number.ends_with('.')) number.pop_back();
}

// Multiples of `step` (1, 2 or 5 x 10^e) as a reader expects them: plain decimals while they
// stay short (0.008, 1500), otherwise scientific with the digits the step needs ("2.5e-5").
std::vector<std::string> tick_labels(const std::vector<double>& ticks, double step) {
  const int step_exponent = static_cast<int>(std::floor(std::log10(step) + 1e-9));
  double largest = 0;
  for (const double tick : ticks) largest = std::max(largest, std::abs(tick));
  const bool plain = largest < 1e6 && step_exponent >= -4;
  std::vector<std::string> labels;
  for (const double tick : ticks) {
    if (tick == 0) {
      labels.emplace_back("0");
      continue;
    }
    char buffer[64];
    std::string label;
    if (plain) {
      const auto result = std::to_chars(buffer, buffer + sizeof buffer, tick,
                                        std::chars_format::fixed, std::max(0, -step_exponent));
      label.assign(buffer, result.ptr);
      strip_trailing_zeros(label);
    } else {
      const int tick_exponent = static_cast<int>(std::floor(std::log10(std::abs(tick))));
      const auto result =
          std::to_chars(buffer, buffer + sizeof buffer, tick, std::chars_format::scientific,
                        std::max(0, tick_exponent - step_exponent));
      const std::string_view text(buffer, static_cast<std::size_t>(result.ptr - buffer));
      const std::size_t e = text.find('e');
      label = std::string(text.substr(0, e));
      strip_trailing_zeros(label);
      // "e-05" and "e+06" read better as "e-5" and "e6".
      std::string_view exponent = text.substr(e + 1);
      const bool negative = exponent.front() == '-';
      exponent.remove_prefix(1);
      while (exponent.size() > 1 && exponent.front() == '0') exponent.remove_prefix(1);
      label += negative ? "e-" : "e";
      label += exponent;
    }
    labels.push_back(std::move(label));
  }
  return labels;
}

// The smallest of 1, 2 and 5 x 10^k that is at least `raw` (> 0).
double nice_step_at_least(double raw) {
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double factor : {1.0, 2.0, 5.0}) {
    if (factor * magnitude >= raw * (1 - 1e-9)) return factor * magnitude;
  }
  return 10 * magnitude;
}

struct Interval {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();

  void add(double value) {
    if (!std::isfinite(value)) return;
    lo = std::min(lo, value);
    hi = std::max(hi, value);
  }
  bool empty() const { return lo > hi; }
  bool contains(double value) const { return value >= lo && value <= hi; }
};

struct Axis {
  double lo = 0, hi = 1;  // the data values at the two ends
  double step = 0.2;      // between ticks
  std::vector<double> ticks;
  std::vector<std::string> labels;

  double span() const { return hi - lo; }
  // Where `value` lies from 0 (lo) to 1 (hi).
  double fraction(double value) const { return (value - lo) / span(); }
};

constexpr double kMinRelativeSpan = 1e-9;

// Whether ticks can be placed over `range` in doubles: finite ends that do not overflow when
// rounded out, a span of normal numbers, and one wide enough against the values that the tick
// count k (stepped as k * step) stays far below 2^53.
bool drawable(const Interval& range) {
  const double magnitude = std::max(std::abs(range.lo), std::abs(range.hi));
  const double span = range.hi - range.lo;
  return std::isfinite(span) && magnitude <= 1e300 && span >= 1e-290 &&
         span >= kMinRelativeSpan * magnitude;
}

// A fixed range that ticks can be placed over, or nothing.
std::optional<Interval> valid_range(const std::optional<std::pair<double, double>>& range) {
  if (!range) return std::nullopt;
  const Interval interval{range->first, range->second};
  return drawable(interval) ? std::optional(interval) : std::nullopt;
}

// The data extent with room for the drawing: a single value gets a range around it, and with
// `pad` markers at the extremes are kept off the frame (without crossing zero, so curves that
// start at 0 still start on the axis).
Interval padded(Interval data, bool pad) {
  if (data.empty()) return {0, 1};
  const double magnitude = std::max(std::abs(data.lo), std::abs(data.hi));
  if (data.hi - data.lo <= kMinRelativeSpan * magnitude) {
    if (magnitude == 0) return {0, 1};
    return {data.lo - 0.1 * magnitude, data.hi + 0.1 * magnitude};
  }
  if (pad) {
    const double margin = 0.03 * (data.hi - data.lo);
    data.lo = data.lo >= 0 ? std::max(0.0, data.lo - margin) : data.lo - margin;
    data.hi = data.hi <= 0 ? std::min(0.0, data.hi + margin) : data.hi + margin;
  }
  return data;
}

// Ticks every `step` over `range`: rounded out to tick values where the range is automatic,
// within it where the range is fixed.
Axis axis_with_step(const Interval& range, bool fixed, double step) {
  // The tolerance absorbs rounding in lo/step for values that are multiples of the step.
  const double first =
      fixed ? std::ceil(range.lo / step - 1e-9) : std::floor(range.lo / step + 1e-9);
  const double last =
      fixed ? std::floor(range.hi / step + 1e-9) : std::ceil(range.hi / step - 1e-9);
  Axis axis;
  axis.step = step;
  axis.lo = fixed ? range.lo : first * step;
  axis.hi = fixed ? range.hi : last * step;
  for (double k = first; k <= last; ++k) axis.ticks.push_back(k * step);
  axis.labels = tick_labels(axis.ticks, step);
  return axis;
}

// The axis over `range` with the finest 1-2-5 step that leaves `min_spacing_px` between ticks
// and, along x (`check_label_widths`), room between neighbouring labels.
Axis make_axis(const Interval& range, bool fixed, double length_px, double min_spacing_px,
               bool check_label_widths) {
  // Only absurd data (a range below 1e-290, values beyond 1e300) gets here undrawable.
  if (!drawable(range)) return axis_with_step({0, 1}, false, 0.2);
  const double ticks_that_fit = std::max(2.0, length_px / min_spacing_px);
  Axis axis =
      axis_with_step(range, fixed, nice_step_at_least((range.hi - range.lo) / ticks_that_fit));
  const auto labels_fit = [&](const Axis& candidate) {
    double widest = 0;
    for (const auto& label : candidate.labels) {
      widest = std::max(widest, text_width_px(label, kTickFontPx));
    }
    return widest + 10 <= length_px * candidate.step / candidate.span();
  };
  // Each coarser step at least halves the tick count, so a few tries suffice.
  for (int attempt = 0; check_label_widths && attempt < 8 && !labels_fit(axis); ++attempt) {
    Axis coarser = axis_with_step(range, fixed, nice_step_at_least(axis.step * 1.5));
    if (coarser.ticks.size() < 2) break;  // a fixed range keeps at least two ticks
    axis = std::move(coarser);
  }
  return axis;
}

struct PlotArea {
  double left, top, right, bottom;

  double width() const { return right - left; }
  double height() const { return bottom - top; }
  bool contains(double x, double y) const {
    return x >= left && x <= right && y >= top && y <= bottom;
  }
  bool overlaps(const PlotArea& other) const {
    return left <= other.right && other.left <= right && top <= other.bottom && other.top <= bottom;
  }
  PlotArea grown(double by) const { return {left - by, top - by, right + by, bottom + by}; }
};

struct Point {
  double x, y;
};

// The part of segment a-b inside `area` (Liang-Barsky), as fractions t0 <= t1 along it, or
// nothing if it misses the area.
std::optional<std::pair<double, double>> clip_segment(Point a, Point b, const PlotArea& area) {
  double t0 = 0, t1 = 1;
  const double dx = b.x - a.x, dy = b.y - a.y;
  // Each edge as p * t <= q.
  const std::array<std::pair<double, double>, 4> edges = {{{-dx, a.x - area.left},
                                                           {dx, area.right - a.x},
                                                           {-dy, a.y - area.top},
                                                           {dy, area.bottom - a.y}}};
  for (const auto& [p, q] : edges) {
    if (p == 0) {
      if (q < 0) return std::nullopt;
      continue;
    }
    const double t = q / p;
    if (p < 0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (t0 > t1) return std::nullopt;
  }
  return std::pair{t0, t1};
}

bool has_markers(const Series& series) {
  return series.style != Series::Style::line;
}
bool has_line(const Series& series) {
  return series.style != Series::Style::markers;
}

std::size_t point_count(const Series& series) {
  return std::min(series.x.size(), series.y.size());
}

// The ± half-width of point i's error bar, or 0 for none.
double error_of(const Series& series, std::size_t i) {
  if (series.y_error.size() != point_count(series) || !std::isfinite(series.y_error[i])) return 0;
  return std::abs(series.y_error[i]);
}

std::string colour_of(std::size_t series_index) {
  return kColours[series_index % kColours.size()];
}
bool dashed(std::size_t series_index) {
  return series_index >= kColours.size();
}

// Appends `pieces` in order; one call per element keeps the markup readable without chains of
// operator+ (whose temporaries also trip GCC 12's -Wrestrict).
void append(std::string& out, std::initializer_list<std::string_view> pieces) {
  for (const std::string_view piece : pieces) out += piece;
}

// Writes the elements of one document, in drawing order.
class SvgWriter {
 public:
  explicit SvgWriter(const Figure& figure) : figure_(figure) {}

  std::string render() {
    lay_out();
    append(document_,
           {"<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n",
            "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"", px(kWidthPx),
            "\" height=\"", px(kHeightPx), "\" viewBox=\"0 0 ", px(kWidthPx), " ", px(kHeightPx),
            "\" font-family=\"Helvetica, Arial, sans-serif\">\n"});
    if (!figure_.title.empty()) {
      append(document_, {"<title>", escape_markup(figure_.title), "</title>\n"});
    }
    write_clip_path();
    document_ += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
    write_grid_and_frame();
    write_tick_labels();
    write_data();
    write_vertical_markers();
    write_legend();
    write_texts();
    document_ += "</svg>\n";
    return std::move(document_);
  }

 private:
  double x_px(double value) const { return area_.left + x_.fraction(value) * area_.width(); }
  double y_px(double value) const { return area_.bottom - y_.fraction(value) * area_.height(); }

  // The pixel position of point i of `series`, if both coordinates are drawable.
  std::optional<Point> point_px(const Series& series, std::size_t i) const {
    const Point point{x_px(series.x[i]), y_px(series.y[i])};
    if (!std::isfinite(point.x) || !std::isfinite(point.y)) return std::nullopt;
    return point;
  }

  std::vector<const Series*> legend_entries() const {
    std::vector<const Series*> entries;
    for (const auto& series : figure_.series) {
      if (!series.label.empty()) entries.push_back(&series);
    }
    if (entries.size() < 2) entries.clear();  // one series is named by the y label
    return entries;
  }

  // Axis ranges from the data, then margins from the tick labels and legend they need.
  void lay_out() {
    // Each series' place in the colour cycle; a fit takes its points' place.
    std::size_t next_colour = 0;
    for (std::size_t s = 0; s < figure_.series.size(); ++s) {
      palette_.push_back(s > 0 && figure_.series[s].colour_of_previous ? palette_[s - 1]
                                                                       : next_colour++);
    }
    const auto fixed_x = valid_range(figure_.x_range);
    const auto fixed_y = valid_range(figure_.y_range);
    Interval data_x, data_y;
    bool pad = false;
    for (const auto& series : figure_.series) {
      for (std::size_t i = 0; i < point_count(series); ++i) {
        const double x = series.x[i], y = series.y[i];
        if (!std::isfinite(x) || !std::isfinite(y)) continue;
        // With x fixed, y spans only what is shown.
        if (fixed_x && !fixed_x->contains(x)) continue;
        has_data_ = true;
        pad = pad || has_markers(series) || error_of(series, i) > 0;
        data_x.add(x);
        data_y.add(y);
        data_y.add(y - error_of(series, i));
        data_y.add(y + error_of(series, i));
      }
    }
    for (const auto& marker : figure_.markers) data_x.add(marker.x);
    if (figure_.y_from_zero && !data_y.empty()) data_y.add(0);

    area_.top = figure_.title.empty() ? kMarginTopUntitledPx : kMarginTopPx;
    area_.bottom = kHeightPx - kMarginBottomPx;
    y_ = make_axis(fixed_y ? *fixed_y : padded(data_y, pad), fixed_y.has_value(), area_.height(),
                   kMinYTickSpacingPx, false);
    double widest_y_label = 0;
    for (const auto& label : y_.labels) {
      widest_y_label = std::max(widest_y_label, text_width_px(label, kTickFontPx));
    }
    const double y_label_room = figure_.y_label.empty() ? 10 : 28;
    area_.left = y_label_room + widest_y_label + kTickLengthPx + 4;
    area_.right = kWidthPx - kMarginRightPx;
    const auto lay_out_x = [&] {
      x_ = make_axis(fixed_x ? *fixed_x : padded(data_x, pad), fixed_x.has_value(), area_.width(),
                     kMinXTickSpacingPx, true);
    };
    lay_out_x();

    legend_ = legend_entries();
    if (!legend_.empty() && !place_legend_inside()) {
      // Beside the plot, which narrows to make room.
      const double label_width = legend_label_width(kLegendOutsideMaxWidthPx - legend_chrome_px());
      area_.right -= kLegendGapPx + legend_chrome_px() + label_width;
      lay_out_x();
      const double rows_that_fit =
          std::floor((area_.height() - 2 * kLegendPaddingPx) / kLegendRowPx);
      legend_rows_ = std::min(legend_.size(), static_cast<std::size_t>(rows_that_fit));
      if (legend_rows_ < legend_.size()) --legend_rows_;  // for "and N more"
      set_legend_box(area_.right + kLegendGapPx, area_.top, label_width);
    }
    clip_ = area_.grown(kClipSlackPx);
  }

  // Padding, swatch and gap: the legend's width besides its labels.
  static double legend_chrome_px() { return 2 * kLegendPaddingPx + kLegendSwatchPx + kLegendGapPx; }

  double legend_label_width(double max_px) const {
    double widest = 0;
    for (const auto* series : legend_) {
      widest = std::max(widest, text_width_px(series->label, kLegendFontPx));
    }
    return std::min(widest, max_px);
  }

  void set_legend_box(double left, double top, double label_width) {
    const std::size_t lines = legend_rows_ < legend_.size() ? legend_rows_ + 1 : legend_rows_;
    legend_box_ = {left, top, left + legend_chrome_px() + label_width,
                   top + 2 * kLegendPaddingPx + static_cast<double>(lines) * kLegendRowPx};
    // The tolerance keeps a label that set the width from losing its last character.
    legend_characters_ = static_cast<std::size_t>(
        std::max(4.0, label_width / (kAverageCharacterEm * kLegendFontPx) + 1e-6));
  }

  // Puts the legend in the first corner of the plot that no data, error bar or marker crosses;
  // false where there is none or the legend is too big for the plot.
  bool place_legend_inside() {
    const double label_width =
        legend_label_width(kLegendInsideMaxShare * area_.width() - legend_chrome_px());
    legend_rows_ = legend_.size();
    set_legend_box(0, 0, label_width);
    const double width = legend_box_.width(), height = legend_box_.height();
    if (height > kLegendInsideMaxShare * area_.height()) return false;
    constexpr double kInsetPx = 6;
    const double left = area_.left + kInsetPx, right = area_.right - kInsetPx - width;
    const double top = area_.top + kInsetPx, bottom = area_.bottom - kInsetPx - height;
    for (const auto& [x, y] :
         {Point{right, top}, Point{left, top}, Point{right, bottom}, Point{left, bottom}}) {
      set_legend_box(x, y, label_width);
      if (!drawing_crosses(legend_box_)) {
        legend_inside_ = true;
        return true;
      }
    }
    return false;
  }

  struct PointLabel {
    double x, baseline;
    bool right_of_point;
    PlotArea box;
  };
  // Where point `index`'s label goes: above and to the right of its marker, or to the left where
  // it would leave the plot; nothing for a point without a label or not drawn.
  std::optional<PointLabel> point_label_of(const Series& series, std::size_t index) const {
    if (series.point_labels.size() != point_count(series) || series.point_labels[index].empty()) {
      return std::nullopt;
    }
    const auto point = point_px(series, index);
    if (!point || !area_.grown(kMarkerRadiusPx).contains(point->x, point->y)) return std::nullopt;
    const double width = text_width_px(series.point_labels[index], kTickFontPx);
    const double gap = kMarkerRadiusPx + 2;
    PointLabel label{point->x + gap, point->y - gap, point->x + gap + width <= area_.right, {}};
    if (!label.right_of_point) label.x = point->x - gap;
    const double left = label.right_of_point ? label.x : label.x - width;
    label.box = {left, label.baseline - kTickFontPx, left + width, label.baseline + 2};
    return label;
  }

  // Whether anything drawn in the plot would show in `box`.
  bool drawing_crosses(const PlotArea& box) const {
    for (const auto& series : figure_.series) {
      for (std::size_t i = 0; i < point_count(series); ++i) {
        const auto label = point_label_of(series, i);
        if (label && box.overlaps(label->box)) return true;
      }
      const PlotArea marker_box = box.grown(kMarkerRadiusPx + 1);
      const PlotArea bar_box = box.grown(kCapHalfWidthPx + 1);
      std::optional<Point> previous;
      for (std::size_t i = 0; i < point_count(series); ++i) {
        const auto point = point_px(series, i);
        if (point && marker_box.contains(point->x, point->y)) return true;
        if (point && previous && has_line(series) &&
            clip_segment(*previous, *point, box.grown(1))) {
          return true;
        }
        if (const double error = error_of(series, i); point && error > 0) {
          const Point low{point->x, y_px(series.y[i] - error)},
              high{point->x, y_px(series.y[i] + error)};
          if (clip_segment(low, high, bar_box)) return true;
        }
        previous = point;
      }
    }
    for (std::size_t i = 0; i < figure_.markers.size(); ++i) {
      const auto label = marker_label_of(i);
      if (!label) continue;
      const bool line_crosses = label->line_x >= box.left - 1 && label->line_x <= box.right + 1;
      if (line_crosses || box.overlaps(label->box)) return true;
    }
    return false;
  }

  struct MarkerLabel {
    double line_x;
    double text_x;
    bool right_of_line;
    double text_top;
    PlotArea box;  // around the text, empty where there is none
  };

  // Where vertical marker `index` and its label go, or nothing if it lies outside the x range.
  // Each marker's label has its own line below the top, so markers close together (the critical
  // angles of several Bond numbers) do not print over each other.
  std::optional<MarkerLabel> marker_label_of(std::size_t index) const {
    const VerticalMarker& marker = figure_.markers[index];
    if (!std::isfinite(marker.x) || marker.x < x_.lo || marker.x > x_.hi) return std::nullopt;
    MarkerLabel label;
    label.line_x = x_px(marker.x);
    // The label goes on the side of the line with more room.
    label.right_of_line = label.line_x < area_.left + 0.7 * area_.width();
    label.text_x = label.right_of_line ? label.line_x + 4 : label.line_x - 4;
    label.text_top = area_.top + 3 + kMarkerLabelLinePx * static_cast<double>(index);
    const double width = text_width_px(marker.label, kTickFontPx);
    const double left = label.right_of_line ? label.text_x : label.text_x - width;
    label.box = marker.label.empty()
                    ? PlotArea{0, 0, -1, -1}
                    : PlotArea{left, label.text_top, left + width, label.text_top + 15};
    return label;
  }

  void write_clip_path() {
    append(document_, {"<defs><clipPath id=\"plot-area\"><rect x=\"", px(area_.left), "\" y=\"",
                       px(area_.top), "\" width=\"", px(area_.width()), "\" height=\"",
                       px(area_.height()), "\"/></clipPath></defs>\n"});
  }

  void write_grid_and_frame() {
    std::string grid, ticks;
    for (const double tick : x_.ticks) {
      const std::string x = px(x_px(tick));
      append(grid, {"M", x, " ", px(area_.top), "V", px(area_.bottom)});
      append(ticks, {"M", x, " ", px(area_.bottom), "v", px(kTickLengthPx)});
    }
    for (const double tick : y_.ticks) {
      const std::string y = px(y_px(tick));
      append(grid, {"M", px(area_.left), " ", y, "H", px(area_.right)});
      append(ticks, {"M", px(area_.left), " ", y, "h", px(-kTickLengthPx)});
    }
    append(document_, {"<path class=\"grid\" fill=\"none\" stroke=\"#e6e6e6\" d=\"", grid, "\"/>\n",
                       "<g class=\"frame\" fill=\"none\" stroke=\"#333333\"><rect x=\"",
                       px(area_.left), "\" y=\"", px(area_.top), "\" width=\"", px(area_.width()),
                       "\" height=\"", px(area_.height()), "\"/><path d=\"", ticks, "\"/></g>\n"});
  }

  void write_tick_labels() {
    append(document_, {"<g class=\"x-tick-labels\" font-size=\"", px(kTickFontPx),
                       "\" text-anchor=\"middle\" fill=\"#333333\">"});
    const std::string x_labels_y = px(area_.bottom + kTickLengthPx + kTickFontPx + 2);
    for (std::size_t i = 0; i < x_.ticks.size(); ++i) {
      append(document_, {"<text x=\"", px(x_px(x_.ticks[i])), "\" y=\"", x_labels_y, "\">",
                         escape_markup(x_.labels[i]), "</text>"});
    }
    append(document_, {"</g>\n<g class=\"y-tick-labels\" font-size=\"", px(kTickFontPx),
                       "\" text-anchor=\"end\" fill=\"#333333\">"});
    const std::string y_labels_x = px(area_.left - kTickLengthPx - 3);
    for (std::size_t i = 0; i < y_.ticks.size(); ++i) {
      // About a third of the font size down centres the digits on the tick.
      append(document_,
             {"<text x=\"", y_labels_x, "\" y=\"", px(y_px(y_.ticks[i]) + 0.35 * kTickFontPx),
              "\">", escape_markup(y_.labels[i]), "</text>"});
    }
    document_ += "</g>\n";
  }

  void write_data() {
    if (!has_data_) {
      append(document_,
             {"<text class=\"no-data\" x=\"", px(0.5 * (area_.left + area_.right)), "\" y=\"",
              px(0.5 * (area_.top + area_.bottom)), "\" font-size=\"", px(kLabelFontPx),
              "\" text-anchor=\"middle\" fill=\"#888888\">", "no data</text>\n"});
      return;
    }
    document_ += "<g clip-path=\"url(#plot-area)\">\n";
    for (std::size_t s = 0; s < figure_.series.size(); ++s) {
      const Series& series = figure_.series[s];
      append(document_, {"<g class=\"series\" fill=\"", colour_of(palette_[s]), "\" stroke=\"",
                         colour_of(palette_[s]), "\">\n"});
      write_error_bars(series);
      std::vector<Point> lone_points;
      if (has_line(series)) write_lines(series, s, lone_points);
      write_markers(series, lone_points);
      document_ += "</g>\n";
    }
    document_ += "</g>\n";
  }

  void write_error_bars(const Series& series) {
    for (std::size_t i = 0; i < point_count(series); ++i) {
      const double error = error_of(series, i);
      const auto centre = point_px(series, i);
      if (error == 0 || !centre || centre->x < clip_.left || centre->x > clip_.right) continue;
      // Clamped ends lie outside the clip path, which then hides their caps.
      const double low = std::min(y_px(series.y[i] - error), clip_.bottom);
      const double high = std::max(y_px(series.y[i] + error), clip_.top);
      if (!std::isfinite(low) || !std::isfinite(high) || low < clip_.top || high > clip_.bottom) {
        continue;
      }
      const std::string cap_start = px(centre->x - kCapHalfWidthPx);
      const std::string cap_width = px(2 * kCapHalfWidthPx);
      append(document_, {"<path class=\"error-bar\" d=\"M", px(centre->x), " ", px(low), "V",
                         px(high), "M", cap_start, " ", px(low), "h", cap_width, "M", cap_start,
                         " ", px(high), "h", cap_width, "\"/>\n"});
    }
  }

  // Polylines through the drawable points, broken where a point is missing and clipped to the
  // plot; points without a drawable neighbour are collected in `lone_points`, since a line
  // through one point shows nothing.
  void write_lines(const Series& series, std::size_t series_index,
                   std::vector<Point>& lone_points) {
    const std::string_view dash = dashed(palette_[series_index]) ? " stroke-dasharray=\"6 3\"" : "";
    std::string points, last_point;
    const auto add_point = [&](Point point) {
      std::string text = px(point.x);
      text += ',';
      text += px(point.y);
      if (text == last_point) return;  // the same pixel after rounding
      if (!points.empty()) points += ' ';
      points += text;
      last_point = std::move(text);
    };
    const auto end_line = [&] {
      if (points.find(' ') != std::string::npos) {
        append(document_, {"<polyline fill=\"none\" stroke-width=\"1.5\" stroke-linejoin=\"round\"",
                           dash, " points=\"", points, "\"/>\n"});
      }
      points.clear();
      last_point.clear();
    };
    const std::size_t count = point_count(series);
    for (std::size_t i = 0; i < count; ++i) {
      const auto current = point_px(series, i);
      const auto previous = i > 0 ? point_px(series, i - 1) : std::nullopt;
      const auto next = i + 1 < count ? point_px(series, i + 1) : std::nullopt;
      if (!current) {
        end_line();
        continue;
      }
      if (!previous && !next) lone_points.push_back(*current);
      if (!previous) continue;
      const auto part = clip_segment(*previous, *current, clip_);
      if (!part) {
        end_line();
        continue;
      }
      const auto at = [&](double t) {
        return Point{previous->x + t * (current->x - previous->x),
                     previous->y + t * (current->y - previous->y)};
      };
      if (part->first > 0) end_line();  // enters from outside: a new piece
      if (points.empty()) add_point(at(part->first));
      add_point(at(part->second));
      if (part->second < 1) end_line();  // leaves the plot
    }
    end_line();
  }

  void write_markers(const Series& series, const std::vector<Point>& lone_points) {
    std::string circles;
    const auto add_circle = [&](Point centre) {
      if (centre.x < area_.left - kMarkerRadiusPx || centre.x > area_.right + kMarkerRadiusPx ||
          centre.y < area_.top - kMarkerRadiusPx || centre.y > area_.bottom + kMarkerRadiusPx) {
        return;
      }
      append(circles, {"<circle cx=\"", px(centre.x), "\" cy=\"", px(centre.y), "\" r=\"",
                       px(kMarkerRadiusPx), "\"/>\n"});
    };
    if (has_markers(series)) {
      for (std::size_t i = 0; i < point_count(series); ++i) {
        if (const auto centre = point_px(series, i)) add_circle(*centre);
      }
    } else {
      for (const Point& centre : lone_points) add_circle(centre);
    }
    if (!circles.empty()) append(document_, {"<g stroke=\"none\">\n", circles, "</g>\n"});
    for (std::size_t i = 0; i < point_count(series); ++i) {
      const auto label = point_label_of(series, i);
      if (!label) continue;
      append(document_, {"<text class=\"point-label\" stroke=\"none\" x=\"", px(label->x),
                         "\" y=\"", px(label->baseline), "\" font-size=\"", px(kTickFontPx),
                         "\" text-anchor=\"", label->right_of_point ? "start" : "end", "\">",
                         escape_markup(series.point_labels[i]), "</text>\n"});
    }
  }

  void write_vertical_markers() {
    for (std::size_t i = 0; i < figure_.markers.size(); ++i) {
      const VerticalMarker& marker = figure_.markers[i];
      const auto label = marker_label_of(i);
      if (!label) continue;
      append(document_, {"<g class=\"vertical-marker\"><path fill=\"none\" stroke=\"#555555\" ",
                         "stroke-dasharray=\"5 4\" d=\"M", px(label->line_x), " ", px(area_.top),
                         "V", px(area_.bottom), "\"/>"});
      if (!marker.label.empty()) {
        append(document_, {"<text x=\"", px(label->text_x), "\" y=\"", px(label->text_top + 11),
                           "\" font-size=\"", px(kTickFontPx), "\" text-anchor=\"",
                           label->right_of_line ? "start" : "end", "\" fill=\"#333333\">",
                           escape_markup(marker.label), "</text>"});
      }
      document_ += "</g>\n";
    }
  }

  void write_legend() {
    if (legend_.empty()) return;
    const double swatch_left = legend_box_.left + kLegendPaddingPx;
    const double label_left = swatch_left + kLegendSwatchPx + kLegendGapPx;
    const auto row_y = [&](std::size_t row) {
      return legend_box_.top + kLegendPaddingPx + (static_cast<double>(row) + 0.5) * kLegendRowPx;
    };
    append(document_,
           {"<g class=\"legend\" font-size=\"", px(kLegendFontPx), "\" fill=\"#333333\">\n"});
    if (legend_inside_) {
      // Over the grid lines; the data keeps out of this corner.
      append(document_, {"<rect x=\"", px(legend_box_.left), "\" y=\"", px(legend_box_.top),
                         "\" width=\"", px(legend_box_.width()), "\" height=\"",
                         px(legend_box_.height()), "\" fill=\"#ffffff\" stroke=\"#cccccc\"/>\n"});
    }
    for (std::size_t row = 0; row < legend_rows_; ++row) {
      const Series& series = *legend_[row];
      const std::size_t index = palette_[static_cast<std::size_t>(&series - figure_.series.data())];
      const std::string y = px(row_y(row));
      if (has_line(series)) {
        append(document_,
               {"<path fill=\"none\" stroke=\"", colour_of(index), "\" stroke-width=\"1.5\"",
                dashed(index) ? " stroke-dasharray=\"6 3\"" : "", " d=\"M", px(swatch_left), " ", y,
                "h", px(kLegendSwatchPx), "\"/>"});
      }
      if (has_markers(series)) {
        append(document_, {"<circle cx=\"", px(swatch_left + 0.5 * kLegendSwatchPx), "\" cy=\"", y,
                           "\" r=\"", px(kMarkerRadiusPx), "\" fill=\"", colour_of(index), "\"/>"});
      }
      append(document_,
             {"<text x=\"", px(label_left), "\" y=\"", px(row_y(row) + 0.35 * kLegendFontPx), "\">",
              escape_markup(truncated(series.label, legend_characters_)), "</text>\n"});
    }
    if (legend_rows_ < legend_.size()) {
      append(document_, {"<text x=\"", px(label_left), "\" y=\"",
                         px(row_y(legend_rows_) + 0.35 * kLegendFontPx), "\">and ",
                         std::to_string(legend_.size() - legend_rows_), " more</text>\n"});
    }
    document_ += "</g>\n";
  }

  // A title wider than the document is written smaller, down to the tick labels' size.
  double title_font_px() const {
    const double width = kBoldWidthFactor * text_width_px(figure_.title, kTitleFontPx);
    const double room = kWidthPx - 2 * kTitleEdgePx;
    return width <= room ? kTitleFontPx : std::max(kTickFontPx, kTitleFontPx * room / width);
  }
  // The title is centred over the plot, but moved as little as needed to stay inside the
  // document: a legend beside the plot narrows it, and a long title centred over it would run off
  // the left edge.
  double title_centre_x() const {
    const double half_width =
        0.5 * kBoldWidthFactor * text_width_px(figure_.title, title_font_px());
    const double lowest = kTitleEdgePx + half_width, highest = kWidthPx - kTitleEdgePx - half_width;
    if (lowest > highest) return 0.5 * kWidthPx;
    return std::clamp(0.5 * (area_.left + area_.right), lowest, highest);
  }

  void write_texts() {
    const std::string centre_x = px(0.5 * (area_.left + area_.right));
    if (!figure_.title.empty()) {
      append(document_,
             {"<text class=\"title\" x=\"", px(title_centre_x()), "\" y=\"24\" font-size=\"",
              px(title_font_px()), "\" font-weight=\"bold\" text-anchor=\"middle\" ",
              "fill=\"#222222\">", escape_markup(figure_.title), "</text>\n"});
    }
    if (!figure_.x_label.empty()) {
      append(document_, {"<text class=\"x-label\" x=\"", centre_x, "\" y=\"", px(kHeightPx - 14),
                         "\" font-size=\"", px(kLabelFontPx), "\" text-anchor=\"middle\" ",
                         "fill=\"#222222\">", escape_markup(figure_.x_label), "</text>\n"});
    }
    if (!figure_.y_label.empty()) {
      append(document_, {"<text class=\"y-label\" transform=\"translate(18 ",
                         px(0.5 * (area_.top + area_.bottom)), ") rotate(-90)\" font-size=\"",
                         px(kLabelFontPx), "\" text-anchor=\"middle\" fill=\"#222222\">",
                         escape_markup(figure_.y_label), "</text>\n"});
    }
  }

  const Figure& figure_;
  PlotArea area_{};
  PlotArea clip_{};  // the plot area and some slack: geometry beyond it is cut
  Axis x_, y_;
  bool has_data_ = false;
  std::vector<std::size_t> palette_;  // per series, its index in the colour cycle
  std::vector<const Series*> legend_;
  PlotArea legend_box_{};
  bool legend_inside_ = false;         // framed in a corner of the plot, else beside it
  std::size_t legend_rows_ = 0;        // entries shown; the rest are counted in a last row
  std::size_t legend_characters_ = 0;  // per label, the rest cut
  std::string document_;
};

// `text` as one word for /bin/sh: single quotes keep everything literal but a single quote.
std::string shell_quoted(const std::string& text) {
  std::string quoted = "'";
  for (const char c : text) {
    if (c == '\'') {
      quoted += "'\\''";
    } else {
      quoted += c;
    }
  }
  quoted += '\'';
  return quoted;
}

// The first executable file `name` in a directory of PATH. Empty entries (the working
// directory) are passed over: a converter is not taken from wherever the user stands.
std::optional<std::filesystem::path> find_on_path(std::string_view name) {
  const char* path_variable = std::getenv("PATH");
  if (path_variable == nullptr) return std::nullopt;
  constexpr auto kExecutable = std::filesystem::perms::owner_exec |
                               std::filesystem::perms::group_exec |
                               std::filesystem::perms::others_exec;
  std::string_view directories = path_variable;
  while (true) {
    const std::size_t colon = directories.find(':');
    const std::string_view directory = directories.substr(0, colon);
    if (!directory.empty()) {
      const std::filesystem::path candidate = std::filesystem::path(directory) / name;
      std::error_code error;
      const auto status = std::filesystem::status(candidate, error);
      if (!error && std::filesystem::is_regular_file(status) &&
          (status.permissions() & kExecutable) != std::filesystem::perms::none) {
        return candidate;
      }
    }
    if (colon == std::string_view::npos) return std::nullopt;
    directories.remove_prefix(colon + 1);
  }
}

void set_if_given(std::string* out, std::string text) {
  if (out != nullptr) *out = std::move(text);
}

}  // namespace

std::string render_svg(const Figure& figure) {
  return SvgWriter(figure).render();
}

namespace {

bool write_document(const std::string& document, const std::filesystem::path& path,
                    std::string* error) {
  std::error_code directory_error;
  if (path.has_parent_path())
    std::filesystem::create_directories(path.parent_path(), directory_error);
  if (directory_error) {
    std::string message;
    append(message, {path.parent_path().string(), ": ", directory_error.message()});
    set_if_given(error, std::move(message));
    return false;
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << document;
  out.close();
  if (!out) {
    std::string message;
    append(message, {path.string(), ": cannot be written"});
    set_if_given(error, std::move(message));
    return false;
  }
  return true;
}

std::string csv_quoted(const std::string& text) {
  std::string quoted = "\"";
  for (const char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + '"';
}

}  // namespace

bool write_svg(const Figure& figure, const std::filesystem::path& path, std::string* error) {
  return write_document(render_svg(figure), path, error);
}

std::string render_csv(const Figure& figure) {
  std::string csv = "series," + csv_quoted(figure.x_label) + "," + csv_quoted(figure.y_label) +
                    "," + csv_quoted("error bar of " + figure.y_label) + "\n";
  for (const Series& series : figure.series) {
    const std::size_t points = std::min(series.x.size(), series.y.size());
    const bool errors = series.y_error.size() == points;
    for (std::size_t i = 0; i < points; ++i) {
      if (!std::isfinite(series.x[i]) || !std::isfinite(series.y[i])) continue;
      csv += csv_quoted(series.label) + "," + text::shortest(series.x[i]) + "," +
             text::shortest(series.y[i]) + "," +
             (errors && std::isfinite(series.y_error[i]) ? text::shortest(series.y_error[i]) : "") +
             "\n";
    }
  }
  for (const VerticalMarker& marker : figure.markers) {
    csv += csv_quoted(marker.label) + "," + text::shortest(marker.x) + ",,\n";
  }
  return csv;
}

bool write_csv(const Figure& figure, const std::filesystem::path& path, std::string* error) {
  return write_document(render_csv(figure), path, error);
}

bool write_png_if_possible(const std::filesystem::path& svg, std::string* note) {
  std::error_code error;
  // Absolute, so that no file name reads as an option or as ImageMagick's "format:" prefix.
  const std::filesystem::path svg_path = std::filesystem::absolute(svg, error);
  if (error || !std::filesystem::is_regular_file(svg_path, error)) {
    std::string message;
    append(message, {svg.string(), ": no SVG file to convert"});
    set_if_given(note, std::move(message));
    return false;
  }
  std::filesystem::path png_path = svg_path;
  png_path.replace_extension(".png");
  const std::string svg_word = shell_quoted(svg_path.string());
  const std::string png_word = shell_quoted(png_path.string());

  struct Converter {
    std::string_view name;
    std::string arguments;  // after the program, before the output redirection
  };
  // Twice the SVG's size: sharp in a printed report.
  std::string rsvg_arguments, convert_arguments;
  append(rsvg_arguments, {"-z 2 -o ", png_word, " ", svg_word});
  append(convert_arguments, {"-density 192 ", svg_word, " ", png_word});
  const std::array<Converter, 2> converters = {
      {{"rsvg-convert", rsvg_arguments}, {"convert", convert_arguments}}};
  std::string failures;
  for (const auto& converter : converters) {
    const auto program = find_on_path(converter.name);
    if (!program) continue;
    // A stale PNG must not pass for this conversion's result.
    std::filesystem::remove(png_path, error);
    std::string command;
    append(command,
           {shell_quoted(program->string()), " ", converter.arguments, " >/dev/null 2>&1"});
    if (std::system(command.c_str()) == 0 && std::filesystem::is_regular_file(png_path, error) &&
        std::filesystem::file_size(png_path, error) > 0) {
      std::string message;
      append(message, {"wrote ", png_path.string(), " with ", converter.name});
      set_if_given(note, std::move(message));
      return true;
    }
    append(failures, {failures.empty() ? "" : ", ", converter.name});
  }
  std::string message = "no PNG: ";
  if (failures.empty()) {
    message += "neither rsvg-convert nor ImageMagick's convert is on PATH";
  } else {
    append(message, {failures, " could not convert ", svg_path.string()});
  }
  set_if_given(note, std::move(message));
  return false;
}

}  // namespace hopper::plot
