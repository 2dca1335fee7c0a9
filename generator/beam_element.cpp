#include "beam_element.hpp"

#include <cmath>

#include "core/error.hpp"

namespace robomill::gen {
namespace {
Matrix12d to_eigen(const BeamMatrix<double>& m) {
  Matrix12d out;
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j) out(i, j) = m[i][j];
  return out;
}
void require_positive(double v, const char* what, const std::string& where) {
  // !(v > 0) also rejects NaN.
  if (!(v > 0) || !std::isfinite(v))
    throw UserError(where + ": beam " + what + " must be a positive finite number, got " +
                    std::to_string(v));
}
}  // namespace

void check_beam_section(const BeamSection<double>& s, const std::string& where) {
  require_positive(s.E, "Young's modulus E", where);
  require_positive(s.G, "shear modulus G", where);
  require_positive(s.rho, "density rho", where);
  require_positive(s.A, "area A", where);
  require_positive(s.L, "length L", where);
  require_positive(s.Iyy, "second moment Iyy", where);
  require_positive(s.Izz, "second moment Izz", where);
  require_positive(s.J, "torsion constant J", where);
}

Matrix12d beam_stiffness_matrix(const BeamSection<double>& s) {
  check_beam_section(s, "beam element");
  return to_eigen(beam_stiffness(s));
}

Matrix12d beam_mass_matrix(const BeamSection<double>& s, BendingRotaryInertia rotary) {
  check_beam_section(s, "beam element");
  return to_eigen(beam_mass(s, rotary));
}

double shear_modulus(double E, double nu) {
  if (!(nu > -1.0 && nu < 0.5))
    throw UserError("Poisson's ratio must lie in (-1, 0.5), got " + std::to_string(nu));
  return E / (2.0 * (1.0 + nu));
}

}  // namespace robomill::gen
