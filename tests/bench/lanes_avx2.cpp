// pose_update_zoh for 4 and 8 trials and quaternion_from_rotation for 4 in AVX2 lanes
// (compiled with -mavx2, without FMA contraction: each lane the scalar operations): see
// lanes.hpp.
#include "lanes_avx2.hpp"

#include "lanes.hpp"

void pose_update_zoh_lanes4_avx2(double* state, double dt) { pose_update_zoh_soa<4>(state, dt); }
void pose_update_zoh_lanes8_avx2(double* state, double dt) { pose_update_zoh_soa<8>(state, dt); }
void quaternion_from_rotation_lanes4_avx2(const double* R, double* q) {
  quaternion_from_rotation_soa<4>(R, q);
}
