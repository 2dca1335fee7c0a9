#pragma once
// The generator's Builder, internal to robomill-gen (not installed): from a checked model file to
// the Equations of mechanics.hpp. One class, its members defined by block:
//   mechanics_symbols_frames.cpp  symbols, expression parsing, frames (transform chains, Eq. 6)
//   mechanics_checks.cpp          parameter checks, coordinate use, the mass-matrix check
//   mechanics.cpp                 run(), the dynamics pieces both formulations share, finish()
//   mechanics_partials.cpp        the body-partials formulation (bodies, beams, efforts)
//   mechanics_recursive.cpp       the recursive formulation (Newton–Euler, composite bodies)
#include <array>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "beam_element.hpp"
#include "core/error.hpp"
#include "mechanics.hpp"

namespace robomill::gen::detail {
using GiNaC::ex;
using Mat3 = std::array<std::array<ex, 3>, 3>;
using Vec3 = std::array<ex, 3>;

const char* const axis_name[3] = {"x", "y", "z"};
// Kinematics of one frame: rotation to ground, origin in ground, angular velocity in own axes.
struct FrameKinematics {
  Mat3 R;
  Vec3 p;
  Vec3 w;
};

class Builder {
 public:
  Builder(const ModelSpec& spec, Equations& eq, Formulation formulation, JacobianMethod jacobians)
      : spec_(spec), eq_(eq), g_(eq.graph), formulation_(formulation), jacobians_(jacobians) {}

  void run();

 private:
  [[noreturn]] void fail(int line, const std::string& what) const {
    throw UserError(spec_.file + ":" + std::to_string(line) + ": " + what);
  }

  // ------------------------------------------------------------------ symbols and parsing
  // (mechanics_symbols_frames.cpp)
  void declare(const std::string& name, int line, const std::string& what);
  void declare_symbols();
  ex parse(const Text& text, const std::string& what);
  bool evaluate(const ex& e, double& value, int line) const;

  // ------------------------------------------------------------------ frames
  // (mechanics_symbols_frames.cpp)
  struct Elementary {
    char kind;  // 'x','y','z' rotation, 'd' displacement
    std::vector<ex> args;
  };
  static std::vector<std::string> split_top(const std::string& s, char sep);
  static std::string trim(const std::string& s);
  std::vector<Elementary> parse_chain(const FrameSpec& f);
  void resolve_frames();
  int coordinate_position(const std::string& name) const;
  Mat3 elementary_rotation(const Elementary& e, const std::string& tag, ex& angle);
  FrameKinematics build_frame(const std::string& name, FrameKinematics k,
                              const std::vector<Elementary>& chain);
  const FrameKinematics& frame(const std::string& name, int line, const std::string& who);

  // ------------------------------------------------------------------ checks
  // (mechanics_checks.cpp)
  void check_bodies();
  bool parameter_only(const ex& e) const;
  void add_check(ParameterCheck::Kind kind, const std::string& what, int line, const std::vector<ex>& values);
  static std::string canonical_text(const ex& e);
  static std::string readable_text(const ex& e);
  void find_denominators(const ex& e, std::map<std::string, ex>& found) const;
  void add_denominator_checks(const ex& e, const std::string& what, int line, std::set<std::string>& seen);
  void collect_parameter_checks();
  void effort_coefficient_checks();
  void check_mass_matrix();
  void check_coordinate_use();

  // ------------------------------------------------------------------ dynamics
  // What both formulations use (mechanics.cpp).
  Vec3 vec(const std::array<Text, 3>& t, const std::string& what);
  Vec3 point_in_ground(const FrameKinematics& k, const Vec3& r, const std::string& tag);
  std::vector<Vec3> partials(const Vec3& x, const std::string& tag);
  std::vector<Vec3> angular_partials(const Vec3& w, const std::string& tag);
  Vec3 time_derivative(const Vec3& x, const std::string& tag);
  static ex dot(const Vec3& a, const Vec3& b);
  struct BeamTerms {
    BeamSection<ex> sec;  // of one element
    ex Mb[12][12], Kb[12][12];
    ex alpha, beta;       // Rayleigh damping
  };
  BeamTerms beam_terms(const BeamSpec& b);
  std::array<ex, 12> mass_times(const BeamTerms& t, const std::array<ex, 12>& x, const std::string& name);
  void elastic_forces(const BeamTerms& t, const std::array<int, 6>& idx, const std::string& tag);
  Vec3 mean_position(const BeamTerms& t, const std::array<int, 6>& idx) const;
  ex weight_potential(const BeamTerms& t, const FrameKinematics& root, const Vec3& mean, const std::string& tag);
  Vec3 spring_damper_force(const EffortSpec& e, const std::string& tag, Vec3& delta);
  int coordinate_index(const std::string& name, int line, const std::string& who) const;
  const BodySpec* body(const std::string& name, int line, const std::string& who) const;
  std::vector<ex> armatures();
  void finish();

  // ------------------------------------------------------------------ body-partials formulation
  // (mechanics_partials.cpp)
  void bodies();
  void beams();
  void efforts();

  // ================================================================== recursive formulation
  // Each frame of the tree is a body of a recursion (Featherstone's composite-rigid-body and
  // Newton–Euler passes, written symbolically): its twist (v, w) in its own axes from its
  // parent's, the wrench of everything it carries and the composite inertia of its subtree
  // carried back to the parent, f_j = sum over frames of S_kj . wrench_k with S_kj the frame's own
  // partial twist for coordinate j, and M from I_k S_kj carried up the ancestors. A beam element is
  // a body of its root node's frame: T = 1/2 w' Mb w with w linear in that frame's twist and the
  // element's six rates (Boltzmann–Hamel: Newton–Euler for the frame, Lagrange for the element's
  // own coordinates). Same equations as the body-by-body formulation, grown linearly with the
  // frames for f and with coordinates times depth for M.
  // (mechanics_recursive.cpp)
  using Vec6 = std::array<ex, 6>;
  struct Link {
    std::string parent;
    Mat3 R;       // own axes in the parent's axes
    Vec3 r;       // own origin in the parent's axes
    Vec3 v, w;    // twist: origin velocity and angular velocity, own axes
    Vec3 vl, wl;  // the part from the frame's own transform (parent at rest)
    std::vector<std::pair<int, Vec6>> S;  // own partial twists (v then w) per coordinate
    Vec3 f, m;    // wrench on the subtree (applied minus inertial at qdd = 0), own axes, about origin
    Mat3 A, B, C; // composite inertia: (force, moment) = [A B; B' C] (vdot, wdot)
    // Rigid bodies only (no beam element): A = m 1 and B = -[h]x (h the first moment of mass), so
    // the inertia is carried to the parent as (m, h, C), ten numbers instead of three 3 x 3 blocks.
    bool rigid_inertia = true;
    bool has_gravity = false;
    Vec3 g;       // gravity in own axes
  };
  static Vec3 cross(const Vec3& a, const Vec3& b);
  Vec3 define3(const Vec3& x, const std::string& tag);
  static Vec3 times(const Mat3& M, const Vec3& x);
  static Vec3 times_transposed(const Mat3& M, const Vec3& x);
  static Mat3 zero3();
  static Mat3 skew(const Vec3& c);
  static Mat3 mul(const Mat3& a, const Mat3& b);
  static Mat3 transposed(const Mat3& a);
  Mat3 define33(const Mat3& a, const std::string& tag, bool symmetric);
  bool recursion_applies() const;
  void build_links();
  void rotated_derivative_rules(const Mat3& Re, int a, const ex& rate, const Vec3& x, const Vec3& y);
  const Vec3& gravity_in(const std::string& name);
  Vec3 in_frame(const std::string& name, const Vec3& x, const std::string& tag);
  void add_force(const std::string& frame, const Vec3& point, const Vec3& F);
  void add_mass(int j, int l, const ex& e);
  static ex dot6(const Vec6& s, const Vec3& f, const Vec3& m);
  void to_parent(const Link& L, Vec3& f, Vec3& m, const std::string& tag);
  void spread_mass(const std::string& from, int l, Vec3 f, Vec3 m, bool same_frame, const std::string& tag);
  void recursive_bodies();
  static Vec3 add(const Vec3& a, const Vec3& b);
  static Vec3 sub(const Vec3& a, const Vec3& b);
  void recursive_beams();
  void recursive_efforts();
  void add_moment(const std::string& frame, const Vec3& T);
  void recursive_pass();
  bool rigid_form(const Link& L) const;
  void carry_rigid_inertia(const std::string& name, Link& L, Link& P);
  void recursive();
  void mass_times_acceleration();
  struct Momentum {
    std::string frame;  // whose axes, about whose origin
    Vec3 linear, angular;
  };
  std::vector<Momentum> momenta_;                      // the recursive pass's bodies and beam elements
  std::vector<std::pair<int, ex>> coordinate_momenta_;  // a beam element's own coordinates

  std::map<std::string, Link> links_;
  std::map<std::string, std::string> parent_;

  const ModelSpec& spec_;
  Equations& eq_;
  Graph& g_;
  Formulation formulation_;
  JacobianMethod jacobians_;
  GiNaC::symtab table_;
  std::map<GiNaC::ex, double, GiNaC::ex_is_less> numeric_;
  std::map<std::string, int> declared_;
  std::map<std::string, FrameKinematics> frames_;
  std::map<std::string, std::vector<Elementary>> chains_, beam_chains_;
  std::vector<FrameSpec> beam_frames_;
  std::vector<std::string> frame_order_;
  std::map<std::string, ex> beam_rest_length_;  // beam node frame -> element length
  std::vector<ex> mass_, force_;
  ex kinetic_, potential_;
  Vec3 gravity_;
};

}  // namespace robomill::gen::detail
