#pragma once
// The model file (TOML): what a user writes to describe a mechanism. See docs/model-file.md.
// Parsing keeps the line of every item so that each mistake is reported as FILE:LINE.
#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace robomill::gen {

// An expression as the user wrote it, with where it was written.
struct Text {
  std::string text;
  int line = 0;
};

struct ParameterSpec {
  std::string name;
  double value = 0;
  int line = 0;
};

struct CoordinateSpec {
  std::string name;
  double initial = 0, rate = 0;
  // Rotor inertia reflected to this coordinate (kg m^2; kg for a translation): added to M's
  // diagonal entry, N^2 J_rotor for a rotor behind a gear of ratio N. An expression of the parameters.
  Text armature{"0", 0};
  int line = 0;
};

struct FrameSpec {
  std::string name, parent = "ground";
  Text transform;
  int line = 0;
};

struct BodySpec {
  std::string name, frame;
  Text mass;
  std::array<Text, 3> com;      // centre of mass in the frame's axes
  std::array<Text, 6> inertia;  // central inertia in the frame's axes: xx yy zz xy xz yz
  int line = 0;
};

// A 3D Euler–Bernoulli beam by the co-rotational approach (seed Eq. 2): `frame` is the co-rotational
// frame at its first node; each of its `elements` places its end node from its first by
// disp(Le + u1, u2, u3) * rotx(u4) * roty(u5) * rotz(u6), Le = length / elements, the six u being
// configuration parameters (Eq. 6). The last node is the frame `end_frame`.
struct BeamSpec {
  std::string name, frame, end_frame;
  Text length, area, young, shear, density, iyy, izz, torsion;
  Text rayleigh_mass, rayleigh_stiffness;  // damping C = alpha M + beta K (default none)
  int elements = 1;
  bool rotary_inertia = false;             // rotary inertia of the sections in bending (Rayleigh beam)
  std::vector<std::string> coordinates;    // six per element, declared in [[coordinates]]
  int line = 0;
};

struct EffortSpec {
  enum Kind { generalized_force, torque, point_force, spring_damper } kind;
  std::string coordinate;             // generalized_force
  std::string body, reaction;         // torque (reaction may be "ground")
  std::string frame, other = "ground";// point_force, spring_damper
  std::array<Text, 3> axis, point, other_point, force, direction;
  bool has_direction = false;
  Text value, stiffness, damping, rest_length;
  int line = 0;
};

struct ModelSpec {
  std::string file;     // as given, for messages
  std::string source;   // file contents (hashed)
  std::string name, description;
  std::vector<ParameterSpec> parameters;
  std::vector<CoordinateSpec> coordinates;
  std::vector<Text> inputs;
  std::array<Text, 3> gravity;
  std::vector<FrameSpec> frames;
  std::vector<BodySpec> bodies;
  std::vector<BeamSpec> beams;
  std::vector<EffortSpec> efforts;
  std::vector<Text> outputs;  // frame names
  int line_of_name = 1;
};

// Reads and checks the structure of a model file. Throws robomill::UserError("FILE:LINE: ...").
ModelSpec read_model_file(const std::string& path);
ModelSpec parse_model_text(const std::string& text, const std::string& file_label);

}  // namespace robomill::gen
