#pragma once
// What the controller's force prediction (control/predicted_force.hpp) needs of a robot case's
// [milling] table: the tool, the cutting law, the spindle speed and the box workpiece's pose.
#include <functional>
#include <string>

#include "control/predicted_force.hpp"
#include "machining/robot_machining.hpp"

namespace robomill::machining {

// `fail` is called (and must throw) for a cut the prediction cannot represent: a planar workpiece
// (the prediction takes a box's top face and the tip's depth below it).
control::CutPrediction predicted_cut(const MillingSpec& milling, const std::function<void(const std::string&)>& fail);

}  // namespace robomill::machining
