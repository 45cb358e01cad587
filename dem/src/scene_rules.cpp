// The rules of a scene that involve more than one key: the liquid's alternative keys, the
// geometry, the time step's stability, the bin's capacity. Keys named in the messages are the
// ones to change.
#include <cmath>
#include <numbers>

#include "hopper_geometry.hpp"
#include "scene_schema.hpp"
#include "text/number_text.hpp"
#include "time_step.hpp"

namespace dem::scene_schema {

// Rules that involve more than one key. Keys named in the messages are the ones to change.
// A wet scene (any liquid.* key given) needs gamma or Bo, V/V_p or V/R^3, and the viscosity;
// each pair is completed from the one given, at the nominal radius.
void resolve_liquid(Scene& s, const std::set<std::string>& given,
                    const std::set<std::string>& failed, std::vector<FieldError>& errors,
                    std::vector<FieldError>& warnings) {
  LiquidSpec& liquid = s.liquid;
  liquid.wet = false;
  for (const std::string& key : given) {
    if (key.rfind("liquid.", 0) == 0) liquid.wet = true;
  }
  if (!liquid.wet) return;
  auto one_of = [&](const AlternativeKeys& keys) {
    const char* first = keys.first;
    const char* second = keys.second;
    const bool has_first = given.count(first) > 0, has_second = given.count(second) > 0;
    if (has_first && has_second) {
      errors.push_back({second, std::string("give ") + first + " or " + second + ", not both"});
    } else if (!has_first && !has_second) {
      errors.push_back(
          {first, std::string("missing: a wet scene needs ") + first + " or " + second});
    }
    return has_first;
  };
  const double r = 0.5 * s.particles.diameter_m;
  // gamma = Bo * (2 R^2 rho g / 3), eq. 8.
  const double gamma_per_bond = 2 * r * r * s.particles.density_kg_m3 * s.gravity_m_s2 / 3;
  if (one_of(kSurfaceTensionOrBond)) {
    liquid.bond_number = liquid.surface_tension_n_m / gamma_per_bond;
  } else {
    liquid.surface_tension_n_m = liquid.bond_number * gamma_per_bond;
  }
  constexpr double kVolumeRatioPerContent = 4 * std::numbers::pi / 3;
  if (one_of(kContentOrVolumeRatio)) {
    liquid.volume_ratio = kVolumeRatioPerContent * liquid.content;
  } else {
    liquid.content = liquid.volume_ratio / kVolumeRatioPerContent;
  }
  if (!given.count("liquid.viscosity_pa_s")) {
    errors.push_back({"liquid.viscosity_pa_s",
                      "missing: required when wet (range [0, 1000] Pa s; 0 turns the squeeze film "
                      "off)"});
  }
  if (!given.count("liquid.min_gap_m")) liquid.min_gap_m = 0.01 * s.particles.diameter_m;
  if (!failed.count("liquid.contact_angle_deg") && liquid.contact_angle_deg > 40) {
    warnings.push_back({"liquid.contact_angle_deg",
                        format_number(liquid.contact_angle_deg) +
                            " deg is outside the small contact angles the Mikami regression was "
                            "fitted for (we warn above 40 deg): the bridge force does not follow "
                            "cos beta there"});
  }
  if (liquid.content > 0.05) {
    warnings.push_back(
        {"liquid.content", "V/V_p = " + text::significant(liquid.content, 4) +
                               " is above the study's 0.05: bridges of neighbours would merge and "
                               "the pendular model may not hold"});
  }
}

// A rule runs only when every key it reads is valid on its own: on a value that failed its own
// check it would only repeat that error.
void check_cross_field(const Scene& s, const std::set<std::string>& given,
                       const std::set<std::string>& failed, std::vector<FieldError>& errors) {
  const double d_max = s.particles.diameter_m * (1 + s.particles.diameter_spread);
  const auto& h = s.hopper;
  auto add = [&errors](std::string key, std::string message) {
    errors.push_back({std::move(key), std::move(message)});
  };
  auto valid = [&failed](std::initializer_list<const char*> keys) {
    for (const char* key : keys) {
      if (failed.count(key)) return false;
    }
    return true;
  };
  const bool diameter_valid = valid({"particles.diameter_m", "particles.diameter_spread"});
  if (s.material.contact_model == ContactModel::hertz_mindlin &&
      !given.count("material.youngs_modulus_pa")) {
    add("material.youngs_modulus_pa",
        "missing: required when material.contact_model is "
        "hertz_mindlin (range [10000, 1e+12] Pa)");
  }
  if (s.material.contact_model != ContactModel::hertz_mindlin &&
      !given.count("material.normal_stiffness_n_m")) {
    add("material.normal_stiffness_n_m",
        std::string("missing: required when material.contact_model is ") +
            (s.material.contact_model == ContactModel::walton_braun ? "walton_braun"
                                                                    : "linear_spring_dashpot") +
            " (range (0, 1e+12] N/m)");
  }
  if (diameter_valid && valid({"hopper.outlet_width_m"}) && h.outlet_width_m <= d_max) {
    add("hopper.outlet_width_m", format_number(h.outlet_width_m) +
                                     " m is not wider than the largest particle diameter " +
                                     text::significant(d_max, 4) + " m");
  }
  if (valid({"hopper.outlet_width_m", "hopper.bin_width_m"}) && h.outlet_width_m >= h.bin_width_m) {
    add("hopper.outlet_width_m",
        format_number(h.outlet_width_m) +
            " m must be narrower than hopper.bin_width_m = " + format_number(h.bin_width_m) + " m");
  }
  if (diameter_valid && valid({"hopper.bin_width_m"}) && h.bin_width_m < 3 * d_max) {
    add("hopper.bin_width_m", format_number(h.bin_width_m) +
                                  " m is narrower than three particle diameters (" +
                                  text::significant(3 * d_max, 4) + " m)");
  }
  const bool thickness_valid =
      diameter_valid && valid({"hopper.thickness_m", "hopper.thickness_boundary"});
  // Neighbours' images are all seen; a particle's own image must stay out of its reach.
  const double reach = d_max + bridge_rupture_distance_m(s);
  if (thickness_valid && h.thickness_boundary == ThicknessBoundary::periodic &&
      h.thickness_m <= reach) {
    add("hopper.thickness_m",
        format_number(h.thickness_m) + " m is not above the interaction range d_max + bridge " +
            "rupture distance = " + text::significant(reach, 4) +
            " m: a particle would touch its own periodic image; use thickness_boundary: walls or "
            "a larger thickness");
  }
  if (thickness_valid && h.thickness_boundary == ThicknessBoundary::walls &&
      h.thickness_m <= d_max) {
    add("hopper.thickness_m", format_number(h.thickness_m) +
                                  " m is not wider than the largest particle diameter " +
                                  text::significant(d_max, 4) + " m");
  }
  if (valid({"discharge.steady_window_start", "discharge.steady_window_end"}) &&
      s.discharge.steady_window_start >= s.discharge.steady_window_end) {
    add("discharge.steady_window_start", format_number(s.discharge.steady_window_start) +
                                             " must be below discharge.steady_window_end = " +
                                             format_number(s.discharge.steady_window_end));
  }
  const double max_fraction = max_time_step_fraction(s.material.contact_model);
  const bool stiffness_given = s.material.contact_model == ContactModel::hertz_mindlin
                                   ? given.count("material.youngs_modulus_pa") > 0
                                   : given.count("material.normal_stiffness_n_m") > 0;
  if (failed.empty() && stiffness_given && s.numerics.time_step_fraction > max_fraction) {
    add("numerics.time_step_fraction",
        format_number(s.numerics.time_step_fraction) + " gives dt = " +
            text::significant(time_step_s(s), 4) + " s, above the stability limit " +
            text::significant(max_fraction * reference_time_s(s), 4) + " s (fraction at most " +
            format_number(max_fraction) + " of the " +
            (s.material.contact_model == ContactModel::hertz_mindlin ? "Rayleigh" : "contact") +
            " time " + text::significant(reference_time_s(s), 4) + " s)");
  }
  const double viscous_limit = viscous_time_step_limit_s(s);
  if (failed.empty() && stiffness_given && s.liquid.wet && time_step_s(s) >= viscous_limit) {
    add("numerics.time_step_fraction",
        format_number(s.numerics.time_step_fraction) +
            " gives dt = " + text::significant(time_step_s(s), 4) +
            " s, not below the squeeze-film limit m*/c = " + text::significant(viscous_limit, 4) +
            " s (c = 6 pi eta R*^2 / h_min with liquid.viscosity_pa_s = " +
            format_number(s.liquid.viscosity_pa_s) +
            " and liquid.min_gap_m = " + text::significant(s.liquid.min_gap_m, 4) +
            "); use a fraction below " + text::significant(viscous_limit / reference_time_s(s), 4) +
            ", a larger min_gap_m or a smaller viscosity");
  }
  const double incline_height_m = HopperGeometry::transition_height_m(h);
  if (errors.empty() && incline_height_m >= h.bin_height_m) {
    add("hopper.half_angle_deg",
        format_number(h.half_angle_deg) + " deg gives inclined walls " +
            text::significant(incline_height_m, 4) + " m high, not below hopper.bin_height_m = " +
            format_number(h.bin_height_m) + " m (raise the bin or the angle)");
  }
  const double grid_cells = grid_cells_of_one_diameter(s);
  if (errors.empty() && grid_cells > kMaxGridCells) {
    add("particles.diameter_m",
        format_number(s.particles.diameter_m) +
            " m is too small for this hopper: its domain spans " +
            text::significant(grid_cells, 4) +
            " cells of the largest diameter, and the neighbour grid indexes at most " +
            text::significant(kMaxGridCells, 4) + " (a bin of at most that many particle volumes)");
  }
  if (errors.empty()) {
    const std::int64_t capacity = bin_capacity(s);
    if (s.particles.count > capacity) {
      add("particles.count", std::to_string(s.particles.count) +
                                 " particles do not fit in the bin: the fill places at most " +
                                 std::to_string(capacity) +
                                 " (raise hopper.bin_height_m or lower particles.count)");
    }
  }
}

}  // namespace dem::scene_schema
