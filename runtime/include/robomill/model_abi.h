/* The interface between generated equations of motion and the runtime.
 *
 * A model (generated from a model file, or written by hand such as the modal tool model) is a
 * table of plain C functions over flat arrays, so that the same table can come from code
 * compiled into robomill or from a shared library built by `robomill compile`.
 *
 * Conventions: SI units; matrices are column-major (Eigen's default); `c` is the model's constant
 * block, filled once by `constants(p, c)` from the parameter values `p` (its layout belongs to the
 * model). The equations of motion are  M(q, t) qdd = f(q, qd, t, u).
 *
 * This is robomill's stable interface for models compiled outside it; every entry and the
 * versioning rule: docs/model-abi.md. The version changes with any change to the table or to the
 * meaning of an entry; abi_version stays the first field.
 */
#ifndef ROBOMILL_MODEL_ABI_H
#define ROBOMILL_MODEL_ABI_H

/* 2: dynamics_and_jacobians added at the end. 3: every frame's pose (frames) and the parameter
 * checks added at the end. 4: mass_times_acceleration added at the end. 5: forward_dynamics added at
 * the end. A library of another version is refused. */
#define ROBOMILL_ABI_VERSION 5

/* Kinds of parameter checks: what the model's structure asks of a quantity of the parameters. */
#define ROBOMILL_CHECK_POSITIVE 1    /* a beam's length, area, E, G, density, I, J: > 0 */
#define ROBOMILL_CHECK_INERTIA 2     /* a central inertia (6 values): principal moments >= 0 obeying the triangle inequality */
#define ROBOMILL_CHECK_NONZERO 3     /* a denominator: nonzero, of the sign it has at the defaults */
#define ROBOMILL_CHECK_NONNEGATIVE 4 /* a mass, an armature, a spring's stiffness or damping: >= 0 */
#define ROBOMILL_CHECK_DIRECTION 5   /* a frame's displacement: the other sign than at the defaults is legal but warned of */
#define ROBOMILL_CHECK_GAIN 6        /* an input's coefficient in an effort (Km N / Ra): nonzero, of the defaults' sign */
#define ROBOMILL_CHECK_SIGN 7        /* a term of an effort's damping or stiffness: zero or of the defaults' sign */
/* a check is a warning, not an error, for the kind DIRECTION */

#ifdef __cplusplus
extern "C" {
#endif

typedef struct robomill_model_desc {
  int abi_version;
  const char* name;
  const char* source_hash;       /* SHA-256 of the model file */
  const char* generator_version;
  int n_coordinates;
  int n_inputs;
  int n_parameters;
  int n_constants;
  int n_outputs;
  const char* const* coordinate_names;
  const double* initial_q;
  const double* initial_qd;
  const char* const* input_names;
  const char* const* parameter_names;
  const double* parameter_defaults;
  const char* const* output_names;

  /* c[n_constants] from p[n_parameters] */
  void (*constants)(const double* p, double* c);
  /* M[n*n], f[n] */
  void (*dynamics)(const double* c, double t, const double* q, const double* qd, const double* u,
                   double* M, double* f);
  /* df/dq[n*n], df/dqd[n*n], d(M qdd)/dq[n*n], df/du[n*n_inputs] */
  void (*jacobians)(const double* c, double t, const double* q, const double* qd, const double* qdd,
                    const double* u, double* dfdq, double* dfdqd, double* dMqdd_dq, double* dfdu);
  /* energy[0] kinetic, energy[1] potential (gravity, springs, elastic) */
  void (*energy)(const double* c, double t, const double* q, const double* qd, double* energy);
  /* per output frame k: position[3k..], rotation[9k..] (3x3 column-major, frame axes in ground),
   * velocity[3k..] and angular_velocity[3k..] in ground axes, jacobian[6n k..] (6 x n column-major:
   * rows vx vy vz wx wy wz = jacobian * qd + explicit time part) */
  void (*outputs)(const double* c, double t, const double* q, const double* qd, double* position,
                  double* rotation, double* velocity, double* angular_velocity, double* jacobian);
  /* Optional (NULL: call dynamics and jacobians): M, f and the Jacobians of one state together,
   * sharing the kinematics pass */
  void (*dynamics_and_jacobians)(const double* c, double t, const double* q, const double* qd,
                                 const double* qdd, const double* u, double* M, double* f,
                                 double* dfdq, double* dfdqd, double* dMqdd_dq, double* dfdu);
  /* Every frame of the model (its frames and the beams' node frames), parents before children, for
   * a replay of the motion: frame_parents[k] is the index of frame k's parent (-1: ground).
   * n_frames = 0 and frames = NULL: the model does not describe its frames (a hand-written one). */
  int n_frames;
  const char* const* frame_names;
  const int* frame_parents;
  /* per frame k: position[3k..] and rotation[9k..] (as outputs), rest_length[k]: a beam node
   * frame's element length (its undeformed offset along its parent's x axis), else 0 */
  void (*frames)(const double* c, double t, const double* q, double* position, double* rotation,
                 double* rest_length);
  /* Parameter checks (n_checks may be 0, the rest NULL): check k reads one value of
   * check_values(p, v), six for an inertia, in order; it depends on the parameters
   * check_parameters[check_parameter_offsets[k] .. check_parameter_offsets[k+1]). */
  int n_checks;
  const int* check_kinds;
  const char* const* check_descriptions; /* "body 'bob' mass (pendulum.toml:22)" */
  const int* check_parameter_offsets;    /* n_checks + 1 */
  const int* check_parameters;
  void (*check_values)(const double* p, double* values);
  /* Optional (NULL: from dynamics): Mqdd[n] = M qdd and f[n] (as dynamics gives it) without
   * forming M, for the Newton residual M qdd - f of an iteration that keeps its matrix. */
  void (*mass_times_acceleration)(const double* c, double t, const double* q, const double* qd,
                                  const double* qdd, const double* u, double* Mqdd, double* f);
  /* Optional (NULL: from dynamics and a factorization of M): qdd[n] = M^-1 f at one state, for
   * explicit uses (an explicit step, the acceleration of a state). */
  void (*forward_dynamics)(const double* c, double t, const double* q, const double* qd, const double* u,
                           double* qdd);
} robomill_model_desc;

/* A shared library built by `robomill compile` exports this one symbol. */
typedef const robomill_model_desc* (*robomill_model_entry_fn)(void);
#define ROBOMILL_MODEL_ENTRY "robomill_model_entry"

#ifdef __cplusplus
}
#endif
#endif
