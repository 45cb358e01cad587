// The values of a resolved scene that the fits and the result tables read (hopper.v1.SceneValues):
// computed once, by the server at submission, and carried with the job from then on.
#pragma once

#include "dem/scene.hpp"
#include "hopper/v1/service.pb.h"

namespace wire {

hopper::v1::SceneValues scene_values(const dem::Scene& scene);

}  // namespace wire
