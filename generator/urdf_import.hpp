#pragma once
// URDF -> model file: a robot described for ROS becomes a model file in the seed's Eq.-6 notation
// (chains of rotx/roty/rotz/disp), so it goes through the same generator as a hand-written one.
#include <map>
#include <string>
#include <vector>

namespace robomill::gen {

struct UrdfImportOptions {
  std::string tool_link;  // the link whose frame carries the tool point `tcp`
  std::string name;       // the model's name; empty: the URDF robot's name
  // Rotor inertia reflected to a joint (URDF joint name -> kg m^2, kg for a prismatic joint):
  // the coordinate's armature. URDF has no such element; a name that is not a moving joint is refused.
  std::map<std::string, double> armature;
};

struct UrdfImport {
  std::string name;      // the model's name
  std::string toml;      // the model file's text
  int coordinates = 0;   // one per revolute, continuous or prismatic joint
  int bodies = 0;        // links with a positive mass
  std::vector<std::string> warnings;  // what the URDF holds that the model does not (friction, ...)
};

// Reads a URDF file and writes the model file's text. Throws robomill::UserError (exit 2) naming
// the file, and the line of the element where it can be found, for what cannot be imported:
// floating, planar and mimic joints, a missing tool link, a negative mass, an inertia no mass
// distribution has (a negative principal moment, the triangle inequality violated).
UrdfImport import_urdf(const std::string& urdf_path, const UrdfImportOptions& options);

// import_urdf, then the text through the generator, so that what a caller writes is a model file
// that generates; std::runtime_error if it does not (robomill's own mistake, not the user's).
UrdfImport import_urdf_checked(const std::string& urdf_path, const UrdfImportOptions& options);

}  // namespace robomill::gen
