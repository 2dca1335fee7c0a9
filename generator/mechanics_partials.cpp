// Builder, the body-partials formulation (the reference, --formulation body-partials): d'Alembert's
// principle body by body with every body's partial velocities for all coordinates, the
// co-rotational beams by Lagrange's equations (seed Eq. 2), and the efforts projected on the
// partials of their points.
#include "mechanics_builder.hpp"

namespace robomill::gen::detail {

void Builder::bodies() {
  mass_.assign(eq_.n * eq_.n, ex(0));
  force_.assign(eq_.n, ex(0));
  kinetic_ = 0;
  potential_ = 0;
  gravity_ = vec(spec_.gravity, "gravity");
  for (const auto& b : spec_.bodies) {
    const std::string who = "body '" + b.name + "'";
    const FrameKinematics& k = frames_.at(b.frame);
    const ex m = g_.define(parse(b.mass, who), "m_" + b.name);
    ex I[6];
    for (int i = 0; i < 6; ++i) I[i] = parse(b.inertia[i], who);
    const Mat3 Phi = {{{I[0], I[3], I[4]}, {I[3], I[1], I[5]}, {I[4], I[5], I[2]}}};
    const Vec3 com = vec(b.com, who + " com");
    const Vec3 xG = point_in_ground(k, com, "xG_" + b.name);
    const std::vector<Vec3> d = partials(xG, "xG_" + b.name);
    const Vec3 v = time_derivative(xG, "vG_" + b.name);
    const Vec3 a_bias = time_derivative(v, "aG_bias_" + b.name);
    const std::vector<Vec3> th = angular_partials(k.w, "w_" + b.name);
    const Vec3 wdot_bias = time_derivative(k.w, "wdot_bias_" + b.name);
    Vec3 Phi_w, F_eff, M_eff;
    for (int i = 0; i < 3; ++i)
      Phi_w[i] = g_.define(Phi[i][0] * k.w[0] + Phi[i][1] * k.w[1] + Phi[i][2] * k.w[2],
                           "H_" + b.name + "_" + axis_name[i]);
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3, l = (i + 2) % 3;
      F_eff[i] = g_.define(m * (gravity_[i] - a_bias[i]), "F_" + b.name + "_" + axis_name[i]);
      M_eff[i] = g_.define(-(Phi[i][0] * wdot_bias[0] + Phi[i][1] * wdot_bias[1] +
                             Phi[i][2] * wdot_bias[2]) -
                               (k.w[j] * Phi_w[l] - k.w[l] * Phi_w[j]),
                           "T_" + b.name + "_" + axis_name[i]);
    }
    std::vector<Vec3> Phi_th(eq_.n);
    for (int j = 0; j < eq_.n; ++j)
      for (int i = 0; i < 3; ++i)
        Phi_th[j][i] = g_.define(Phi[i][0] * th[j][0] + Phi[i][1] * th[j][1] + Phi[i][2] * th[j][2],
                                 "Hth_" + b.name + "_" + axis_name[i] + "_d" + spec_.coordinates[j].name);
    for (int j = 0; j < eq_.n; ++j) {
      force_[j] += dot(d[j], F_eff) + dot(th[j], M_eff);
      for (int l = j; l < eq_.n; ++l) mass_[j + eq_.n * l] += m * dot(d[j], d[l]) + dot(th[j], Phi_th[l]);
    }
    kinetic_ += m * dot(v, v) / 2 + dot(k.w, Phi_w) / 2;
    potential_ -= m * dot(gravity_, xG);
  }
}

// Co-rotational beams (seed Eq. 2): T = 1/2 w' Mb w with w the nodal velocities projected in the
// co-rotational frame; Lagrange's equations of that T, including the terms from the moving
// projection frame, plus the elastic forces of the end-node deformations.
void Builder::beams() {
  for (const auto& b : spec_.beams) {
    const std::string where = "beam '" + b.name + "'";
    const BeamTerms terms = beam_terms(b);
    const BeamSection<ex>& sec = terms.sec;
    std::string root = b.frame;
    for (int e = 0; e < b.elements; ++e) {
      const std::string node = e + 1 == b.elements ? b.end_frame : b.name + "_node" + std::to_string(e + 2);
      const std::string tag = b.name + (b.elements > 1 ? "_e" + std::to_string(e + 1) : "");
      const FrameKinematics& kr = frame(root, b.line, where);
      const FrameKinematics& ke = frames_.at(node);
      const Vec3 v1 = time_derivative(kr.p, "v_" + root), v2 = time_derivative(ke.p, "v_" + node);
      std::array<ex, 12> w;
      for (int i = 0; i < 3; ++i) {
        w[i] = g_.define(kr.R[0][i] * v1[0] + kr.R[1][i] * v1[1] + kr.R[2][i] * v1[2], "wb_" + tag + "_" + std::to_string(i));
        w[3 + i] = kr.w[i];
        w[6 + i] = g_.define(kr.R[0][i] * v2[0] + kr.R[1][i] * v2[1] + kr.R[2][i] * v2[2], "wb_" + tag + "_" + std::to_string(6 + i));
      }
      Mat3 Rrel;  // end node axes in the co-rotational frame
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          Rrel[i][j] = g_.define(kr.R[0][i] * ke.R[0][j] + kr.R[1][i] * ke.R[1][j] + kr.R[2][i] * ke.R[2][j],
                                 "Rrel_" + tag + "_" + std::to_string(i) + std::to_string(j));
      for (int i = 0; i < 3; ++i)
        w[9 + i] = g_.define(Rrel[i][0] * ke.w[0] + Rrel[i][1] * ke.w[1] + Rrel[i][2] * ke.w[2], "wb_" + tag + "_" + std::to_string(9 + i));
      const int n = eq_.n;
      std::vector<std::array<ex, 12>> W(n);
      std::vector<char> moves(n, 0);
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < 12; ++k) {
          W[j][k] = g_.define(g_.derivative(w[k], eq_.qd[j]), "W_" + tag + "_" + std::to_string(k) + "_d" + spec_.coordinates[j].name);
          if (!W[j][k].is_zero()) moves[j] = 1;
        }
      auto times_mass = [&](const std::array<ex, 12>& x, const std::string& name) { return mass_times(terms, x, name); };
      const std::array<ex, 12> Mw = times_mass(w, "Mw_" + tag);
      std::array<ex, 12> wdot;
      for (int k = 0; k < 12; ++k) wdot[k] = g_.define(g_.time_derivative(w[k]), "wb_" + tag + "_" + std::to_string(k) + "_dot");
      const std::array<ex, 12> Mwdot = times_mass(wdot, "Mwdot_" + tag);
      std::vector<std::array<ex, 12>> MW(n);
      for (int l = 0; l < n; ++l)
        if (moves[l]) MW[l] = times_mass(W[l], "MW_" + tag + "_d" + spec_.coordinates[l].name);
      for (int j = 0; j < n; ++j) {
        if (!moves[j]) continue;
        ex fj = 0;
        for (int k = 0; k < 12; ++k) {
          if (W[j][k].is_zero() && !g_.depends_on(w[k], eq_.q[j])) continue;
          const ex gyro = g_.time_derivative(W[j][k]) - g_.derivative(w[k], eq_.q[j]);
          fj += W[j][k] * Mwdot[k] + gyro * Mw[k];
        }
        force_[j] -= g_.define(fj, "inertia_" + tag + "_" + spec_.coordinates[j].name);
        for (int l = j; l < n; ++l) {
          if (!moves[l]) continue;
          ex mjl = 0;
          for (int k = 0; k < 12; ++k) mjl += W[j][k] * MW[l][k];
          mass_[j + n * l] += mjl;
        }
      }
      ex T = 0;
      for (int k = 0; k < 12; ++k) T += w[k] * Mw[k];
      kinetic_ += T / 2;
      // Elastic forces and Rayleigh damping on the end node's six deformations (node 1 is the frame).
      std::array<int, 6> idx;
      for (int i = 0; i < 6; ++i) idx[i] = coordinate_position(b.coordinates[6 * e + i]);
      elastic_forces(terms, idx, tag);
      const Vec3 mean = mean_position(terms, idx);
      const ex Vg = weight_potential(terms, kr, mean, tag);
      if (!Vg.is_zero())
        for (int j = 0; j < n; ++j) force_[j] -= g_.derivative(Vg, eq_.q[j]);
      root = node;
    }
  }
}

void Builder::efforts() {
  int count = 0;
  for (const auto& e : spec_.efforts) {
    const std::string tag = "effort" + std::to_string(++count);
    switch (e.kind) {
      case EffortSpec::generalized_force: {
        const int j = coordinate_index(e.coordinate, e.line, "generalized_force");
        force_[j] += g_.define(parse(e.value, "generalized_force"), "Q_" + tag);
        break;
      }
      case EffortSpec::torque: {
        const BodySpec* on = body(e.body, e.line, "torque");
        const FrameKinematics& kb = frames_.at(on->frame);
        const FrameKinematics* ka = nullptr;
        if (e.reaction != "ground") ka = &frames_.at(body(e.reaction, e.line, "torque")->frame);
        const ex tau = g_.define(parse(e.value, "torque"), "torque_" + tag);
        const Vec3 axis = vec(e.axis, "torque axis");
        const std::vector<Vec3> thb = angular_partials(kb.w, "w_" + on->frame);
        // The axis in the reaction body's axes: R_a^T R_b axis.
        Vec3 axis_a;
        std::vector<Vec3> tha;
        if (ka) {
          tha = angular_partials(ka->w, "w_" + body(e.reaction, e.line, "torque")->frame);
          Vec3 axis_ground;
          for (int i = 0; i < 3; ++i)
            axis_ground[i] = g_.define(kb.R[i][0] * axis[0] + kb.R[i][1] * axis[1] + kb.R[i][2] * axis[2],
                                       "axis_" + tag + "_" + axis_name[i]);
          for (int i = 0; i < 3; ++i)
            axis_a[i] = g_.define(ka->R[0][i] * axis_ground[0] + ka->R[1][i] * axis_ground[1] +
                                      ka->R[2][i] * axis_ground[2],
                                  "axis_reaction_" + tag + "_" + axis_name[i]);
        }
        for (int j = 0; j < eq_.n; ++j) {
          ex arm = dot(axis, thb[j]);
          if (ka) arm -= dot(axis_a, tha[j]);
          force_[j] += tau * arm;
        }
        break;
      }
      case EffortSpec::point_force: {
        const FrameKinematics& k = frame(e.frame, e.line, "point_force");
        const Vec3 x = point_in_ground(k, vec(e.point, "point_force point"), "x_" + tag);
        const std::vector<Vec3> d = partials(x, "x_" + tag);
        const Vec3 F = vec(e.force, "point_force force");
        for (int j = 0; j < eq_.n; ++j) force_[j] += dot(d[j], F);
        break;
      }
      case EffortSpec::spring_damper: {
        Vec3 delta;
        const Vec3 F = spring_damper_force(e, tag, delta);
        const std::vector<Vec3> d = partials(delta, "delta_" + tag);
        for (int j = 0; j < eq_.n; ++j) force_[j] += dot(d[j], F);
        break;
      }
    }
  }
}

}  // namespace robomill::gen::detail
