#pragma once
// What a parameter check of a model (robomill/model_abi.h, ROBOMILL_CHECK_...) asks of its values.
// Header-only: the generator checks a model file's defaults with it, the runtime the values a run
// uses.
#include <cmath>
#include <cstdio>
#include <string>

#include "robomill/model_abi.h"

namespace robomill {

inline int check_value_count(int kind) { return kind == ROBOMILL_CHECK_INERTIA ? 6 : 1; }

// The largest magnitude a model parameter, or a quantity made of parameters (a mass, an inertia, a
// beam's E, a stiffness, a denominator), may have: 1e15 in SI units. The largest values a robot
// model needs stay far below it (E of steel 2.1e11 Pa, cutting coefficients up to about 1e10 and
// at most 1e12 N/m^2, contact stiffnesses about 1e10 N/m, a whole robot's mass 1e3 kg), while a
// larger one is a unit mistake and squares (m L^2, E I) that overflow or swamp the other terms of
// the mass and stiffness matrices in double precision (16 digits).
constexpr double max_parameter_magnitude = 1e15;

// Empty if no value of `v` is larger in magnitude than max_parameter_magnitude, else what is
// wrong. Always an error, also for the checks that only warn of a sign.
inline std::string check_magnitude(int kind, const double* v) {
  for (int i = 0; i < check_value_count(kind); ++i)
    if (std::abs(v[i]) > max_parameter_magnitude)
      return "is more than 1e15 in magnitude (SI units; E of steel is 2.1e11 Pa): a unit mistake?";
  return "";
}

// Empty if `v` (check_value_count(kind) values) is acceptable, else what is wrong ("must be
// positive"). `at_defaults` holds the values at the model's default parameters (the sign of a
// denominator). A ROBOMILL_CHECK_NONNEGATIVE or _DIRECTION violation is a warning, not an error.
inline bool check_is_warning(int kind) { return kind == ROBOMILL_CHECK_NONNEGATIVE || kind == ROBOMILL_CHECK_DIRECTION; }

inline std::string check_violation(int kind, const double* v, const double* at_defaults) {
  for (int i = 0; i < check_value_count(kind); ++i)
    if (!std::isfinite(v[i])) return "must be a finite number";
  switch (kind) {
    case ROBOMILL_CHECK_POSITIVE:
      return v[0] > 0 ? "" : "must be positive";
    case ROBOMILL_CHECK_INERTIA: {
      const double a = v[0], b = v[1], c = v[2], xy = v[3], xz = v[4], yz = v[5];
      if (a == 0 && b == 0 && c == 0 && xy == 0 && xz == 0 && yz == 0) return "";  // a point mass
      const double m2 = a * b - xy * xy;
      const double m3 = a * (b * c - yz * yz) - xy * (xy * c - yz * xz) + xz * (xy * yz - b * xz);
      return a > 0 && m2 > 0 && m3 > 0 ? "" : "must be positive definite (all zeros for a point mass)";
    }
    case ROBOMILL_CHECK_NONZERO:
      if (v[0] == 0) return "must not be zero (it divides)";
      if ((v[0] > 0) != (at_defaults[0] > 0))
        return std::string("must stay ") + (at_defaults[0] > 0 ? "positive" : "negative") +
               " as at the model's defaults (it divides: a change of sign passes through a pole)";
      return "";
    case ROBOMILL_CHECK_NONNEGATIVE:
      return v[0] >= 0 ? "" : "is negative (an energy source, not a dissipation or a restoring force)";
    case ROBOMILL_CHECK_DIRECTION:  // a length given with the wrong sign turns the chain the other way
      if (at_defaults[0] == 0 || v[0] == 0 || (v[0] > 0) == (at_defaults[0] > 0)) return "";
      return std::string("is ") + (v[0] > 0 ? "positive" : "negative") + ", " + (at_defaults[0] > 0 ? "positive" : "negative") +
             " at the model's defaults (legal: the frame is displaced the other way; a length of the wrong sign?)";
  }
  return "";
}

// "1.5 kg" style values for messages: the check's values, comma-separated.
inline std::string check_values_text(int kind, const double* v) {
  std::string s;
  char buf[40];
  for (int i = 0; i < check_value_count(kind); ++i) {
    std::snprintf(buf, sizeof buf, "%.6g", v[i]);
    s += (i ? ", " : "") + std::string(buf);
  }
  return check_value_count(kind) > 1 ? "[" + s + "]" : s;
}

}  // namespace robomill
