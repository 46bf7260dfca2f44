// SPDX-License-Identifier: MIT
#include "snapshot.hpp"

#include "attitude/rotation.hpp"

namespace att::io {

EulerDeg euler_deg(const AttitudeSnapshot& s) { return att::euler_deg(to_quaternion(s.q_nb)); }

}  // namespace att::io
