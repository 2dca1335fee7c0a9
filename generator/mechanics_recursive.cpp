// Builder, the recursive formulation (the default): Newton–Euler and composite-body passes over the
// frame tree, each beam element a body of its root node's frame, and M qdd by a pass of its own.
#include "mechanics_builder.hpp"

#include <algorithm>

namespace robomill::gen::detail {

Vec3 Builder::cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

Vec3 Builder::define3(const Vec3& x, const std::string& tag) {
  Vec3 y;
  for (int i = 0; i < 3; ++i) y[i] = g_.define(x[i], tag + "_" + axis_name[i]);
  return y;
}

Vec3 Builder::times(const Mat3& M, const Vec3& x) {
  Vec3 y;
  for (int i = 0; i < 3; ++i) y[i] = M[i][0] * x[0] + M[i][1] * x[1] + M[i][2] * x[2];
  return y;
}

Vec3 Builder::times_transposed(const Mat3& M, const Vec3& x) {
  Vec3 y;
  for (int i = 0; i < 3; ++i) y[i] = M[0][i] * x[0] + M[1][i] * x[1] + M[2][i] * x[2];
  return y;
}

Mat3 Builder::zero3() {
  Mat3 z;
  for (auto& row : z)
    for (auto& e : row) e = 0;
  return z;
}

Mat3 Builder::skew(const Vec3& c) { return {{{0, -c[2], c[1]}, {c[2], 0, -c[0]}, {-c[1], c[0], 0}}}; }

Mat3 Builder::mul(const Mat3& a, const Mat3& b) {
  Mat3 c;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
  return c;
}

Mat3 Builder::transposed(const Mat3& a) {
  Mat3 t;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) t[i][j] = a[j][i];
  return t;
}

Mat3 Builder::define33(const Mat3& a, const std::string& tag, bool symmetric) {
  Mat3 d;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      if (symmetric && j < i) {
        d[i][j] = d[j][i];
        continue;
      }
      d[i][j] = g_.define(a[i][j], tag + "_" + std::to_string(i) + std::to_string(j));
    }
  return d;
}

// Beams whose coordinates move their own element's end node only: the recursion applies.
bool Builder::recursion_applies() const {
  std::map<std::string, std::string> owner;  // beam coordinate -> its end frame
  for (const auto& b : spec_.beams)
    for (int e = 0; e < b.elements; ++e) {
      const std::string node = e + 1 == b.elements ? b.end_frame : b.name + "_node" + std::to_string(e + 2);
      for (int i = 0; i < 6; ++i)
        if (!owner.emplace(b.coordinates[6 * e + i], node).second) return false;
    }
  for (const auto& [name, chain] : chains_)
    for (const auto& el : chain)
      for (const auto& a : el.args)
        for (const auto& [c, node] : owner)
          if (node != name && a.has(table_.at(c))) return false;
  return true;
}

void Builder::build_links() {
  Link ground;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) ground.R[i][j] = i == j ? 1 : 0;
    ground.r[i] = ground.v[i] = ground.w[i] = ground.vl[i] = ground.wl[i] = 0;
    ground.g[i] = gravity_[i];
  }
  ground.has_gravity = true;
  links_["ground"] = ground;
  for (const auto& name : frame_order_) {
    Link L;
    L.parent = parent_.at(name);
    const Link& P = links_.at(L.parent);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) L.R[i][j] = i == j ? 1 : 0;
    L.r = {0, 0, 0};
    L.v = P.v;
    L.w = P.w;
    L.vl = L.wl = {0, 0, 0};
    const auto& chain = chains_.at(name);
    for (size_t s = 0; s < chain.size(); ++s) {
      const std::string tag = chain.size() == 1 || s + 1 == chain.size() ? name : name + "_" + std::to_string(s + 1);
      const Elementary& e = chain[s];
      if (e.kind == 'd') {
        const Vec3 d = {e.args[0], e.args[1], e.args[2]};
        Vec3 dd;
        for (int i = 0; i < 3; ++i) dd[i] = g_.time_derivative(d[i]);
        const Vec3 Rd = times(L.R, d);
        const Vec3 wd = cross(L.w, d), wld = cross(L.wl, d);
        Vec3 r, v, vl;
        for (int i = 0; i < 3; ++i) {
          r[i] = L.r[i] + Rd[i];
          v[i] = L.v[i] + wd[i] + dd[i];
          vl[i] = L.vl[i] + wld[i] + dd[i];
        }
        L.r = define3(r, "r_" + tag);
        L.v = define3(v, "v_" + tag);
        L.vl = define3(vl, "vrel_" + tag);
        continue;
      }
      const int a = e.kind - 'x';
      ex angle;
      const Mat3 Re = elementary_rotation(e, tag, angle);
      L.R = define33(mul(L.R, Re), "Rrel_" + tag, false);
      const ex rate = g_.time_derivative(angle);
      Vec3 w = times_transposed(Re, L.w), wl = times_transposed(Re, L.wl);
      w[a] += rate;
      wl[a] += rate;
      const Vec3 v_before = L.v, w_before = L.w;
      L.v = define3(times_transposed(Re, L.v), "v_" + tag);
      L.vl = define3(times_transposed(Re, L.vl), "vrel_" + tag);
      L.w = define3(w, "w_" + tag);
      L.wl = define3(wl, "wrel_" + tag);
      if (!rate.is_zero()) {
        rotated_derivative_rules(Re, a, rate, v_before, L.v);
        rotated_derivative_rules(Re, a, rate, w_before, L.w);
      }
    }
    for (int j = 0; j < eq_.n; ++j) {
      Vec6 s;
      bool any = false;
      for (int i = 0; i < 3; ++i) {
        s[i] = g_.define(g_.derivative(L.vl[i], eq_.qd[j]), "S_" + name + "_v" + axis_name[i] + "_d" + spec_.coordinates[j].name);
        s[3 + i] = g_.define(g_.derivative(L.wl[i], eq_.qd[j]), "S_" + name + "_w" + axis_name[i] + "_d" + spec_.coordinates[j].name);
      }
      for (const auto& x : s) any = any || !x.is_zero();
      if (any) L.S.emplace_back(j, s);
    }
    L.f = L.m = {0, 0, 0};
    L.A = L.B = L.C = zero3();
    links_[name] = L;
  }
}

// The time derivatives of y = Re' x (plus rate e_a for an angular velocity), Re the rotation by
// the angle about axis a: y' = Re' x' - rate e_a x y off the axis, since d(Re')/dt = -[rate e_a]x Re'
// and e_a x e_a = 0. Three products a component where the chain rule through cos and sin takes four
// and the derivatives of cos and sin themselves.
void Builder::rotated_derivative_rules(const Mat3& Re, int a, const ex& rate, const Vec3& x, const Vec3& y) {
  for (int i = 0; i < 3; ++i) {
    if (i == a) continue;  // y_a = x_a (+ rate): the chain rule is as cheap, and y_a may be x_a's node
    g_.set_time_derivative_rule(y[i], [this, Re, a, rate, x, y, i]() {
      ex d = 0;
      for (int k = 0; k < 3; ++k)
        if (!Re[k][i].is_zero()) d += Re[k][i] * g_.time_derivative(x[k]);
      // -(e_a x y)_i, where (e_a x y)_{a+1} = -y_{a+2} and (e_a x y)_{a+2} = y_{a+1} (indices mod 3)
      const int next = (a + 1) % 3, previous = (a + 2) % 3;
      if (i == next) d += rate * y[previous];
      if (i == previous) d -= rate * y[next];
      return d;
    });
  }
}

const Vec3& Builder::gravity_in(const std::string& name) {
  Link& L = links_.at(name);
  if (!L.has_gravity) {
    const Vec3 gp = gravity_in(L.parent);
    L.g = define3(times_transposed(L.R, gp), "g_" + name);
    L.has_gravity = true;
  }
  return L.g;
}

// A ground vector in a frame's axes, down the chain of relative rotations.
Vec3 Builder::in_frame(const std::string& name, const Vec3& x, const std::string& tag) {
  if (name == "ground") return x;
  const Link& L = links_.at(name);
  return define3(times_transposed(L.R, in_frame(L.parent, x, tag)), tag + "_in_" + name);
}

void Builder::add_force(const std::string& frame, const Vec3& point, const Vec3& F) {
  if (frame == "ground") return;
  Link& L = links_.at(frame);
  const Vec3 moment = cross(point, F);
  for (int i = 0; i < 3; ++i) {
    L.f[i] += F[i];
    L.m[i] += moment[i];
  }
}

void Builder::add_mass(int j, int l, const ex& e) { mass_[std::min(j, l) + eq_.n * std::max(j, l)] += e; }

ex Builder::dot6(const Vec6& s, const Vec3& f, const Vec3& m) {
  return s[0] * f[0] + s[1] * f[1] + s[2] * f[2] + s[3] * m[0] + s[4] * m[1] + s[5] * m[2];
}

// A wrench carried from a frame to its parent (own axes -> parent's axes, about its origin).
void Builder::to_parent(const Link& L, Vec3& f, Vec3& m, const std::string& tag) {
  const Vec3 fp = define3(times(L.R, f), tag + "_f");
  const Vec3 Rm = times(L.R, m), rf = cross(L.r, fp);
  Vec3 mp;
  for (int i = 0; i < 3; ++i) mp[i] = Rm[i] + rf[i];
  f = fp;
  m = define3(mp, tag + "_m");
}

// M entries of a wrench caused by a unit acceleration of coordinate `l` at frame `from`: its
// projections on the partial twists of `from` (own ones when `own`) and of every ancestor.
// (same_frame: pairs of `from`'s own coordinates once each; else `from` is an ancestor too).
void Builder::spread_mass(const std::string& from, int l, Vec3 f, Vec3 m, bool same_frame, const std::string& tag) {
  std::string k = from;
  bool first = true;
  int step = 0;
  while (k != "ground") {
    const Link& L = links_.at(k);
    for (const auto& [j, s] : L.S) {
      if (first && same_frame && j > l) continue;
      ex e = dot6(s, f, m);
      if (!(first && same_frame) && j == l) e = 2 * e;  // a coordinate moving two frames of one path
      add_mass(j, l, e);
    }
    if (L.parent == "ground") break;
    to_parent(L, f, m, tag + "_" + std::to_string(++step));
    first = false;
    k = L.parent;
  }
}

void Builder::recursive_bodies() {
  for (const auto& b : spec_.bodies) {
    const std::string who = "body '" + b.name + "'";
    const FrameKinematics& k = frames_.at(b.frame);
    const ex m = g_.define(parse(b.mass, who), "m_" + b.name);
    ex I[6];
    for (int i = 0; i < 6; ++i) I[i] = parse(b.inertia[i], who);
    const Mat3 Phi = {{{I[0], I[3], I[4]}, {I[3], I[1], I[5]}, {I[4], I[5], I[2]}}};
    const Vec3 c = vec(b.com, who + " com");
    potential_ -= m * dot(gravity_, point_in_ground(k, c, "xG_" + b.name));
    if (b.frame == "ground") continue;
    Link& L = links_.at(b.frame);
    const Vec3 vc = define3(add(L.v, cross(L.w, c)), "vG_" + b.name);
    Vec3 P, H;
    for (int i = 0; i < 3; ++i) P[i] = m * vc[i];
    P = define3(P, "p_" + b.name);
    const Vec3 Pw = times(Phi, L.w);
    H = define3(add(Pw, cross(c, P)), "h_" + b.name);
    momenta_.push_back({b.frame, P, H});
    Vec3 Pd, Hd;
    for (int i = 0; i < 3; ++i) {
      Pd[i] = g_.time_derivative(P[i]);
      Hd[i] = g_.time_derivative(H[i]);
    }
    const Vec3 Fin = add(Pd, cross(L.w, P)), Min = add(add(Hd, cross(L.w, H)), cross(L.v, P));
    const Vec3 gk = gravity_in(b.frame);
    Vec3 Fg;
    for (int i = 0; i < 3; ++i) Fg[i] = m * gk[i];
    const Vec3 Mg = cross(c, Fg);
    const Vec3 F = define3(sub(Fg, Fin), "F_" + b.name), Mm = define3(sub(Mg, Min), "T_" + b.name);
    for (int i = 0; i < 3; ++i) {
      L.f[i] += F[i];
      L.m[i] += Mm[i];
    }
    const Mat3 cx = skew(c), cxcx = mul(cx, cx);
    // B = -[m c]x from the first moment's nodes, so that its skew form stays visible (rigid_form)
    Vec3 first_moment;
    for (int i = 0; i < 3; ++i) first_moment[i] = m * c[i];
    const Mat3 hx = skew(define3(first_moment, "IB_" + b.name));
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        L.A[i][j] += g_.define(i == j ? m : ex(0), "IA_" + b.name);
        L.B[i][j] -= hx[i][j];
        L.C[i][j] += g_.define(Phi[i][j] - m * cxcx[i][j], "IC_" + b.name);
      }
    kinetic_ += m * dot(vc, vc) / 2 + dot(L.w, Pw) / 2;
  }
}

Vec3 Builder::add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }

Vec3 Builder::sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

void Builder::recursive_beams() {
  for (const auto& b : spec_.beams) {
    const std::string where = "beam '" + b.name + "'";
    const BeamTerms terms = beam_terms(b);
    const BeamSection<ex>& sec = terms.sec;
    auto times_mass = [&](const std::array<ex, 12>& x, const std::string& name) { return mass_times(terms, x, name); };
    std::string root = b.frame;
    for (int e = 0; e < b.elements; ++e) {
      const std::string node = e + 1 == b.elements ? b.end_frame : b.name + "_node" + std::to_string(e + 2);
      const std::string tag = b.name + (b.elements > 1 ? "_e" + std::to_string(e + 1) : "");
      frame(root, b.line, where);
      Link& L1 = links_.at(root);
      const Link& L2 = links_.at(node);
      const Vec3& r = L2.r;
      std::array<int, 6> idx;
      for (int i = 0; i < 6; ++i) idx[i] = coordinate_position(b.coordinates[6 * e + i]);
      // Nodal velocities in the co-rotational (root node) frame, linear in (v1, w1, element rates).
      std::array<ex, 12> w;
      const Vec3 w1r = cross(L1.w, r), rot = times(L2.R, L2.wl);
      for (int i = 0; i < 3; ++i) {
        w[i] = L1.v[i];
        w[3 + i] = L1.w[i];
        w[6 + i] = g_.define(L1.v[i] + w1r[i] + g_.time_derivative(r[i]), "wb_" + tag + "_" + std::to_string(6 + i));
        w[9 + i] = g_.define(L1.w[i] + rot[i], "wb_" + tag + "_" + std::to_string(9 + i));
      }
      // What a frame wrench is for a nodal-velocity covector y: (y0 + y6, y3 + y9 + r x y6).
      auto frame_wrench = [&](const std::array<ex, 12>& y, Vec3& f, Vec3& m) {
        const Vec3 y6 = {y[6], y[7], y[8]};
        const Vec3 ry = cross(r, y6);
        for (int i = 0; i < 3; ++i) {
          f[i] = y[i] + y[6 + i];
          m[i] = y[3 + i] + y[9 + i] + ry[i];
        }
      };
      const std::array<ex, 12> Mw = times_mass(w, "Mw_" + tag);
      ex T = 0;
      for (int k = 0; k < 12; ++k) T += w[k] * Mw[k];
      kinetic_ += T / 2;
      Vec3 P, H;
      frame_wrench(Mw, P, H);
      P = define3(P, "p_" + tag);
      H = define3(H, "h_" + tag);
      momenta_.push_back({root, P, H});
      Vec3 Pd, Hd;
      for (int i = 0; i < 3; ++i) {
        Pd[i] = g_.time_derivative(P[i]);
        Hd[i] = g_.time_derivative(H[i]);
      }
      const Vec3 Fin = define3(add(Pd, cross(L1.w, P)), "F_inertia_" + tag);
      const Vec3 Min = define3(add(add(Hd, cross(L1.w, H)), cross(L1.v, P)), "T_inertia_" + tag);
      for (int i = 0; i < 3; ++i) {
        L1.f[i] -= Fin[i];
        L1.m[i] -= Min[i];
      }
      // The element's own coordinates: Lagrange's equations with the root frame's twist held.
      std::array<std::array<ex, 12>, 6> Be;
      for (int i = 0; i < 6; ++i)
        for (int k = 0; k < 12; ++k)
          Be[i][k] = k < 6 ? ex(0) : g_.define(g_.derivative(w[k], eq_.qd[idx[i]]), "W_" + tag + "_" + std::to_string(k) + "_d" + spec_.coordinates[idx[i]].name);
      for (int i = 0; i < 6; ++i) {
        ex momentum = 0, dT = 0;
        for (int k = 6; k < 12; ++k) {
          momentum += Be[i][k] * Mw[k];
          dT += Mw[k] * g_.derivative(w[k], eq_.q[idx[i]]);
        }
        const ex pe = g_.define(momentum, "pe_" + tag + "_" + std::to_string(i));
        coordinate_momenta_.emplace_back(idx[i], pe);
        force_[idx[i]] -= g_.define(g_.time_derivative(pe) - dT, "inertia_" + tag + "_" + spec_.coordinates[idx[i]].name);
      }
      // Mass: the element's 12 x 12 block in (v1, w1, own rates) -- root composite, coupling
      // wrenches spread to the ancestors, own block.
      std::array<std::array<ex, 12>, 6> MBe;
      for (int i = 0; i < 6; ++i) MBe[i] = times_mass(Be[i], "MW_" + tag + "_d" + spec_.coordinates[idx[i]].name);
      for (int i = 0; i < 6; ++i)
        for (int m = i; m < 6; ++m) {
          ex s = 0;
          for (int k = 6; k < 12; ++k) s += Be[i][k] * MBe[m][k];
          add_mass(idx[i], idx[m], s);
        }
      for (int i = 0; i < 6; ++i) {
        Vec3 f, m;
        frame_wrench(MBe[i], f, m);
        // one statement each: the order of definition (so the generated text) must not be the
        // compiler's order of evaluating arguments
        const Vec3 md = define3(m, "MVe_" + tag + "_" + std::to_string(i) + "_m");
        const Vec3 fd = define3(f, "MVe_" + tag + "_" + std::to_string(i) + "_f");
        spread_mass(root, idx[i], fd, md, false, "MVe_" + tag + "_" + std::to_string(i));
      }
      for (int c = 0; c < 6; ++c) {
        std::array<ex, 12> col;
        for (auto& x : col) x = 0;
        if (c < 3) {
          col[c] = col[6 + c] = 1;
        } else {
          Vec3 unit = {0, 0, 0};
          unit[c - 3] = 1;
          const Vec3 ur = cross(unit, r);
          col[c] = col[9 + c - 3] = 1;
          for (int i = 0; i < 3; ++i) col[6 + i] = ur[i];
        }
        Vec3 f, m;
        frame_wrench(times_mass(col, "MV_" + tag + "_" + std::to_string(c)), f, m);
        L1.rigid_inertia = false;
        for (int i = 0; i < 3; ++i) {
          if (c < 3) {
            L1.A[i][c] += f[i];
          } else {
            L1.B[i][c - 3] += f[i];
            L1.C[i][c - 3] += m[i];
          }
        }
      }
      // Elastic forces and Rayleigh damping on the end node's six deformations (node 1 is the frame).
      elastic_forces(terms, idx, tag);
      const Vec3 mean = mean_position(terms, idx);
      if (!weight_potential(terms, frames_.at(root), mean, tag).is_zero()) {
        const ex me = g_.define(sec.rho * sec.A * sec.L, "m_" + tag);
        const Vec3 g1 = gravity_in(root);
        Vec3 W;
        for (int i = 0; i < 3; ++i) W[i] = me * g1[i];
        W = define3(W, "weight_" + tag);
        add_force(root, mean, W);
        for (int i = 0; i < 6; ++i) force_[idx[i]] += g_.derivative(dot(W, mean), eq_.q[idx[i]]);
      }
      root = node;
    }
  }
}

void Builder::recursive_efforts() {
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
        const ex tau = g_.define(parse(e.value, "torque"), "torque_" + tag);
        const Vec3 axis = vec(e.axis, "torque axis");
        Vec3 T;
        for (int i = 0; i < 3; ++i) T[i] = tau * axis[i];
        add_moment(on->frame, T);
        if (e.reaction == "ground") break;
        const std::string ka = body(e.reaction, e.line, "torque")->frame;
        if (ka == "ground") break;
        // The axis in the reaction body's axes: up the relative rotations when it is an
        // ancestor, else through the ground rotations.
        Vec3 axis_a = axis;
        std::string k = on->frame;
        while (k != ka && k != "ground") {
          axis_a = define3(times(links_.at(k).R, axis_a), "axis_" + tag + "_in_" + links_.at(k).parent);
          k = links_.at(k).parent;
        }
        if (k != ka) {
          const FrameKinematics& kb = frames_.at(on->frame);
          const FrameKinematics& kk = frames_.at(ka);
          axis_a = define3(times_transposed(kk.R, times(kb.R, axis)), "axis_reaction_" + tag);
        }
        for (int i = 0; i < 3; ++i) T[i] = -tau * axis_a[i];
        add_moment(ka, T);
        break;
      }
      case EffortSpec::point_force: {
        frame(e.frame, e.line, "point_force");
        if (e.frame == "ground") break;
        add_force(e.frame, vec(e.point, "point_force point"), in_frame(e.frame, vec(e.force, "point_force force"), "F_" + tag));
        break;
      }
      case EffortSpec::spring_damper: {
        Vec3 delta;
        const Vec3 F = spring_damper_force(e, tag, delta);
        const Vec3 p1 = vec(e.point, "spring_damper point"), p2 = vec(e.other_point, "spring_damper other_point");
        if (e.frame != "ground") add_force(e.frame, p1, in_frame(e.frame, F, "F_" + tag));
        if (e.other != "ground") {
          const Vec3 Fo = in_frame(e.other, F, "F_" + tag);
          add_force(e.other, p2, {-Fo[0], -Fo[1], -Fo[2]});
        }
        break;
      }
    }
  }
}

void Builder::add_moment(const std::string& frame, const Vec3& T) {
  if (frame == "ground") return;
  Link& L = links_.at(frame);
  for (int i = 0; i < 3; ++i) L.m[i] += T[i];
}

// Leaves to root: wrenches projected on the partial twists (f), composite inertias carried to
// the parents, and each coordinate's unit-acceleration wrench spread to its ancestors (M).
void Builder::recursive_pass() {
  for (auto it = frame_order_.rbegin(); it != frame_order_.rend(); ++it) {
    const std::string& name = *it;
    Link& L = links_.at(name);
    L.f = define3(L.f, "wrench_" + name + "_f");
    L.m = define3(L.m, "wrench_" + name + "_m");
    L.rigid_inertia = L.rigid_inertia && rigid_form(L);
    if (L.rigid_inertia) {
      const ex a = g_.define(L.A[0][0], "Ic_" + name + "_mass");
      const Vec3 h = define3({L.B[1][2], L.B[2][0], L.B[0][1]}, "Ic_" + name + "_h");
      const Mat3 hx = skew(h);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          L.A[i][j] = i == j ? a : ex(0);
          L.B[i][j] = -hx[i][j];
        }
    } else {
      L.A = define33(L.A, "Ic_" + name + "_A", true);
      L.B = define33(L.B, "Ic_" + name + "_B", false);
    }
    L.C = define33(L.C, "Ic_" + name + "_C", true);
    for (const auto& [j, s] : L.S) force_[j] += dot6(s, L.f, L.m);
    for (const auto& [l, s] : L.S) {
      const Vec3 sv = {s[0], s[1], s[2]}, sw = {s[3], s[4], s[5]};
      const Vec3 f = define3(add(times(L.A, sv), times(L.B, sw)), "Is_" + name + "_d" + spec_.coordinates[l].name + "_f");
      const Vec3 m = define3(add(times_transposed(L.B, sv), times(L.C, sw)), "Is_" + name + "_d" + spec_.coordinates[l].name + "_m");
      spread_mass(name, l, f, m, true, "Is_" + name + "_d" + spec_.coordinates[l].name);
    }
    if (L.parent == "ground") continue;
    Link& P = links_.at(L.parent);
    Vec3 f = L.f, m = L.m;
    to_parent(L, f, m, "wrench_" + name + "_to_parent");
    for (int i = 0; i < 3; ++i) {
      P.f[i] += f[i];
      P.m[i] += m[i];
    }
    if (L.rigid_inertia) {
      carry_rigid_inertia(name, L, P);
      continue;
    }
    P.rigid_inertia = false;
    const Mat3 Rt = transposed(L.R);
    const Mat3 A1 = define33(mul(mul(L.R, L.A), Rt), "Ip_" + name + "_A", true);
    const Mat3 B1 = define33(mul(mul(L.R, L.B), Rt), "Ip_" + name + "_B", false);
    const Mat3 C1 = define33(mul(mul(L.R, L.C), Rt), "Ip_" + name + "_C", true);
    const Mat3 rx = skew(L.r);
    const Mat3 Arx = mul(A1, rx), rxB = mul(rx, B1), rxArx = mul(rx, Arx);
    // C gets C' + [r]x B' - B'' [r]x - [r]x A' [r]x, and B'' [r]x = -([r]x B')'.
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        P.A[i][j] += A1[i][j];
        P.B[i][j] += B1[i][j] - Arx[i][j];
        P.C[i][j] += C1[i][j] + rxB[i][j] + rxB[j][i] - rxArx[i][j];
      }
  }
}

// Whether a composite inertia has the rigid form A = a 1, B = -[h]x (checked on the expressions,
// so a beam's or an unusual contribution falls back to the general 3 x 3 blocks).
bool Builder::rigid_form(const Link& L) const {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      if (i != j && !L.A[i][j].is_zero()) return false;
      if (!(L.B[i][j] + L.B[j][i]).expand().is_zero()) return false;
    }
  return (L.A[0][0] - L.A[1][1]).expand().is_zero() && (L.A[0][0] - L.A[2][2]).expand().is_zero();
}

// A rigid composite inertia (a, h, C) carried to the parent's axes and origin: R [h]x R' = [R h]x
// and R (a 1) R' = a 1 (R a rotation), so only C needs the congruence R C R'; with g = R h,
//   h_parent = g + a r,  C_parent = R C R' - (g r' + r g') + 2 (r.g) 1 - a (r r' - (r.r) 1),
// what the general blocks give (the A and B products are the round-off of R R' = 1) at about half
// the operations.
void Builder::carry_rigid_inertia(const std::string& name, Link& L, Link& P) {
  const Mat3& R = L.R;
  const Vec3& r = L.r;
  const ex a = L.A[0][0];
  const Vec3 h = {L.B[1][2], L.B[2][0], L.B[0][1]};
  const Vec3 g = define3(times(R, h), "Ip_" + name + "_h");
  Mat3 RC;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      RC[i][j] = g_.define(R[i][0] * L.C[0][j] + R[i][1] * L.C[1][j] + R[i][2] * L.C[2][j],
                           "Ip_" + name + "_RC_" + std::to_string(i) + std::to_string(j));
  Mat3 C1;
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) {
      C1[i][j] = g_.define(RC[i][0] * R[j][0] + RC[i][1] * R[j][1] + RC[i][2] * R[j][2],
                           "Ip_" + name + "_C_" + std::to_string(i) + std::to_string(j));
      C1[j][i] = C1[i][j];
    }
  const ex rg = dot(r, g), rr = dot(r, r);
  Vec3 hp;
  for (int i = 0; i < 3; ++i) hp[i] = g[i] + a * r[i];
  const Mat3 hpx = skew(hp);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      P.A[i][j] += i == j ? a : ex(0);
      P.B[i][j] -= hpx[i][j];
      ex c = C1[i][j] - (g[i] * r[j] + r[i] * g[j]) - a * r[i] * r[j];
      if (i == j) c += 2 * rg + a * rr;
      P.C[i][j] += c;
    }
}

void Builder::recursive() {
  mass_.assign(eq_.n * eq_.n, ex(0));
  force_.assign(eq_.n, ex(0));
  kinetic_ = 0;
  potential_ = 0;
  gravity_ = vec(spec_.gravity, "gravity");
  build_links();
  recursive_bodies();
  recursive_beams();
  recursive_efforts();
  recursive_pass();
}

// M qdd without M (for the Newton residual M qdd - f): what the accelerations add to the rate of
// change of every momentum of the recursive pass, carried leaves to root as wrenches and
// projected on the partial twists, as f is (Newton-Euler with the accelerations alone: linear in
// the frames, where M is coordinates x depth). The body-by-body formulation has no such pass:
// left empty there, and the runtime multiplies M by qdd.
void Builder::mass_times_acceleration() {
  const int n = eq_.n;
  std::vector<ex> mqdd(size_t(n), ex(0));
  if (momenta_.empty() && coordinate_momenta_.empty()) return;
  const std::vector<ex> armature = armatures();
  for (int j = 0; j < n; ++j) mqdd[size_t(j)] += armature[size_t(j)] * eq_.qdd[size_t(j)];
  std::map<std::string, std::pair<Vec3, Vec3>> wrench;  // per frame, in its axes, about its origin
  for (const auto& m : momenta_) {
    auto& w = wrench.try_emplace(m.frame, Vec3{0, 0, 0}, Vec3{0, 0, 0}).first->second;
    for (int i = 0; i < 3; ++i) {
      w.first[i] += g_.acceleration_part(m.linear[i]);
      w.second[i] += g_.acceleration_part(m.angular[i]);
    }
  }
  for (const auto& [j, pe] : coordinate_momenta_) mqdd[size_t(j)] += g_.acceleration_part(pe);
  for (auto it = frame_order_.rbegin(); it != frame_order_.rend(); ++it) {
    const std::string& name = *it;
    const Link& L = links_.at(name);
    auto found = wrench.find(name);
    if (found == wrench.end()) continue;  // no momentum at or below this frame
    Vec3 f = define3(found->second.first, "Mqdd_wrench_" + name + "_f");
    Vec3 m = define3(found->second.second, "Mqdd_wrench_" + name + "_m");
    for (const auto& [j, s] : L.S) mqdd[size_t(j)] += dot6(s, f, m);
    if (L.parent == "ground") continue;
    to_parent(L, f, m, "Mqdd_wrench_" + name + "_to_parent");
    auto& p = wrench.try_emplace(L.parent, Vec3{0, 0, 0}, Vec3{0, 0, 0}).first->second;
    for (int i = 0; i < 3; ++i) {
      p.first[i] += f[i];
      p.second[i] += m[i];
    }
  }
  eq_.mass_times_acceleration.resize(size_t(n));
  for (int j = 0; j < n; ++j) eq_.mass_times_acceleration[size_t(j)] = g_.define(mqdd[size_t(j)], "Mqdd_" + std::to_string(j));
}

}  // namespace robomill::gen::detail
