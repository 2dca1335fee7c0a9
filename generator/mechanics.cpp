// Builder's driver and the dynamics both formulations share: run() (symbols, frames, checks, one
// formulation, finish), points and partial velocities, a beam element's matrices, elastic forces
// and weight, a spring-damper's force, the armatures, and finish() (M, f, energies, Jacobians, the
// output frames and every frame's pose).
#include "mechanics.hpp"

#include "mechanics_builder.hpp"

namespace robomill::gen {
namespace detail {

void Builder::run() {
  declare_symbols();
  resolve_frames();
  check_bodies();
  check_coordinate_use();
  collect_parameter_checks();
  if (formulation_ == Formulation::recursive && recursion_applies()) {
    recursive();
  } else {
    bodies();
    beams();
    efforts();
  }
  finish();
  check_mass_matrix();
  mass_times_acceleration();  // last: the nodes of the other functions keep their names
}

Vec3 Builder::vec(const std::array<Text, 3>& t, const std::string& what) {
  return {parse(t[0], what), parse(t[1], what), parse(t[2], what)};
}

Vec3 Builder::point_in_ground(const FrameKinematics& k, const Vec3& r, const std::string& tag) {
  Vec3 x;
  for (int i = 0; i < 3; ++i)
    x[i] = g_.define(k.p[i] + k.R[i][0] * r[0] + k.R[i][1] * r[1] + k.R[i][2] * r[2],
                     tag + "_" + axis_name[i]);
  return x;
}

// Partial velocities: d x / d q_j.
std::vector<Vec3> Builder::partials(const Vec3& x, const std::string& tag) {
  std::vector<Vec3> d(eq_.n);
  for (int j = 0; j < eq_.n; ++j)
    for (int i = 0; i < 3; ++i)
      d[j][i] = g_.define(g_.derivative(x[i], eq_.q[j]),
                          "d" + tag + "_" + axis_name[i] + "_d" + spec_.coordinates[j].name);
  return d;
}

// Partial angular velocities: d w / d qd_j.
std::vector<Vec3> Builder::angular_partials(const Vec3& w, const std::string& tag) {
  std::vector<Vec3> th(eq_.n);
  for (int j = 0; j < eq_.n; ++j)
    for (int i = 0; i < 3; ++i)
      th[j][i] = g_.define(g_.derivative(w[i], eq_.qd[j]),
                           "th" + tag + "_" + axis_name[i] + "_d" + spec_.coordinates[j].name);
  return th;
}

Vec3 Builder::time_derivative(const Vec3& x, const std::string& tag) {
  Vec3 v;
  for (int i = 0; i < 3; ++i) v[i] = g_.define(g_.time_derivative(x[i]), tag + "_" + axis_name[i]);
  return v;
}

ex Builder::dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// One element's matrices of a beam, as constant graph nodes.
Builder::BeamTerms Builder::beam_terms(const BeamSpec& b) {
  const std::string where = "beam '" + b.name + "'";
  BeamTerms t{{parse(b.young, where), parse(b.shear, where), parse(b.density, where), parse(b.area, where),
               parse(b.length, where) / b.elements, parse(b.iyy, where), parse(b.izz, where), parse(b.torsion, where)},
              {}, {}, parse(b.rayleigh_mass, where), parse(b.rayleigh_stiffness, where)};
  const BeamMatrix<ex> Mraw = beam_mass(t.sec, b.rotary_inertia ? BendingRotaryInertia::include
                                                                 : BendingRotaryInertia::exclude);
  const BeamMatrix<ex> Kraw = beam_stiffness(t.sec);
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j) {
      t.Mb[i][j] = g_.define(Mraw[i][j], "Mb_" + b.name + "_" + std::to_string(i) + "_" + std::to_string(j));
      t.Kb[i][j] = g_.define(Kraw[i][j], "Kb_" + b.name + "_" + std::to_string(i) + "_" + std::to_string(j));
    }
  return t;
}

std::array<ex, 12> Builder::mass_times(const BeamTerms& t, const std::array<ex, 12>& x, const std::string& name) {
  std::array<ex, 12> y;
  for (int i = 0; i < 12; ++i) {
    ex sum = 0;
    for (int k = 0; k < 12; ++k)
      if (!t.Mb[i][k].is_zero() && !x[k].is_zero()) sum += t.Mb[i][k] * x[k];
    y[i] = g_.define(sum, name + "_" + std::to_string(i));
  }
  return y;
}

// Elastic forces and Rayleigh damping on the end node's six deformations (node 1 is the frame),
// and their potential.
void Builder::elastic_forces(const BeamTerms& t, const std::array<int, 6>& idx, const std::string& tag) {
  ex Vel = 0;
  for (int i = 0; i < 6; ++i) {
    ex elastic = 0, damping = 0;
    for (int m = 0; m < 6; ++m) {
      elastic += t.Kb[6 + i][6 + m] * eq_.q[idx[m]];
      damping += (t.alpha * t.Mb[6 + i][6 + m] + t.beta * t.Kb[6 + i][6 + m]) * eq_.qd[idx[m]];
    }
    const ex el = g_.define(elastic, "elastic_" + tag + "_" + std::to_string(i));
    Vel += eq_.q[idx[i]] * el / 2;
    force_[idx[i]] -= el + damping;
  }
  potential_ += Vel;
}

// Weight: the element's mass at its mean deformed position (consistent with the shape
// functions), in the root node's axes.
Vec3 Builder::mean_position(const BeamTerms& t, const std::array<int, 6>& idx) const {
  const ex Le = t.sec.L;
  return {Le / 2 + eq_.q[idx[0]] / 2, eq_.q[idx[1]] / 2 - Le * eq_.q[idx[5]] / 12,
          eq_.q[idx[2]] / 2 + Le * eq_.q[idx[4]] / 12};
}

// The weight's potential, added to the potential energy (zero without gravity).
ex Builder::weight_potential(const BeamTerms& t, const FrameKinematics& root, const Vec3& mean, const std::string& tag) {
  const Vec3 xG = point_in_ground(root, mean, "xG_" + tag);
  const ex Vg = g_.define(-t.sec.rho * t.sec.A * t.sec.L * dot(gravity_, xG), "weight_potential_" + tag);
  potential_ += Vg;
  return Vg;
}

// A spring-damper's force on its first point in ground axes (the second point gets the
// opposite), and its potential.
Vec3 Builder::spring_damper_force(const EffortSpec& e, const std::string& tag, Vec3& delta) {
  const FrameKinematics& k1 = frame(e.frame, e.line, "spring_damper");
  const FrameKinematics& k2 = frame(e.other, e.line, "spring_damper");
  const Vec3 x1 = point_in_ground(k1, vec(e.point, "spring_damper point"), "x1_" + tag);
  const Vec3 x2 = point_in_ground(k2, vec(e.other_point, "spring_damper other_point"), "x2_" + tag);
  const ex k = parse(e.stiffness, "spring_damper stiffness");
  const ex c = parse(e.damping, "spring_damper damping");
  for (int i = 0; i < 3; ++i) delta[i] = g_.define(x1[i] - x2[i], "delta_" + tag + "_" + axis_name[i]);
  Vec3 F;
  if (e.has_direction) {
    const Vec3 dir = vec(e.direction, "spring_damper direction");
    const ex s = g_.define(dot(dir, delta) - parse(e.rest_length, "rest_length"), "stretch_" + tag);
    const ex sdot = g_.define(g_.time_derivative(s), "stretch_" + tag + "_dot");
    const ex tension = g_.define(-(k * s + c * sdot), "spring_force_" + tag);
    for (int i = 0; i < 3; ++i) F[i] = tension * dir[i];
    potential_ += k * s * s / 2;
  } else {
    const Vec3 ddot = time_derivative(delta, "delta_" + tag + "_dot");
    for (int i = 0; i < 3; ++i)
      F[i] = g_.define(-(k * delta[i] + c * ddot[i]), "spring_force_" + tag + "_" + axis_name[i]);
    potential_ += k * dot(delta, delta) / 2;
  }
  return F;
}

int Builder::coordinate_index(const std::string& name, int line, const std::string& who) const {
  const int i = coordinate_position(name);
  if (i < 0) fail(line, who + " names coordinate '" + name + "', which is not defined");
  return i;
}

const BodySpec* Builder::body(const std::string& name, int line, const std::string& who) const {
  for (const auto& b : spec_.bodies)
    if (b.name == name) return &b;
  fail(line, who + " names body '" + name + "', which is not defined");
}

// Each coordinate's armature (rotor inertia reflected to it): on M's diagonal and in the kinetic
// energy; zero (the default) adds nothing to the generated code.
std::vector<ex> Builder::armatures() {
  std::vector<ex> a;
  for (const auto& c : spec_.coordinates) a.push_back(parse(c.armature, "coordinate '" + c.name + "' armature"));
  return a;
}

void Builder::finish() {
  const int n = eq_.n;
  const std::vector<ex> armature = armatures();
  for (int j = 0; j < n; ++j)
    if (!armature[size_t(j)].is_zero()) {
      mass_[size_t(j + n * j)] += armature[size_t(j)];
      kinetic_ += armature[size_t(j)] * eq_.qd[size_t(j)] * eq_.qd[size_t(j)] / 2;
    }
  eq_.mass_matrix.assign(n * n, ex(0));
  eq_.forces.assign(n, ex(0));
  for (int j = 0; j < n; ++j) {
    for (int l = j; l < n; ++l) {
      ex mjl = g_.define(mass_[j + n * l], "M_" + std::to_string(j) + "_" + std::to_string(l));
      eq_.mass_matrix[j + n * l] = mjl;
      eq_.mass_matrix[l + n * j] = mjl;
    }
    eq_.forces[j] = g_.define(force_[j], "f_" + std::to_string(j));
  }
  eq_.kinetic_energy = g_.define(kinetic_, "kinetic_energy");
  eq_.potential_energy = g_.define(potential_, "potential_energy");

  const int nu = static_cast<int>(eq_.u.size());
  eq_.dforces_dq.assign(n * n, ex(0));
  eq_.dforces_dqd.assign(n * n, ex(0));
  eq_.dMqdd_dq.assign(n * n, ex(0));
  eq_.dforces_du.assign(n * nu, ex(0));
  for (int j = 0; j < n; ++j) {
    ex mqdd = 0;
    for (int l = 0; l < n && !eq_.difference_jacobians; ++l) mqdd += eq_.mass_matrix[j + n * l] * eq_.qdd[l];
    if (eq_.tangent_jacobians) {
      eq_.tangent_forces.push_back(g_.define(g_.directional_derivative(eq_.forces[j]), "tan_f_" + std::to_string(j)));
      eq_.tangent_Mqdd.push_back(g_.define(g_.directional_derivative(mqdd), "tan_Mqdd_" + std::to_string(j)));
    }
    for (int k = 0; k < n && !eq_.tangent_jacobians && !eq_.difference_jacobians; ++k) {
      const std::string dj = std::to_string(j) + "_d" + spec_.coordinates[k].name;
      eq_.dforces_dq[j + n * k] = g_.define(g_.derivative(eq_.forces[j], eq_.q[k]), "df_" + dj);
      eq_.dforces_dqd[j + n * k] = g_.define(g_.derivative(eq_.forces[j], eq_.qd[k]), "df_" + dj + "_dot");
      eq_.dMqdd_dq[j + n * k] = g_.define(g_.derivative(mqdd, eq_.q[k]), "dMqdd_" + dj);
    }
    for (int m = 0; m < nu; ++m)
      eq_.dforces_du[j + n * m] =
          g_.define(g_.derivative(eq_.forces[j], eq_.u[m]), "df_" + std::to_string(j) + "_d" + spec_.inputs[m].text);
  }

  for (const auto& o : spec_.outputs) {
    const FrameKinematics& k = frame(o.text, o.line, "output");
    OutputFrame out;
    out.name = o.text;
    for (int i = 0; i < 3; ++i) {
      out.position[i] = k.p[i];
      for (int j = 0; j < 3; ++j) out.rotation[i + 3 * j] = k.R[i][j];
    }
    out.velocity = time_derivative(k.p, "v_" + o.text);
    for (int i = 0; i < 3; ++i)
      out.angular_velocity[i] =
          g_.define(k.R[i][0] * k.w[0] + k.R[i][1] * k.w[1] + k.R[i][2] * k.w[2], "omega_" + o.text + "_" + axis_name[i]);
    const std::vector<Vec3> d = partials(k.p, "p_" + o.text);
    const std::vector<Vec3> th = angular_partials(k.w, "w_" + o.text);
    out.jacobian.assign(6 * n, ex(0));
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < 3; ++i) {
        out.jacobian[i + 6 * j] = d[j][i];
        out.jacobian[3 + i + 6 * j] = g_.define(k.R[i][0] * th[j][0] + k.R[i][1] * th[j][1] + k.R[i][2] * th[j][2],
                                                "J_" + o.text + "_w" + axis_name[i] + "_d" + spec_.coordinates[j].name);
      }
    eq_.outputs.push_back(out);
  }
  std::map<std::string, int> index;
  for (const auto& name : frame_order_) {
    const FrameKinematics& k = frames_.at(name);
    FramePose f;
    f.name = name;
    const std::string& parent = parent_.at(name);
    f.parent = parent == "ground" ? -1 : index.at(parent);
    for (int i = 0; i < 3; ++i) {
      f.position[i] = k.p[i];
      for (int j = 0; j < 3; ++j) f.rotation[i + 3 * j] = k.R[i][j];
    }
    if (auto it = beam_rest_length_.find(name); it != beam_rest_length_.end()) f.rest_length = it->second;
    index[name] = static_cast<int>(eq_.frames.size());
    eq_.frames.push_back(f);
  }
}

}  // namespace detail

void build_equations(const ModelSpec& spec, Equations& eq, Formulation formulation, JacobianMethod jacobians) {
  eq.spec = spec;
  detail::Builder(eq.spec, eq, formulation, jacobians).run();
}

}  // namespace robomill::gen
