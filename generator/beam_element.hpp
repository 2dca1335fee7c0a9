#pragma once
// The 3D Euler–Bernoulli two-node beam element in its local frame (seed Section II.A: the flexible
// links are co-rotational beams; Appendix A gives their sections).
//
// Local frame: x along the beam from node 1 to node 2. Degrees of freedom, node 1 then node 2:
//   0 ux  1 uy  2 uz  3 θx  4 θy  5 θz  |  6 ux  7 uy  8 uz  9 θx  10 θy  11 θz
// Bending in the x-y plane (uy, θz) uses Izz and θz = +duy/dx; bending in the x-z plane (uz, θy)
// uses Iyy and θy = −duz/dx. Hence the uy–θz coupling terms are positive and the uz–θy ones
// negative (Przemieniecki, Theory of Matrix Structural Analysis, 1968, §5 and §11).
//
// Mass: the classic consistent mass (cubic Hermite shape functions for bending, linear for
// extension and twist) with the torsional rotary inertia ρ·Ip·L, Ip = Iyy + Izz. The rotary
// inertia of the cross-sections in bending (Rayleigh beam) is optional and off by default: the seed
// and the references in the field notes (one-element values 3.53273, 34.8069) use the classic
// consistent mass, and for the robot's links (slenderness L/r ≥ 3) it changes the first bending
// frequencies by well under 1 %.
//
// The templates take any scalar type T constructible from int and closed under + − * / (double,
// GiNaC::ex), so the generator gets the exact rational coefficients (13/35, 11/210, ...) symbolically.
#include <Eigen/Dense>

#include <array>
#include <string>

namespace robomill::gen {

template <class T>
struct BeamSection {
  T E;    // Young's modulus [Pa]
  T G;    // shear modulus [Pa]
  T rho;  // density [kg/m^3]
  T A;    // area [m^2]
  T L;    // length [m]
  T Iyy;  // second moment of area about local y [m^4] (bending in x-z)
  T Izz;  // second moment of area about local z [m^4] (bending in x-y)
  T J;    // torsion constant [m^4] (equal to Ip only for a circular section)
};

enum class BendingRotaryInertia { exclude, include };

// m[i][j], row i, column j; symmetric.
template <class T>
using BeamMatrix = std::array<std::array<T, 12>, 12>;

namespace beam_detail {
template <class T>
BeamMatrix<T> zero() {
  BeamMatrix<T> m;
  for (auto& row : m)
    for (auto& v : row) v = T(0);
  return m;
}
// Adds a 2x2 block (linear shape functions) on dofs a, b.
template <class T>
void add_bar(BeamMatrix<T>& m, int a, int b, const T& c, int diag, int off) {
  m[a][a] = m[a][a] + c * T(diag);
  m[b][b] = m[b][b] + c * T(diag);
  m[a][b] = m[a][b] + c * T(off);
  m[b][a] = m[b][a] + c * T(off);
}
// Adds a 4x4 bending block on dofs (w1, r1, w2, r2), written for the x-y plane convention
// (r = +dw/dx); s = −1 flips the sign of every displacement–rotation coupling for the x-z plane.
// k[i][j] are the integer coefficients, the power of L being implied by the dof kinds:
// entry (w,w) * 1, (w,r) * L, (r,r) * L^2.
template <class T>
void add_bending(BeamMatrix<T>& m, const std::array<int, 4>& dof, const T& c, const T& L,
                 const std::array<std::array<int, 4>, 4>& k, int s) {
  const bool rot[4] = {false, true, false, true};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      int coeff = k[i][j];
      T factor = c * T(coeff);
      if (rot[i] != rot[j]) factor = factor * T(s) * L;
      if (rot[i] && rot[j]) factor = factor * L * L;
      m[dof[i]][dof[j]] = m[dof[i]][dof[j]] + factor;
    }
}
constexpr std::array<int, 4> xy_dofs{1, 5, 7, 11};   // uy1, θz1, uy2, θz2
constexpr std::array<int, 4> xz_dofs{2, 4, 8, 10};   // uz1, θy1, uz2, θy2
}  // namespace beam_detail

// Stiffness: EA/L (extension), GJ/L (twist), EI/L^3 [12 6L -12 6L; ...] (bending).
template <class T>
BeamMatrix<T> beam_stiffness(const BeamSection<T>& s) {
  using namespace beam_detail;
  BeamMatrix<T> k = zero<T>();
  add_bar(k, 0, 6, s.E * s.A / s.L, 1, -1);
  add_bar(k, 3, 9, s.G * s.J / s.L, 1, -1);
  const std::array<std::array<int, 4>, 4> b{{{12, 6, -12, 6},
                                             {6, 4, -6, 2},
                                             {-12, -6, 12, -6},
                                             {6, 2, -6, 4}}};
  const T L3 = s.L * s.L * s.L;
  add_bending(k, xy_dofs, s.E * s.Izz / L3, s.L, b, +1);
  add_bending(k, xz_dofs, s.E * s.Iyy / L3, s.L, b, -1);
  return k;
}

// Consistent mass: ρAL/6 [2 1; 1 2] (extension), ρIpL/6 [2 1; 1 2] (twist),
// ρAL/420 [156 22L 54 -13L; ...] (bending) and, if asked, the bending rotary inertia
// ρI/(30L) [36 3L -36 3L; 3L 4L² -3L -L²; ...].
template <class T>
BeamMatrix<T> beam_mass(const BeamSection<T>& s,
                        BendingRotaryInertia rotary = BendingRotaryInertia::exclude) {
  using namespace beam_detail;
  BeamMatrix<T> m = zero<T>();
  const T mass = s.rho * s.A * s.L;
  add_bar(m, 0, 6, mass / T(6), 2, 1);
  add_bar(m, 3, 9, s.rho * (s.Iyy + s.Izz) * s.L / T(6), 2, 1);
  const std::array<std::array<int, 4>, 4> b{{{156, 22, 54, -13},
                                             {22, 4, 13, -3},
                                             {54, 13, 156, -22},
                                             {-13, -3, -22, 4}}};
  add_bending(m, xy_dofs, mass / T(420), s.L, b, +1);
  add_bending(m, xz_dofs, mass / T(420), s.L, b, -1);
  if (rotary == BendingRotaryInertia::include) {
    const std::array<std::array<int, 4>, 4> r{{{36, 3, -36, 3},
                                               {3, 4, -3, -1},
                                               {-36, -3, 36, -3},
                                               {3, -1, -3, 4}}};
    add_bending(m, xy_dofs, s.rho * s.Izz / (T(30) * s.L), s.L, r, +1);
    add_bending(m, xz_dofs, s.rho * s.Iyy / (T(30) * s.L), s.L, r, -1);
  }
  return m;
}

// Numerical versions. They check the section first (UserError naming `where`).
using Matrix12d = Eigen::Matrix<double, 12, 12>;
void check_beam_section(const BeamSection<double>& s, const std::string& where);
Matrix12d beam_stiffness_matrix(const BeamSection<double>& s);
Matrix12d beam_mass_matrix(const BeamSection<double>& s,
                           BendingRotaryInertia rotary = BendingRotaryInertia::exclude);

// G = E / (2 (1 + ν)) for an isotropic material; UserError unless −1 < ν < 0.5.
double shear_modulus(double E, double nu);

}  // namespace robomill::gen
