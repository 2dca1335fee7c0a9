#pragma once
// What a parameter check of a model (robomill/model_abi.h, ROBOMILL_CHECK_...) asks of its values.
// Header-only: the generator checks a model file's defaults with it, the runtime the values a run
// uses.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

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

// The principal moments of a symmetric 3x3 tensor (xx yy zz xy xz yz), largest first (the
// closed-form eigenvalues of a symmetric 3x3 matrix, by the trigonometric method).
inline void principal_moments(const double* v, double* moments) {
  const double a = v[0], b = v[1], c = v[2], xy = v[3], xz = v[4], yz = v[5];
  const double off = xy * xy + xz * xz + yz * yz;
  const double q = (a + b + c) / 3;
  const double p2 = (a - q) * (a - q) + (b - q) * (b - q) + (c - q) * (c - q) + 2 * off;
  if (p2 <= 1e-300) {
    moments[0] = moments[1] = moments[2] = q;
    return;
  }
  const double p = std::sqrt(p2 / 6);
  const double A = (a - q) / p, B = (b - q) / p, C = (c - q) / p, X = xy / p, Y = xz / p, Z = yz / p;
  const double r = (A * (B * C - Z * Z) - X * (X * C - Z * Y) + Y * (X * Z - B * Y)) / 2;
  const double phi = std::acos(std::fmax(-1.0, std::fmin(1.0, r))) / 3;
  moments[0] = q + 2 * p * std::cos(phi);
  moments[2] = q + 2 * p * std::cos(phi + 2.0943951023931957);  // + 2 pi / 3
  moments[1] = 3 * q - moments[0] - moments[2];
}

// How far a principal moment may pass the bounds of a real mass distribution, relative to the
// trace: URDF and CAD inertias are printed to about 6 digits, and a thin rod or a flat disc sits
// exactly on the triangle inequality's bound.
constexpr double inertia_tolerance = 1e-6;

// Empty if `v` (check_value_count(kind) values) is acceptable, else what is wrong ("must be
// positive"). `at_defaults` holds the values at the model's default parameters (the sign of a
// denominator). A ROBOMILL_CHECK_DIRECTION violation is a warning, not an error.
inline bool check_is_warning(int kind) { return kind == ROBOMILL_CHECK_DIRECTION; }

inline std::string check_violation(int kind, const double* v, const double* at_defaults) {
  for (int i = 0; i < check_value_count(kind); ++i)
    if (!std::isfinite(v[i])) return "must be a finite number";
  switch (kind) {
    case ROBOMILL_CHECK_POSITIVE:
      return v[0] > 0 ? "" : "must be positive";
    case ROBOMILL_CHECK_INERTIA: {
      // A central inertia of a real mass distribution: principal moments >= 0 and each at most the
      // sum of the other two (I1 + I2 - I3 = 2 sum m z^2 >= 0). All zeros: a point mass; one zero
      // and two equal: a thin rod. M's positive definiteness is checked as a whole elsewhere.
      double m[3];
      principal_moments(v, m);
      const double tol = inertia_tolerance * (std::abs(m[0]) + std::abs(m[1]) + std::abs(m[2]));
      char buf[400];
      if (m[2] < -tol) {
        std::snprintf(buf, sizeof buf, "has a negative principal moment %.6g: it must be positive definite, or semidefinite (a point mass, a thin rod)", m[2]);
        return buf;
      }
      if (m[0] > m[1] + m[2] + tol) {
        std::snprintf(buf, sizeof buf,
                      "violates the triangle inequality: principal moment %.6g > %.6g + %.6g, which no mass distribution has "
                      "(a rotor's inertia about its axis alone is a coordinate's armature)",
                      m[0], m[1], m[2]);
        return buf;
      }
      return "";
    }
    case ROBOMILL_CHECK_NONZERO:
      if (v[0] == 0) return "must not be zero (it divides)";
      if ((v[0] > 0) != (at_defaults[0] > 0))
        return std::string("must stay ") + (at_defaults[0] > 0 ? "positive" : "negative") +
               " as at the model's defaults (it divides: a change of sign passes through a pole)";
      return "";
    case ROBOMILL_CHECK_NONNEGATIVE:  // a mass, an armature, a stiffness, a damping
      return v[0] >= 0 ? "" : "must not be negative";
    case ROBOMILL_CHECK_GAIN:
      if (v[0] == 0) return "must not be zero (the input would drive nothing: a motor constant or gear ratio of 0?)";
      if ((v[0] > 0) != (at_defaults[0] > 0))
        return std::string("must stay ") + (at_defaults[0] > 0 ? "positive" : "negative") + " as at the model's defaults";
      return "";
    case ROBOMILL_CHECK_SIGN:  // a term of a damping or a stiffness: 0 is an idealization, the other sign an energy source
      if (v[0] == 0 || at_defaults[0] == 0 || (v[0] > 0) == (at_defaults[0] > 0)) return "";
      return std::string("is ") + (v[0] > 0 ? "positive" : "negative") + ", " + (at_defaults[0] > 0 ? "positive" : "negative") +
             " at the model's defaults: a damping or a stiffness of the wrong sign (an energy source)";
    case ROBOMILL_CHECK_DIRECTION:  // a length given with the wrong sign turns the chain the other way
      if (at_defaults[0] == 0 || v[0] == 0 || (v[0] > 0) == (at_defaults[0] > 0)) return "";
      return std::string("is ") + (v[0] > 0 ? "positive" : "negative") + ", " + (at_defaults[0] > 0 ? "positive" : "negative") +
             " at the model's defaults (legal: the frame is displaced the other way; a length of the wrong sign?)";
  }
  return "";
}

// The first coordinate whose column of the mass matrix M (n x n, column-major) adds nothing to
// the earlier ones (Cholesky's pivot at most 1e-10 of its diagonal entry, or a diagonal entry at
// most 1e-14 of the largest): -1 if M is positive definite. `zero_diagonal` says whether that
// coordinate moves no inertia at all. Allocates (a check before a run, not the hot loop).
inline int singular_coordinate(const double* M, int n, bool& zero_diagonal) {
  std::vector<double> L(static_cast<size_t>(n) * n, 0.0);
  double largest = 0;
  for (int j = 0; j < n; ++j) largest = std::fmax(largest, std::abs(M[j + n * j]));
  for (int j = 0; j < n; ++j) {
    const double diag = M[j + n * j];
    zero_diagonal = !(diag > 1e-14 * largest) || !(largest > 0);
    if (zero_diagonal || !std::isfinite(diag)) return j;
    double d = diag;
    for (int k = 0; k < j; ++k) d -= L[j + n * k] * L[j + n * k];
    if (!(d > 1e-10 * diag)) return j;
    const double root = std::sqrt(d);
    L[j + n * j] = root;
    for (int i = j + 1; i < n; ++i) {
      double x = M[i + n * j];
      for (int k = 0; k < j; ++k) x -= L[i + n * k] * L[j + n * k];
      L[i + n * j] = x / root;
    }
  }
  return -1;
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
