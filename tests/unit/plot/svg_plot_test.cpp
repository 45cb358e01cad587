// SVG figures for `hopper plot`: well-formed documents, one element per point, escaped text,
// nice ticks that cover the data, degenerate input, size of long curves, and the files.
#include "plot/svg_plot.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace {

using hopper::plot::Figure;
using hopper::plot::Series;
using hopper::plot::VerticalMarker;
using ::testing::AllOf;
using ::testing::Contains;
using ::testing::Each;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::Not;
using ::testing::SizeIs;
using ::testing::StartsWith;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

bool is_name_character(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':' ||
         c == '.';
}

// Whether `text` uses '&' only to start an entity reference.
bool entities_ok(std::string_view text) {
  for (std::size_t amp = text.find('&'); amp != std::string_view::npos;
       amp = text.find('&', amp + 1)) {
    const std::size_t semicolon = text.find(';', amp);
    if (semicolon == std::string_view::npos) return false;
    const std::string_view entity = text.substr(amp + 1, semicolon - amp - 1);
    const bool named =
        entity == "amp" || entity == "lt" || entity == "gt" || entity == "quot" || entity == "apos";
    const bool numeric = entity.size() > 1 && entity[0] == '#' &&
                         std::all_of(entity.begin() + 1, entity.end(), [](char c) {
                           return std::isxdigit(static_cast<unsigned char>(c)) || c == 'x';
                         });
    if (!named && !numeric) return false;
  }
  return true;
}

// What is wrong with the inside of a start tag (`name attribute="value" ...`), or "";
// sets `name`. Written by hand: std::regex recurses per character and overflows the stack on
// the long `points` of a polyline.
std::string start_tag_problem(std::string_view tag, std::string& name) {
  const auto skip_spaces = [&](std::size_t i) {
    while (i < tag.size() && std::isspace(static_cast<unsigned char>(tag[i]))) ++i;
    return i;
  };
  std::size_t i = 0;
  while (i < tag.size() && is_name_character(tag[i])) ++i;
  if (i == 0 || !std::isalpha(static_cast<unsigned char>(tag[0]))) return "no element name";
  name = tag.substr(0, i);
  while (true) {
    const std::size_t attribute = skip_spaces(i);
    if (attribute == tag.size()) return "";
    if (attribute == i) return "no space before an attribute";
    i = attribute;
    while (i < tag.size() && is_name_character(tag[i])) ++i;
    if (i == attribute) return "a malformed attribute name";
    i = skip_spaces(i);
    if (i == tag.size() || tag[i] != '=') return "an attribute without a value";
    i = skip_spaces(i + 1);
    if (i == tag.size() || (tag[i] != '"' && tag[i] != '\'')) return "an unquoted value";
    const std::size_t close = tag.find(tag[i], i + 1);
    if (close == std::string_view::npos) return "an unterminated value";
    const std::string_view value = tag.substr(i + 1, close - i - 1);
    if (value.find('<') != std::string_view::npos || !entities_ok(value)) {
      return "'<' or a bare '&' in a value";
    }
    i = close + 1;
  }
}

// What makes `document` not well-formed XML, or "" if nothing does: tags nest and close in
// order under one root, attribute values are quoted, and '<' and '&' appear in text and values
// only as markup or entity references. Enough to catch a broken writer without an XML library.
std::string xml_problem(const std::string& document) {
  std::vector<std::string> open_tags;
  int roots = 0;
  std::size_t i = 0;
  if (document.starts_with("<?xml")) i = document.find("?>") + 2;
  while (i < document.size()) {
    const std::size_t tag_start = std::min(document.find('<', i), document.size());
    const std::string_view text = std::string_view(document).substr(i, tag_start - i);
    if (!entities_ok(text)) return "a bare '&' in text before " + std::to_string(tag_start);
    if (open_tags.empty() && !std::all_of(text.begin(), text.end(), [](char c) {
          return std::isspace(static_cast<unsigned char>(c));
        })) {
      return "text outside the root before " + std::to_string(tag_start);
    }
    if (tag_start == document.size()) break;
    const std::size_t tag_end = document.find('>', tag_start);
    if (tag_end == std::string::npos) return "an unterminated tag at " + std::to_string(tag_start);
    std::string_view tag =
        std::string_view(document).substr(tag_start + 1, tag_end - tag_start - 1);
    i = tag_end + 1;
    if (tag.starts_with('/')) {
      if (open_tags.empty() || open_tags.back() != tag.substr(1)) {
        return "an unmatched </" + std::string(tag.substr(1)) + ">";
      }
      open_tags.pop_back();
      continue;
    }
    const bool self_closing = tag.ends_with('/');
    if (self_closing) tag.remove_suffix(1);
    std::string name;
    if (const std::string problem = start_tag_problem(tag, name); !problem.empty()) {
      return problem + " in <" + std::string(tag.substr(0, 60)) + ">";
    }
    if (open_tags.empty() && ++roots > 1) return "a second root <" + name + ">";
    if (!self_closing) open_tags.push_back(name);
  }
  if (!open_tags.empty()) return "<" + open_tags.back() + "> never closed";
  if (roots != 1) return "no root element";
  return "";
}

std::size_t count_of(const std::string& text, const std::string& needle) {
  std::size_t count = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos;
       at = text.find(needle, at + needle.size())) {
    ++count;
  }
  return count;
}

// The contents of the <text> elements in the group of class `group_class`.
std::vector<std::string> texts_in_group(const std::string& document,
                                        const std::string& group_class) {
  const std::size_t start = document.find("<g class=\"" + group_class + "\"");
  if (start == std::string::npos) return {};
  const std::string group = document.substr(start, document.find("</g>", start) - start);
  static const std::regex text_element("<text[^>]*>([^<]*)</text>");
  std::vector<std::string> texts;
  for (std::sregex_iterator it(group.begin(), group.end(), text_element), end; it != end; ++it) {
    texts.push_back((*it)[1]);
  }
  return texts;
}

// The tick values of one axis ("x" or "y"), read back from their labels.
std::vector<double> ticks_of(const std::string& document, const std::string& axis) {
  std::vector<double> ticks;
  for (const auto& label : texts_in_group(document, axis + "-tick-labels")) {
    char* end = nullptr;
    ticks.push_back(std::strtod(label.c_str(), &end));
    EXPECT_EQ(*end, '\0') << "tick label \"" << label << "\" is not a plain number";
  }
  return ticks;
}

// Ticks evenly spaced by 1, 2 or 5 x 10^k, each a multiple of that step, and reaching from
// `lo` to `hi` at least.
void expect_nice_ticks_spanning(const std::vector<double>& ticks, double lo, double hi) {
  ASSERT_GE(ticks.size(), 2u);
  const double step = ticks[1] - ticks[0];
  ASSERT_GT(step, 0);
  const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
  EXPECT_TRUE(std::abs(mantissa - 1) < 1e-6 || std::abs(mantissa - 2) < 1e-6 ||
              std::abs(mantissa - 5) < 1e-6)
      << "step " << step;
  for (std::size_t i = 0; i < ticks.size(); ++i) {
    EXPECT_NEAR(ticks[i] / step, std::round(ticks[i] / step), 1e-6) << "tick " << ticks[i];
    if (i > 0) {
      EXPECT_NEAR(ticks[i] - ticks[i - 1], step, 1e-6 * step);
    }
  }
  EXPECT_LE(ticks.front(), lo);
  EXPECT_GE(ticks.back(), hi);
  EXPECT_LE(ticks.size(), 12u);
}

Series series_of(std::vector<double> x, std::vector<double> y, Series::Style style,
                 std::string label = "") {
  Series series;
  series.label = std::move(label);
  series.x = std::move(x);
  series.y = std::move(y);
  series.style = style;
  return series;
}

// Rate against outlet width, as `hopper plot` draws it: measured points with error bars and a
// fitted curve, two labelled series.
Figure rate_figure() {
  Figure figure;
  figure.title = "Discharge rate vs outlet width";
  figure.x_label = "outlet width W_o (m)";
  figure.y_label = "discharge rate W (kg/s)";
  Series measured = series_of({0.008, 0.010, 0.012, 0.014}, {0.011, 0.019, 0.030, 0.043},
                              Series::Style::markers, "DEM");
  measured.y_error = {0.001, 0.0015, 0.002, 0.002};
  figure.series.push_back(measured);
  std::vector<double> x, y;
  for (double w = 0.008; w <= 0.01401; w += 0.0005) {
    x.push_back(w);
    y.push_back(3.1 * std::pow(w - 0.002, 2.5) * 1e3);
  }
  figure.series.push_back(series_of(x, y, Series::Style::line, "Beverloo fit"));
  figure.y_from_zero = true;
  return figure;
}

// The plotted data as CSV: one row per finite point, error bars where given, markers by label.
TEST(SvgPlotCsv, OneRowPerFinitePointWithTheAxesAsHeader) {
  Figure figure;
  figure.x_label = "half-angle theta (degrees)";
  figure.y_label = "discharge rate W (kg/s)";
  Series data;
  data.label = "Bo = 7, \"wet\"";
  data.x = {40, 50, 60};
  data.y = {0.0916, std::nan(""), 0.0731};
  data.y_error = {0.001, 0.002, 0.003};
  figure.series.push_back(data);
  Series line;
  line.label = "broken line";
  line.x = {40, 64};
  line.y = {0.091, 0.068};
  figure.series.push_back(line);
  figure.markers.push_back({56.6, "theta_c 56.6"});
  EXPECT_EQ(hopper::plot::render_csv(figure),
            "series,\"half-angle theta (degrees)\",\"discharge rate W (kg/s)\",\"error bar of "
            "discharge rate W (kg/s)\"\n"
            "\"Bo = 7, \"\"wet\"\"\",40,0.0916,0.001\n"
            "\"Bo = 7, \"\"wet\"\"\",60,0.0731,0.003\n"
            "\"broken line\",40,0.091,\n"
            "\"broken line\",64,0.068,\n"
            "\"theta_c 56.6\",56.6,,\n");
}

TEST(SvgPlotDocument, IsAWellFormedStandaloneSvg) {
  Figure figure = rate_figure();
  figure.markers.push_back({0.011, "W_o = 6 d"});
  const std::string svg = hopper::plot::render_svg(figure);
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_THAT(svg, StartsWith("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg "));
  EXPECT_THAT(svg,
              AllOf(HasSubstr("xmlns=\"http://www.w3.org/2000/svg\""), HasSubstr("version=\"1.1\""),
                    HasSubstr("width=\"640\""), HasSubstr("height=\"420\"")));
}

TEST(SvgPlotDocument, TheTagCheckerCatchesBrokenDocuments) {
  EXPECT_EQ(xml_problem("<svg><g></g><rect/></svg>"), "");
  EXPECT_NE(xml_problem("<svg><g></svg>"), "");
  EXPECT_NE(xml_problem("<svg><g></g>"), "");
  EXPECT_NE(xml_problem("<svg>a & b</svg>"), "");
  EXPECT_NE(xml_problem("<svg><text x=1>a</text></svg>"), "");
  EXPECT_NE(xml_problem("<svg><text x=\"<\">a</text></svg>"), "");
  EXPECT_NE(xml_problem("<svg></svg><svg></svg>"), "");
}

TEST(SvgPlotMarkers, OneCirclePerPoint) {
  Figure figure;
  figure.series.push_back(
      series_of({1, 2, 3, 4, 5, 6, 7}, {3, 1, 4, 1, 5, 9, 2}, Series::Style::markers));
  const std::string svg = hopper::plot::render_svg(figure);
  EXPECT_EQ(count_of(svg, "<circle"), 7u);
  EXPECT_EQ(count_of(svg, "<polyline"), 0u);
}

TEST(SvgPlotMarkers, LineAndMarkersDrawsBoth) {
  Figure figure;
  figure.series.push_back(series_of({1, 2, 3}, {1, 4, 9}, Series::Style::line_and_markers));
  const std::string svg = hopper::plot::render_svg(figure);
  EXPECT_EQ(count_of(svg, "<circle"), 3u);
  EXPECT_EQ(count_of(svg, "<polyline"), 1u);
}

// Each labelled point gets its text beside its marker, escaped; unlabelled points get none, and
// labels that do not match the points one for one are ignored (as mismatched error bars are).
TEST(SvgPlotMarkers, PointLabelsAreWrittenBesideTheirMarkers) {
  Figure figure;
  Series labelled = series_of({1, 2, 3}, {3, 1, 4}, Series::Style::markers, "settings");
  labelled.point_labels = {"0", "", "<2>"};
  Series mismatched = series_of({1, 2, 3}, {2, 2, 2}, Series::Style::markers, "other");
  mismatched.point_labels = {"a", "b"};
  figure.series = {labelled, mismatched};
  const std::string svg = hopper::plot::render_svg(figure);
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_EQ(count_of(svg, "class=\"point-label\""), 2u);
  EXPECT_THAT(svg, HasSubstr(">0</text>"));
  EXPECT_THAT(svg, HasSubstr(">&lt;2&gt;</text>"));
  EXPECT_THAT(svg, Not(HasSubstr(">a</text>")));
}

TEST(SvgPlotErrorBars, OneBarWithCapsPerPoint) {
  Figure figure;
  Series series = series_of({1, 2, 3, 4, 5}, {10, 12, 11, 14, 13}, Series::Style::markers);
  series.y_error = {0.5, 1, 0.7, 2, 0.4};
  figure.series.push_back(series);
  const std::string svg = hopper::plot::render_svg(figure);
  EXPECT_EQ(count_of(svg, "class=\"error-bar\""), 5u);
  // A vertical bar and two horizontal caps each.
  static const std::regex bar(
      R"(class="error-bar" d="M[-\d.]+ [-\d.]+V[-\d.]+(M[-\d.]+ [-\d.]+h6){2}")");
  EXPECT_EQ(
      std::distance(std::sregex_iterator(svg.begin(), svg.end(), bar), std::sregex_iterator()), 5);
  // The bars are inside the y range: the top tick reaches above 14 + 2.
  EXPECT_GE(ticks_of(svg, "y").back(), 16);
}

TEST(SvgPlotErrorBars, MismatchedErrorsAreIgnored) {
  Figure figure;
  Series series = series_of({1, 2, 3}, {1, 2, 3}, Series::Style::markers);
  series.y_error = {0.1, 0.2};
  figure.series.push_back(series);
  const std::string svg = hopper::plot::render_svg(figure);
  EXPECT_EQ(count_of(svg, "error-bar"), 0u);
  EXPECT_EQ(count_of(svg, "<circle"), 3u);
}

TEST(SvgPlotText, TitleAndAxisLabelsAppearEscaped) {
  Figure figure = rate_figure();
  figure.title = "Rate & flow <W_o> \"2D\"";
  figure.y_label = "C (-) for Bo < 1";
  const std::string svg = hopper::plot::render_svg(figure);
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_THAT(svg, HasSubstr(">Rate &amp; flow &lt;W_o&gt; &quot;2D&quot;</text>"));
  EXPECT_THAT(svg, HasSubstr(">outlet width W_o (m)</text>"));
  EXPECT_THAT(svg, HasSubstr(">C (-) for Bo &lt; 1</text>"));
  EXPECT_THAT(svg, HasSubstr("rotate(-90)"));  // the y label
  EXPECT_THAT(svg, Not(HasSubstr("<W_o>")));
}

TEST(SvgPlotText, ControlCharactersDoNotBreakTheDocument) {
  Figure figure;
  figure.title = std::string("bad\x01title\x1b");
  EXPECT_EQ(xml_problem(hopper::plot::render_svg(figure)), "");
}

TEST(SvgPlotLegend, ListsEveryLabelledSeries) {
  Figure figure;
  figure.series.push_back(series_of({0, 1}, {0, 1}, Series::Style::line, "W_o = 8 mm"));
  figure.series.push_back(series_of({0, 1}, {0, 2}, Series::Style::markers, "W_o = 10 mm & wet"));
  figure.series.push_back(series_of({0, 1}, {0, 3}, Series::Style::line));
  figure.series.push_back(
      series_of({0, 1}, {0, 4}, Series::Style::line_and_markers, "W_o = 12 mm"));
  const std::string svg = hopper::plot::render_svg(figure);
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_THAT(texts_in_group(svg, "legend"),
              ElementsAre("W_o = 8 mm", "W_o = 10 mm &amp; wet", "W_o = 12 mm"));
}

TEST(SvgPlotLegend, NoLegendForASingleLabelledSeries) {
  Figure figure;
  figure.series.push_back(series_of({0, 1}, {0, 1}, Series::Style::line, "only"));
  figure.series.push_back(series_of({0, 1}, {1, 0}, Series::Style::line));
  EXPECT_THAT(hopper::plot::render_svg(figure), Not(HasSubstr("class=\"legend\"")));
}

TEST(SvgPlotLegend, SeriesGetDistinctColours) {
  Figure figure;
  for (int i = 0; i < 10; ++i) {
    figure.series.push_back(
        series_of({0, 1}, {0, 1.0 + i}, Series::Style::line, "s" + std::to_string(i)));
  }
  const std::string svg = hopper::plot::render_svg(figure);
  static const std::regex stroke("<g class=\"series\" fill=\"(#[0-9a-f]{6})\"");
  std::vector<std::string> colours;
  for (std::sregex_iterator it(svg.begin(), svg.end(), stroke), end; it != end; ++it) {
    colours.push_back((*it)[1]);
  }
  ASSERT_THAT(colours, SizeIs(10));
  std::sort(colours.begin(), colours.end());
  EXPECT_EQ(std::unique(colours.begin(), colours.end()), colours.end());
}

// A fitted line takes its points' colour, and the cycle goes on after it: points, fit, points
// draw in the first, first and second colours.
TEST(SvgPlotLegend, AFitTakesItsPointsColour) {
  Figure figure;
  figure.series.push_back(series_of({0, 1}, {0, 1}, Series::Style::markers, "runs A"));
  figure.series.push_back(series_of({0, 1}, {0, 1.1}, Series::Style::line, "fit A"));
  figure.series.back().colour_of_previous = true;
  figure.series.push_back(series_of({0, 1}, {0, 2}, Series::Style::markers, "runs B"));
  const std::string svg = hopper::plot::render_svg(figure);
  static const std::regex stroke("<g class=\"series\" fill=\"(#[0-9a-f]{6})\"");
  std::vector<std::string> colours;
  for (std::sregex_iterator it(svg.begin(), svg.end(), stroke), end; it != end; ++it) {
    colours.push_back((*it)[1]);
  }
  ASSERT_THAT(colours, SizeIs(3));
  EXPECT_EQ(colours[0], colours[1]);
  EXPECT_NE(colours[2], colours[0]);
  // The legend's swatches agree: the fit's line in the points' colour.
  EXPECT_THAT(svg, HasSubstr("<path fill=\"none\" stroke=\"" + colours[0]));
  EXPECT_THAT(svg, Not(HasSubstr("stroke=\"" + std::string("#2ca02c"))));  // no third colour
}

struct Box {
  double left, top, right, bottom;
};

// The rectangle of the first `<rect` after `marker` in the document.
Box rect_after(const std::string& svg, const std::string& marker) {
  static const std::regex rect(
      R"re(<rect x="([-\d.]+)" y="([-\d.]+)" width="([-\d.]+)" height="([-\d.]+)")re");
  const std::size_t at = svg.find(marker);
  std::smatch match;
  const std::string rest = svg.substr(at == std::string::npos ? svg.size() : at, 2000);
  if (!std::regex_search(rest, match, rect)) return {0, 0, -1, -1};
  const double x = std::stod(match[1]), y = std::stod(match[2]);
  return {x, y, x + std::stod(match[3]), y + std::stod(match[4])};
}

TEST(SvgPlotLegend, GoesInsideInACornerTheDataLeavesFree) {
  Figure figure;
  // Rising to the top right corner: the top left one is free.
  std::vector<double> x;
  for (int i = 0; i <= 20; ++i) x.push_back(0.5 * i);
  figure.series.push_back(series_of(x, x, Series::Style::markers, "measured discharge rate"));
  figure.series.push_back(series_of({0, 10}, {0, 10}, Series::Style::line, "Beverloo fit"));
  const std::string svg = hopper::plot::render_svg(figure);
  const Box frame = rect_after(svg, "<g class=\"frame\"");
  const Box legend = rect_after(svg, "<g class=\"legend\"");
  EXPECT_GT(legend.left, frame.left);
  EXPECT_LT(legend.right, 0.5 * (frame.left + frame.right));
  EXPECT_GT(legend.top, frame.top);
  EXPECT_LT(legend.bottom, frame.bottom);
  static const std::regex circle(R"re(<circle cx="([-\d.]+)" cy="([-\d.]+)" r="3"/>)re");
  for (std::sregex_iterator it(svg.begin(), svg.end(), circle), end; it != end; ++it) {
    const double x = std::stod((*it)[1]), y = std::stod((*it)[2]);
    EXPECT_FALSE(x > legend.left && x < legend.right && y > legend.top && y < legend.bottom)
        << "a marker at " << x << "," << y << " under the legend";
  }
}

// Markers on every point of an 11 x 11 grid: data in every corner, so a legend goes beside the
// plot.
Series grid_of_markers(const std::string& label) {
  std::vector<double> x, y;
  for (int i = 0; i <= 10; ++i) {
    for (int j = 0; j <= 10; ++j) {
      x.push_back(i);
      y.push_back(j);
    }
  }
  return series_of(x, y, Series::Style::markers, label);
}

TEST(SvgPlotLegend, GoesBesideThePlotWhereDataFillsEveryCorner) {
  Figure figure;
  figure.series.push_back(grid_of_markers("grid"));
  for (int i = 0; i < 30; ++i) {
    figure.series.push_back(
        series_of({0, 10}, {5, 5.0 + 0.1 * i}, Series::Style::line, "run " + std::to_string(i)));
  }
  const std::string svg = hopper::plot::render_svg(figure);
  EXPECT_EQ(xml_problem(svg), "");
  const Box frame = rect_after(svg, "<g class=\"frame\"");
  const auto legend_start = svg.find("<g class=\"legend\"");
  ASSERT_NE(legend_start, std::string::npos);
  EXPECT_EQ(svg.find("<rect", legend_start), std::string::npos);  // unframed beside the plot
  const std::string first_text = svg.substr(svg.find("<text x=\"", legend_start) + 9);
  EXPECT_GT(std::stod(first_text), frame.right);
  // 31 entries do not fit the plot's height: the last row counts the rest.
  const auto entries = texts_in_group(svg, "legend");
  ASSERT_THAT(entries, Not(IsEmpty()));
  EXPECT_THAT(entries.back(), ::testing::MatchesRegex("and [0-9]+ more"));
  EXPECT_EQ(entries.size() - 1 + std::stoul(entries.back().substr(4)), 31u);
}

// A legend beside the plot narrows it; the title, centred over the plot where it fits, moves
// right rather than run off the document's left edge (seen on the study's outlet-width figure).
TEST(SvgPlotText, ALongTitleStaysInsideTheDocumentBesideAnOutsideLegend) {
  Figure figure;
  figure.title = "Discharge rate vs outlet width, Beverloo fit per Bond number";
  figure.series.push_back(grid_of_markers("Bo = 3.51, V/Vp 0.01 (runs)"));
  figure.series.push_back(
      series_of({0, 10}, {0, 10}, Series::Style::line, "Bo = 3.51, V/Vp 0.01: C = 1.181"));
  const std::string svg = hopper::plot::render_svg(figure);
  const Box frame = rect_after(svg, "<g class=\"frame\"");
  ASSERT_LT(frame.right, 500);  // the legend is beside the plot
  const std::string title_tag = "<text class=\"title\" x=\"";
  const auto at = svg.find(title_tag);
  ASSERT_NE(at, std::string::npos);
  const double centre = std::stod(svg.substr(at + title_tag.size()));
  // 60 characters of 15 px bold text, at least 0.58 em each (the renderer's own estimate; real
  // glyphs of a sans-serif face average 0.5-0.6 em).
  const double half_width = 0.5 * 60 * 0.58 * 15;
  EXPECT_GE(centre - half_width, 0);
  EXPECT_LE(centre + half_width, 640);
  EXPECT_GT(centre, 0.5 * (frame.left + frame.right));  // moved right of the plot's centre
}

// A title too wide for the document at 15 px is written smaller, so that all of it shows.
TEST(SvgPlotText, ATitleWiderThanTheDocumentIsWrittenSmaller) {
  Figure figure = rate_figure();
  figure.title = std::string(90, 'W');
  const std::string svg = hopper::plot::render_svg(figure);
  const std::regex title(R"re(<text class="title" x="([-\d.]+)" y="24" font-size="([\d.]+)")re");
  std::smatch match;
  ASSERT_TRUE(std::regex_search(svg, match, title));
  const double centre = std::stod(match[1]), font = std::stod(match[2]);
  EXPECT_LT(font, 15);
  EXPECT_GE(font, 11);
  const double half_width = 0.5 * 90 * 0.58 * font;
  EXPECT_GE(centre - half_width, 0);
  EXPECT_LE(centre + half_width, 640);
  // A short title keeps the full size.
  figure.title = "rate";
  EXPECT_THAT(hopper::plot::render_svg(figure), HasSubstr("y=\"24\" font-size=\"15\""));
}

TEST(SvgPlotLegend, LongLabelsAreCutWithAnEllipsis) {
  Figure figure;
  figure.series.push_back(series_of({0, 1}, {0, 1}, Series::Style::line, std::string(200, 'w')));
  figure.series.push_back(series_of({0, 1}, {1, 0}, Series::Style::line, "short \u03bc"));
  const auto entries = texts_in_group(hopper::plot::render_svg(figure), "legend");
  ASSERT_THAT(entries, SizeIs(2));
  EXPECT_THAT(entries[0], AllOf(StartsWith("wwww"), ::testing::EndsWith("\u2026")));
  EXPECT_LT(entries[0].size(), 80u);
  EXPECT_EQ(entries[1], "short \u03bc");
}

TEST(SvgPlotDegenerate, NonFinitePointsAreSkipped) {
  Figure figure;
  Series series = series_of({1, 2, kNaN, 4, 5, 6, 7}, {1, kInf, 3, 4, -kInf, 6, kNaN},
                            Series::Style::line_and_markers);
  series.y_error = {0.1, 0.1, 0.1, kNaN, 0.1, 0.1, 0.1};
  figure.series.push_back(series);
  figure.markers.push_back({kNaN, "nowhere"});
  const std::string svg = hopper::plot::render_svg(figure);
  EXPECT_EQ(xml_problem(svg), "");
  // Finite: points 1, 4 and 6; none of them neighbours another, so no line has two points.
  EXPECT_EQ(count_of(svg, "<circle"), 3u);
  EXPECT_EQ(count_of(svg, "<polyline"), 0u);
  EXPECT_EQ(count_of(svg, "error-bar"), 2u);  // point 4's error is NaN
  EXPECT_THAT(svg, Not(HasSubstr("nowhere")));
  std::string lower = svg;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  EXPECT_THAT(lower, AllOf(Not(HasSubstr("nan")), Not(HasSubstr("inf"))));
  expect_nice_ticks_spanning(ticks_of(svg, "x"), 1, 6);
  expect_nice_ticks_spanning(ticks_of(svg, "y"), 1, 6);
}

TEST(SvgPlotDegenerate, ALineBreaksAtAMissingPoint) {
  Figure figure;
  figure.series.push_back(
      series_of({0, 1, 2, 3, 4, 5}, {0, 1, 2, kNaN, 4, 5}, Series::Style::line));
  const std::string svg = hopper::plot::render_svg(figure);
  EXPECT_EQ(count_of(svg, "<polyline"), 2u);
  EXPECT_EQ(count_of(svg, "<circle"), 0u);
}

TEST(SvgPlotDegenerate, EmptyFigureShowsAxesAndANoDataNote) {
  const std::string svg = hopper::plot::render_svg(Figure{});
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_THAT(svg, HasSubstr(">no data</text>"));
  EXPECT_THAT(svg, HasSubstr("class=\"frame\""));
  expect_nice_ticks_spanning(ticks_of(svg, "x"), 0, 1);
  expect_nice_ticks_spanning(ticks_of(svg, "y"), 0, 1);
}

TEST(SvgPlotDegenerate, OnlyNonFinitePointsAreNoData) {
  Figure figure;
  figure.series.push_back(series_of({kNaN, 1}, {1, kInf}, Series::Style::markers));
  const std::string svg = hopper::plot::render_svg(figure);
  EXPECT_THAT(svg, HasSubstr(">no data</text>"));
  EXPECT_EQ(count_of(svg, "<circle"), 0u);
}

TEST(SvgPlotDegenerate, ASinglePointGetsARangeAroundIt) {
  Figure figure;
  figure.series.push_back(series_of({0.01}, {0.025}, Series::Style::line));
  const std::string svg = hopper::plot::render_svg(figure);
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_EQ(count_of(svg, "<circle"), 1u);  // a line through one point would not show
  const auto x = ticks_of(svg, "x"), y = ticks_of(svg, "y");
  expect_nice_ticks_spanning(x, 0.01, 0.01);
  expect_nice_ticks_spanning(y, 0.025, 0.025);
  EXPECT_LT(x.front(), 0.01);
  EXPECT_GT(x.back(), 0.01);
}

TEST(SvgPlotDegenerate, ConstantYIsPadded) {
  Figure figure;
  figure.series.push_back(series_of({1, 2, 3}, {0.042, 0.042, 0.042}, Series::Style::markers));
  const auto y = ticks_of(hopper::plot::render_svg(figure), "y");
  expect_nice_ticks_spanning(y, 0.042, 0.042);
  EXPECT_LT(y.front(), 0.042);
  EXPECT_GT(y.back(), 0.042);
}

TEST(SvgPlotDegenerate, AllZeroRatesStartAtZero) {
  Figure figure;
  figure.series.push_back(series_of({30, 40, 50}, {0, 0, 0}, Series::Style::markers));
  const auto y = ticks_of(hopper::plot::render_svg(figure), "y");
  expect_nice_ticks_spanning(y, 0, 0);
  EXPECT_EQ(y.front(), 0);
}

TEST(SvgPlotDegenerate, MismatchedXAndYUseTheShorter) {
  Figure figure;
  figure.series.push_back(series_of({1, 2, 3, 4}, {1, 2}, Series::Style::markers));
  EXPECT_EQ(count_of(hopper::plot::render_svg(figure), "<circle"), 2u);
}

struct TickCase {
  double lo, hi;
};

class SvgPlotTickRanges : public ::testing::TestWithParam<TickCase> {};

TEST_P(SvgPlotTickRanges, AreNiceNumbersSpanningTheData) {
  const auto [lo, hi] = GetParam();
  Figure figure;
  figure.series.push_back(
      series_of({lo, 0.3 * lo + 0.7 * hi, hi}, {hi, lo, 0.5 * (lo + hi)}, Series::Style::line));
  const std::string svg = hopper::plot::render_svg(figure);
  expect_nice_ticks_spanning(ticks_of(svg, "x"), lo, hi);
  expect_nice_ticks_spanning(ticks_of(svg, "y"), lo, hi);
}

INSTANTIATE_TEST_SUITE_P(SvgPlot, SvgPlotTickRanges,
                         ::testing::Values(TickCase{0.004, 0.0123}, TickCase{-3.7, 120},
                                           TickCase{1.2e-5, 3.1e-5}, TickCase{12345, 12389},
                                           TickCase{2e6, 9.5e6}, TickCase{0, 3.7},
                                           TickCase{-0.25, -0.01}, TickCase{0.1, 1000}));

TEST(SvgPlotTicks, LabelsArePlainDecimalsWhereShort) {
  Figure figure;
  figure.series.push_back(series_of({0.004, 0.012}, {1000, 3000}, Series::Style::line));
  const std::string svg = hopper::plot::render_svg(figure);
  EXPECT_THAT(texts_in_group(svg, "x-tick-labels"), Contains("0.008"));
  EXPECT_THAT(texts_in_group(svg, "y-tick-labels"), Contains("2000"));
  EXPECT_THAT(svg, Not(HasSubstr("e-03")));
}

TEST(SvgPlotTicks, TinyValuesUseShortScientificLabels) {
  Figure figure;
  figure.series.push_back(series_of({0, 1}, {1e-5, 4e-5}, Series::Style::line));
  const auto labels = texts_in_group(hopper::plot::render_svg(figure), "y-tick-labels");
  EXPECT_THAT(labels, Contains("2e-5"));
  EXPECT_THAT(labels, Each(Not(HasSubstr("e-0"))));
}

TEST(SvgPlotRange, YFromZeroIncludesZero) {
  Figure figure;
  figure.series.push_back(series_of({1, 2, 3}, {5.2, 5.9, 5.5}, Series::Style::markers));
  figure.y_from_zero = true;
  const auto y = ticks_of(hopper::plot::render_svg(figure), "y");
  EXPECT_EQ(y.front(), 0);
  expect_nice_ticks_spanning(y, 0, 5.9);
}

TEST(SvgPlotRange, FixedRangesKeepTicksInsideAndCutTheData) {
  Figure figure;
  figure.series.push_back(
      series_of({-5, 0.5, 1e300, 2}, {0.2, 0.4, 0.6, 1e300}, Series::Style::line_and_markers));
  figure.x_range = {{0, 1}};
  figure.y_range = {{0, 0.5}};
  const std::string svg = hopper::plot::render_svg(figure);
  EXPECT_EQ(xml_problem(svg), "");
  const auto x = ticks_of(svg, "x"), y = ticks_of(svg, "y");
  EXPECT_EQ(x.front(), 0);
  EXPECT_EQ(x.back(), 1);
  EXPECT_EQ(y.front(), 0);
  EXPECT_EQ(y.back(), 0.5);
  EXPECT_EQ(count_of(svg, "<circle"), 1u);  // only (0.5, 0.4) is inside
  // Far-away points give no far-away coordinates.
  static const std::regex long_number(R"((^|[^#0-9])[0-9]{6,})");
  EXPECT_FALSE(std::regex_search(svg, long_number));
}

TEST(SvgPlotRange, InvalidFixedRangeFallsBackToTheData) {
  Figure figure;
  figure.series.push_back(series_of({2, 8}, {1, 3}, Series::Style::line));
  figure.x_range = {{5, 5}};
  figure.y_range = {{kNaN, 1}};
  const std::string svg = hopper::plot::render_svg(figure);
  expect_nice_ticks_spanning(ticks_of(svg, "x"), 2, 8);
  expect_nice_ticks_spanning(ticks_of(svg, "y"), 1, 3);
}

TEST(SvgPlotRange, RangesTooNarrowForDoublesFallBack) {
  Figure figure;
  figure.series.push_back(series_of({5e-324, 1e-310}, {1e15, 1e15 + 0.25}, Series::Style::markers));
  figure.y_range = {{1e15, 1e15 + 0.5}};  // ticks 0.05 apart at 1e15 would never end
  const std::string svg = hopper::plot::render_svg(figure);
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_THAT(ticks_of(svg, "x"), Not(IsEmpty()));
  EXPECT_THAT(ticks_of(svg, "y"), Not(IsEmpty()));
}

TEST(SvgPlotVerticalMarker, IsADashedLineWithItsLabel) {
  Figure figure;
  figure.title = "rate vs half-angle";
  figure.x_label = "hopper half-angle \u03b8 (deg)";
  figure.series.push_back(series_of({10, 20, 30}, {0.05, 0.049, 0.03}, Series::Style::markers));
  figure.markers.push_back({35, "\u03b8_c = 35\u00b0 (Jenike) <mass flow>"});
  const std::string svg = hopper::plot::render_svg(figure);
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_EQ(count_of(svg, "class=\"vertical-marker\""), 1u);
  EXPECT_THAT(svg, HasSubstr("stroke-dasharray"));
  EXPECT_THAT(texts_in_group(svg, "vertical-marker"),
              ElementsAre("\u03b8_c = 35\u00b0 (Jenike) &lt;mass flow&gt;"));
  // The automatic x range takes the marker in.
  EXPECT_GE(ticks_of(svg, "x").back(), 35);
}

TEST(SvgPlotVerticalMarker, OutsideAFixedRangeIsLeftOut) {
  Figure figure;
  figure.series.push_back(series_of({10, 20}, {1, 2}, Series::Style::markers));
  figure.x_range = {{0, 30}};
  figure.markers.push_back({45, "beyond"});
  EXPECT_THAT(hopper::plot::render_svg(figure), Not(HasSubstr("beyond")));
}

TEST(SvgPlotSize, TenDischargeCurvesOf3000PointsStaySmall) {
  Figure figure;
  figure.title = "M(t)";
  figure.x_label = "time t (s)";
  figure.y_label = "discharged mass M (kg)";
  for (int curve = 0; curve < 10; ++curve) {
    std::vector<double> t, m;
    for (int i = 0; i < 3000; ++i) {
      t.push_back(i * 0.001);
      m.push_back(std::min(0.5, (0.05 + 0.01 * curve) * i * 0.001 + 1e-4 * std::sin(i)));
    }
    figure.series.push_back(series_of(t, m, Series::Style::line, "run " + std::to_string(curve)));
  }
  const std::string svg = hopper::plot::render_svg(figure);
  EXPECT_LT(svg.size(), 1'500'000u);
  EXPECT_EQ(count_of(svg, "<polyline"), 10u);
  EXPECT_EQ(xml_problem(svg), "");
  // Coordinates carry one decimal at most.
  static const std::regex two_decimals(R"([0-9]\.[0-9]{2})");
  const std::size_t first_line = svg.find("<polyline");
  EXPECT_FALSE(std::regex_search(svg.substr(first_line, 20'000), two_decimals));
}

class SvgPlotFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    // A space and a quote in the name: paths reach the shell quoted.
    dir_ = std::filesystem::temp_directory_path() /
           ("hopper svg 'plot'-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path dir_;
};

TEST_F(SvgPlotFiles, WriteSvgWritesTheDocumentCreatingItsDirectory) {
  const Figure figure = rate_figure();
  const auto path = dir_ / "figures" / "rate.svg";
  std::string error;
  ASSERT_TRUE(hopper::plot::write_svg(figure, path, &error)) << error;
  std::ifstream in(path, std::ios::binary);
  std::stringstream content;
  content << in.rdbuf();
  EXPECT_EQ(content.str(), hopper::plot::render_svg(figure));
}

TEST_F(SvgPlotFiles, WriteSvgReportsAnUnwritablePath) {
  std::filesystem::create_directories(dir_ / "taken.svg");
  std::string error;
  EXPECT_FALSE(hopper::plot::write_svg(rate_figure(), dir_ / "taken.svg", &error));
  EXPECT_THAT(error, HasSubstr("taken.svg"));
  EXPECT_FALSE(hopper::plot::write_svg(rate_figure(), dir_ / "taken.svg", nullptr));
}

TEST_F(SvgPlotFiles, WithoutAConverterThereIsANoteAndNoPng) {
  const auto svg = dir_ / "rate.svg";
  ASSERT_TRUE(hopper::plot::write_svg(rate_figure(), svg, nullptr));
  const char* path_before = std::getenv("PATH");
  const std::string saved = path_before != nullptr ? path_before : "";
  ::setenv("PATH", dir_.c_str(), 1);  // a directory without converters
  std::string note;
  const bool converted = hopper::plot::write_png_if_possible(svg, &note);
  ::setenv("PATH", saved.c_str(), 1);
  EXPECT_FALSE(converted);
  EXPECT_THAT(note, HasSubstr("rsvg-convert"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "rate.png"));
  EXPECT_FALSE(hopper::plot::write_png_if_possible(dir_ / "missing.svg", nullptr));
}

TEST_F(SvgPlotFiles, AnInstalledConverterWritesAPngBesideTheSvg) {
  const auto svg = dir_ / "rate.svg";
  ASSERT_TRUE(hopper::plot::write_svg(rate_figure(), svg, nullptr));
  std::string note;
  if (!hopper::plot::write_png_if_possible(svg, &note)) {
    EXPECT_THAT(note, Not(IsEmpty()));
    GTEST_SKIP() << note;
  }
  std::ifstream png(dir_ / "rate.png", std::ios::binary);
  std::string signature(8, '\0');
  png.read(signature.data(), 8);
  EXPECT_EQ(signature, "\x89PNG\r\n\x1a\n");
  EXPECT_THAT(note, HasSubstr("rate.png"));
}

}  // namespace
