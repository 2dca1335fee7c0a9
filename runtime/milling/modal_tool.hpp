#pragma once
// The modal tool / machine model of Eq. 3 as a runtime Model: one coordinate per mode (modal
// displacement at the tool point, m), inputs Fx, Fy, Fz (N) applied at the tool point, output frame
// `tcp` whose position is the tool deflection (the sum of each mode's coordinate times its
// direction; a mode's force is its direction . F).
#include "core/model.hpp"
#include "milling/lobes.hpp"

namespace robomill::milling {

// Parameters of the model: "modes_x", "modes_y", "modes_directed", then mass, damping, stiffness
// of each mode ("x1_mass", "x1_damping", "x1_stiffness", ..., "y1_mass", ...) and of each directed
// one with its direction ("m1_mass", ..., "m1_dx", "m1_dy", "m1_dz").
Model make_modal_tool_model(const ModalDynamics& modes);

}  // namespace robomill::milling
