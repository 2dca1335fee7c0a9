#include "machining/predicted_cut.hpp"

namespace robomill::machining {

control::CutPrediction predicted_cut(const MillingSpec& m, const std::function<void(const std::string&)>& fail) {
  if (!m.box)
    fail("deflection_compensation = { force = \"predicted\" } needs a box workpiece in space ([milling] workpiece = "
         "{ size = [lx, ly, lz] }): the prediction takes the engagement from its top face; with a planar workpiece use "
         "force = \"sensed\"");
  control::CutPrediction p;
  p.law = m.law;
  p.radius = m.tool.diameter / 2;
  p.teeth = m.tool.teeth;
  p.helix_angle = m.tool.helix_angle;
  p.rotation = m.tool.rotation;
  p.spindle_speed = m.spindle_speed;
  p.box = *m.box;
  p.workpiece_rotation = m.pose_rotation;
  p.workpiece_origin = m.pose_origin;
  return p;
}

}  // namespace robomill::machining
