// What a contact law tells the shared contact evaluation at one overlap.
#pragma once

namespace dem {

struct ContactStiffness {
  double normal_elastic_force_n = 0;    // repulsive, >= 0
  double normal_damping_n_s_m = 0;      // dashpot coefficient on the normal relative velocity
  double tangential_stiffness_n_m = 0;  // spring constant on the tangential displacement
  double tangential_damping_n_s_m = 0;  // dashpot coefficient on the tangential velocity
};

}  // namespace dem
