#include "urdf_import.hpp"

#include <urdf_parser/urdf_parser.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <unistd.h>

#include "core/error.hpp"
#include "core/files.hpp"
#include "core/parameter_checks.hpp"
#include "generate.hpp"

namespace robomill::gen {
namespace {

std::string number(double v) {
  if (v == 0) return "0";  // no "-0"
  char buf[32];
  for (int digits = 15; digits <= 17; ++digits) {  // the shortest text that reads back exactly
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

bool is_zero(double v) { return std::abs(v) < 1e-15; }

// The names a model file may use: letters, digits and '_', starting with a letter, none of the
// words the expression parser reserves.
class Names {
 public:
  std::string make(const std::string& raw) {
    std::string s;
    for (char c : raw) s += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
    if (s.empty() || !std::isalpha(static_cast<unsigned char>(s[0]))) s = "n_" + s;
    static const std::set<std::string> reserved{"t", "pi", "ground", "sin", "cos", "tan", "exp", "log",
                                                "sqrt", "abs", "asin", "acos", "atan", "atan2", "sinh",
                                                "cosh", "tanh", "g", "Fx", "Fy", "Fz", "tcp", "identity"};
    if (reserved.count(s) || (s.size() > 4 && s.compare(s.size() - 4, 4, "_dot") == 0)) s += "_";
    std::string unique = s;
    for (int k = 2; !used_.insert(unique).second; ++k) unique = s + "_" + std::to_string(k);
    return unique;
  }

 private:
  std::set<std::string> used_;
};

// Line of the element `<tag ... name="NAME"` in the URDF text (0 when not found), for messages.
int line_of(const std::string& text, const std::string& tag, const std::string& name) {
  const std::string key = "name=\"" + name + "\"";
  size_t pos = 0;
  while ((pos = text.find("<" + tag, pos)) != std::string::npos) {
    const size_t end = text.find('>', pos);
    const char after = pos + tag.size() + 1 < text.size() ? text[pos + tag.size() + 1] : '>';
    if (end != std::string::npos && std::isspace(static_cast<unsigned char>(after)) &&
        text.substr(pos, end - pos).find(key) != std::string::npos)
      return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
    pos += tag.size() + 1;
  }
  return 0;
}

Eigen::Matrix3d rotation_of(const urdf::Rotation& r) {
  return Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized().toRotationMatrix();
}

// The placement of a URDF pose as elementary transforms: the translation, then the fixed-axis
// roll-pitch-yaw rotation R = Rz(yaw) Ry(pitch) Rx(roll), i.e. rotz, roty, rotx about the moving
// axes in that order.
void pose_chain(const urdf::Pose& pose, std::vector<std::string>& chain) {
  const auto& p = pose.position;
  if (!is_zero(p.x) || !is_zero(p.y) || !is_zero(p.z))
    chain.push_back("disp(" + number(p.x) + ", " + number(p.y) + ", " + number(p.z) + ")");
  double roll, pitch, yaw;
  pose.rotation.getRPY(roll, pitch, yaw);
  if (!is_zero(yaw)) chain.push_back("rotz(" + number(yaw) + ")");
  if (!is_zero(pitch)) chain.push_back("roty(" + number(pitch) + ")");
  if (!is_zero(roll)) chain.push_back("rotx(" + number(roll) + ")");
}

// A rotation by q about the unit axis a of the joint frame: about a principal axis directly,
// otherwise by turning z onto a (rotz(alpha) roty(beta)), rotating about z, and turning back.
void rotation_chain(const Eigen::Vector3d& a, const std::string& q, std::vector<std::string>& chain) {
  const char* names[3] = {"rotx", "roty", "rotz"};
  for (int i = 0; i < 3; ++i) {
    if (std::abs(std::abs(a[i]) - 1) < 1e-12) {
      chain.push_back(std::string(names[i]) + (a[i] > 0 ? "(" + q + ")" : "(-" + q + ")"));
      return;
    }
  }
  const double alpha = std::atan2(a.y(), a.x()), beta = std::acos(std::clamp(a.z(), -1.0, 1.0));
  chain.push_back("rotz(" + number(alpha) + ")");
  chain.push_back("roty(" + number(beta) + ")");
  chain.push_back("rotz(" + q + ")");
  chain.push_back("roty(" + number(-beta) + ")");
  chain.push_back("rotz(" + number(-alpha) + ")");
}

std::string join(const std::vector<std::string>& chain) {
  if (chain.empty()) return "identity";
  std::string s;
  for (size_t i = 0; i < chain.size(); ++i) s += (i ? " * " : "") + chain[i];
  return s;
}

// A TOML basic string: quotes, backslashes and control characters escaped, so that no name of the
// URDF ends the string or the line.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}
// A URDF name inside a TOML comment: on one line (a newline would start a line of TOML).
std::string comment(const std::string& s) {
  std::string out;
  for (unsigned char c : s) out += (c < 0x20 || c == 0x7f) ? '?' : static_cast<char>(c);
  return out;
}

}  // namespace

UrdfImport import_urdf(const std::string& path, const UrdfImportOptions& options) {
  std::ifstream in(path);
  if (!in) throw UserError(path + ": cannot read the URDF file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  const urdf::ModelInterfaceSharedPtr robot = urdf::parseURDF(text);
  if (!robot) throw UserError(path + ": not a valid URDF (the parser's reason is printed above)");
  auto where = [&](const std::string& tag, const std::string& name) {
    const int line = line_of(text, tag, name);
    return path + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": ";
  };
  if (options.tool_link.empty()) throw UserError(path + ": name the tool link (--tool LINK)");
  if (!robot->getLink(options.tool_link)) {
    std::vector<urdf::LinkSharedPtr> links;
    robot->getLinks(links);
    std::string known;
    for (const auto& l : links) known += (known.empty() ? "" : ", ") + l->name;
    throw UserError(path + ": the tool link '" + options.tool_link + "' is not a link of the robot (links: " + known + ")");
  }

  UrdfImport result;
  Names names;
  result.name = names.make(options.name.empty() ? robot->getName() : options.name);
  std::map<std::string, std::string> frame_of;  // URDF link -> frame name
  std::ostringstream coordinates, frames, bodies, efforts;
  std::vector<std::string> inputs;
  std::set<std::string> armature_used;

  const urdf::LinkConstSharedPtr root = robot->getRoot();
  // The root link is the robot's base: its frame is the ground frame itself.
  frame_of[root->name] = names.make(root->name);
  frames << "[[frames]]\nname = " << quoted(frame_of[root->name]) << "  # URDF root link, fixed to the ground\n"
         << "transform = \"identity\"\n\n";
  if (root->inertial && root->inertial->mass > 0)
    result.warnings.push_back("the root link '" + root->name + "' is fixed: its inertia plays no part and is left out");

  std::function<void(const urdf::LinkConstSharedPtr&)> visit = [&](const urdf::LinkConstSharedPtr& link) {
    for (const urdf::JointSharedPtr& joint : link->child_joints) {
      const std::string at = where("joint", joint->name);
      if (joint->mimic) throw UserError(at + "joint '" + joint->name + "' mimics another joint: a coupled coordinate is not supported");
      const urdf::LinkConstSharedPtr child = robot->getLink(joint->child_link_name);
      const std::string frame = names.make(child->name);
      frame_of[child->name] = frame;
      std::vector<std::string> chain;
      {
        const urdf::Pose& o = joint->parent_to_joint_origin_transform;
        for (double v : {o.position.x, o.position.y, o.position.z, o.rotation.x, o.rotation.y, o.rotation.z, o.rotation.w,
                         joint->axis.x, joint->axis.y, joint->axis.z})
          if (!std::isfinite(v)) throw UserError(at + "joint '" + joint->name + "': its origin or axis is not a finite number");
      }
      pose_chain(joint->parent_to_joint_origin_transform, chain);
      const Eigen::Vector3d axis = Eigen::Vector3d(joint->axis.x, joint->axis.y, joint->axis.z);
      switch (joint->type) {
        case urdf::Joint::FIXED:
          break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS:
        case urdf::Joint::PRISMATIC: {
          if (!(axis.norm() > 1e-12)) throw UserError(at + "joint '" + joint->name + "' has a zero axis");
          const Eigen::Vector3d a = axis.normalized();
          const std::string q = names.make(joint->name);
          const bool prismatic = joint->type == urdf::Joint::PRISMATIC;
          double initial = 0;
          coordinates << "[[coordinates]]\nname = " << quoted(q) << "  # URDF joint '" << comment(joint->name) << "', "
                      << (prismatic ? "prismatic (m)" : joint->type == urdf::Joint::CONTINUOUS ? "continuous (rad)" : "revolute (rad)")
                      << "\n";
          if (joint->limits && joint->type != urdf::Joint::CONTINUOUS) {
            const auto& lim = *joint->limits;
            if (lim.lower > lim.upper)
              throw UserError(at + "joint '" + joint->name + "': lower limit " + number(lim.lower) + " above upper " + number(lim.upper));
            if (lim.lower < lim.upper && (0 < lim.lower || 0 > lim.upper)) initial = 0.5 * (lim.lower + lim.upper);
            coordinates << "# limits from the URDF: position [" << number(lim.lower) << ", " << number(lim.upper)
                        << "], velocity " << number(lim.velocity) << ", effort " << number(lim.effort)
                        << " (kept for the user; the dynamics do not enforce them)\n";
          }
          coordinates << "initial = " << number(initial) << "\n";
          if (auto it = options.armature.find(joint->name); it != options.armature.end()) {
            coordinates << "armature = " << number(it->second) << (prismatic ? "  # kg" : "  # kg m^2")
                        << ", rotor inertia reflected to the joint (--armature)\n";
            armature_used.insert(joint->name);
          }
          coordinates << "\n";
          if (prismatic)
            chain.push_back("disp(" + number(a.x()) + "*" + q + ", " + number(a.y()) + "*" + q + ", " + number(a.z()) + "*" + q + ")");
          else
            rotation_chain(a, q, chain);
          const std::string tau = "tau_" + q;
          inputs.push_back(tau);
          std::string value = tau;
          if (joint->dynamics && joint->dynamics->damping != 0) {
            if (!(joint->dynamics->damping >= 0) || !std::isfinite(joint->dynamics->damping))
              throw UserError(at + "joint '" + joint->name + "' has a damping of " + number(joint->dynamics->damping) +
                              " (must be a finite number >= 0)");
            value += " - " + number(joint->dynamics->damping) + "*" + q + "_dot";
          }
          if (joint->dynamics && joint->dynamics->friction != 0)
            result.warnings.push_back("joint '" + joint->name + "': Coulomb friction " + number(joint->dynamics->friction) +
                                      " is not imported (not smooth); add it as an effort if you need it");
          efforts << "[[efforts]]  # actuator of joint '" << comment(joint->name) << "'" << (prismatic ? " (N)" : " (N m)") << "\n"
                  << "type = \"generalized_force\"\ncoordinate = " << quoted(q) << "\nvalue = " << quoted(value) << "\n\n";
          ++result.coordinates;
          break;
        }
        default:
          throw UserError(at + "joint '" + joint->name + "' is " +
                          (joint->type == urdf::Joint::FLOATING ? "floating" : joint->type == urdf::Joint::PLANAR ? "planar" : "of unknown type") +
                          ": only revolute, continuous, prismatic and fixed joints can be imported");
      }
      frames << "[[frames]]\nname = " << quoted(frame) << "  # URDF link '" << comment(child->name) << "', joint '" << comment(joint->name) << "'\n"
             << "parent = " << quoted(frame_of.at(link->name)) << "\ntransform = " << quoted(join(chain)) << "\n\n";
      if (child->inertial) {
        const urdf::Inertial& in = *child->inertial;
        const std::string at_link = where("link", child->name);
        // mass 0 (a frame, a sensor) and zero inertia (a point mass: HyQ's trunk_imu) are legal;
        // the equations' M is checked as a whole when the model generates
        if (!(in.mass >= 0) || !std::isfinite(in.mass)) throw UserError(at_link + "link '" + child->name + "' has mass " + number(in.mass) + " kg");
        for (double v : {in.origin.position.x, in.origin.position.y, in.origin.position.z, in.origin.rotation.x,
                         in.origin.rotation.y, in.origin.rotation.z, in.origin.rotation.w})
          if (!std::isfinite(v)) throw UserError(at_link + "link '" + child->name + "': its inertial origin is not a finite number");
        Eigen::Matrix3d I;
        I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
        const Eigen::Matrix3d R = rotation_of(in.origin.rotation);
        const Eigen::Matrix3d Il = R * I * R.transpose();  // central inertia in the link frame's axes
        const double v[6] = {Il(0, 0), Il(1, 1), Il(2, 2), Il(0, 1), Il(0, 2), Il(1, 2)};
        const std::string wrong = check_violation(ROBOMILL_CHECK_INERTIA, v, v);
        if (!wrong.empty()) throw UserError(at_link + "link '" + child->name + "': the inertia tensor " + wrong);
        if (in.mass == 0 && Il.isZero(0)) {
          visit(child);
          continue;
        }
        const auto& c = in.origin.position;
        bodies << "[[bodies]]\nname = " << quoted(names.make(child->name + "_body")) << "\nframe = " << quoted(frame)
               << "\nmass = " << number(in.mass) << "\ncom = [" << number(c.x) << ", " << number(c.y) << ", " << number(c.z)
               << "]\ninertia = [" << number(Il(0, 0)) << ", " << number(Il(1, 1)) << ", " << number(Il(2, 2)) << ", "
               << number(Il(0, 1)) << ", " << number(Il(0, 2)) << ", " << number(Il(1, 2)) << "]  # Ixx Iyy Izz Ixy Ixz Iyz\n\n";
        ++result.bodies;
      }
      visit(child);
    }
  };
  visit(root);
  for (const auto& [joint, value] : options.armature)
    if (!armature_used.count(joint)) {
      std::string moving;
      for (const auto& [name, j] : robot->joints_)
        if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS || j->type == urdf::Joint::PRISMATIC)
          moving += (moving.empty() ? "" : ", ") + name;
      throw UserError("--armature " + joint + "=" + number(value) + ": '" + joint + "' is not a moving joint of " + path +
                      " (its revolute, continuous and prismatic joints: " + moving + ")");
    }
  if (result.coordinates == 0) throw UserError(path + ": the robot has no revolute, continuous or prismatic joint");
  if (result.bodies == 0) throw UserError(path + ": no moving link has a mass: the equations of motion would be empty");

  std::ostringstream out;
  out << "# Imported from the URDF file " << comment(std::filesystem::path(path).filename().string()) << " by robomill import-urdf.\n"
      << "# Joint origins are disp/rot chains (URDF rpy = rotz(yaw) * roty(pitch) * rotx(roll)); each moving\n"
      << "# joint is a coordinate with a generalized-force input tau_<joint>; the cutting force Fx, Fy, Fz\n"
      << "# (ground axes) acts at the tool point tcp, the origin of link '" << comment(options.tool_link) << "'.\n"
      << "name = " << quoted(result.name) << "\n"
      << "description = " << quoted("robot '" + robot->getName() + "' imported from URDF") << "\n"
      << "gravity = [0, 0, \"-g\"]  # URDF robots stand with z up\n"
      << "inputs = [";
  inputs.insert(inputs.end(), {"Fx", "Fy", "Fz"});
  for (size_t i = 0; i < inputs.size(); ++i) out << (i ? ", " : "") << quoted(inputs[i]);
  out << "]\noutputs = [\"tcp\"]\n\n[parameters]\ng = 9.81  # m/s^2\n\n"
      << coordinates.str() << frames.str()
      << "[[frames]]\nname = \"tcp\"  # the tool point\nparent = " << quoted(frame_of.at(options.tool_link))
      << "\ntransform = \"identity\"\n\n"
      << bodies.str() << efforts.str()
      << "[[efforts]]  # the cutting force at the tool point\ntype = \"point_force\"\nframe = \"tcp\"\n"
      << "force = [\"Fx\", \"Fy\", \"Fz\"]\n";
  result.toml = out.str();
  return result;
}

UrdfImport import_urdf_checked(const std::string& path, const UrdfImportOptions& options) {
  UrdfImport r = import_urdf(path, options);
  const std::filesystem::path check =
      std::filesystem::temp_directory_path() / ("robomill_urdf_" + std::to_string(::getpid()) + ".toml");
  write_file_atomically(check.string(), r.toml);
  try {
    generate_model(check.string());
  } catch (const UserError& e) {
    std::filesystem::remove(check);
    std::string what = e.what();
    // the robot's own mistake: a joint that moves nothing with inertia (massless links, no armature)
    if (what.find("the mass matrix is singular") != std::string::npos) {
      const size_t colon = what.find(": ", check.string().size());
      throw UserError(path + ": " + what.substr(colon == std::string::npos ? 0 : colon + 2) +
                      " (the URDF joint of that coordinate; an armature is given by --armature JOINT=VALUE)");
    }
    throw std::runtime_error(std::string("the imported model does not generate (please report): ") + e.what());
  }
  std::filesystem::remove(check);
  return r;
}

}  // namespace robomill::gen
