// `hopper plot ID --out DIR`: the figures of a sweep as SVG (and PNG where a converter is
// installed): M(t) of every run, rate vs outlet width with the Beverloo fits, C vs Bo with the
// C(Bo) fit, rate vs half-angle with the critical angles; each only where the sweep gives it.
#pragma once

#include <cstdint>
#include <string>

#include "service_commands.hpp"

namespace hopper {

int plot_command(const Connection& connection, std::int64_t sweep_id, const std::string& out_dir);

}  // namespace hopper
