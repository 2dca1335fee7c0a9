#include "integrators/cvode.hpp"

#include <algorithm>
#include <cmath>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <string>

#include "integrators/generalized_alpha.hpp"

namespace robomill {
namespace {
int rhs_callback(sunrealtype t, N_Vector y, N_Vector ydot, void* self) {
  return static_cast<Cvode*>(self)->right_hand_side(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
}
int jacobian_callback(sunrealtype t, N_Vector y, N_Vector, SUNMatrix J, void* self, N_Vector, N_Vector, N_Vector) {
  return static_cast<Cvode*>(self)->jacobian(t, N_VGetArrayPointer(y), SUNDenseMatrix_Data(J));
}
}  // namespace

Cvode::Cvode(const Model& model, const CvodeSettings& settings)
    : model_(model), data_(model), settings_(settings) {
  const int n = model.nq;
  SUNContext ctx;
  if (SUNContext_Create(nullptr, &ctx) != 0) throw std::runtime_error("cannot create a SUNDIALS context");
  context_ = ctx;
  N_Vector y = N_VNew_Serial(2 * n, ctx);
  y_ = y;
  matrix_ = SUNDenseMatrix(2 * n, 2 * n, ctx);
  solver_ = SUNLinSol_Dense(y, static_cast<SUNMatrix>(matrix_), ctx);
  memory_ = CVodeCreate(CV_BDF, ctx);
  for (auto* v : {&q_, &qd_, &qt_, &qdt_, &qdd_}) v->setZero(n);
  scratch_.setZero(2 * n);
  u_.setZero(model.nu);
  u_trial_.setZero(model.nu);
}

Cvode::~Cvode() {
  CVodeFree(&memory_);
  SUNLinSolFree(static_cast<SUNLinearSolver>(solver_));
  SUNMatDestroy(static_cast<SUNMatrix>(matrix_));
  N_VDestroy(static_cast<N_Vector>(y_));
  SUNContext ctx = static_cast<SUNContext>(context_);
  SUNContext_Free(&ctx);
}

long Cvode::steps() const {
  long n = 0;
  CVodeGetNumSteps(memory_, &n);
  return n;
}

void Cvode::initialize(double t0, const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0, const Eigen::VectorXd& u,
                       InputProvider* inputs) {
  provider_ = inputs;
  t_ = t0;
  q_ = q0;
  qd_ = qd0;
  u_ = u;
  u_trial_ = u;
  const int n = model_.nq;
  double* y = N_VGetArrayPointer(static_cast<N_Vector>(y_));
  for (int i = 0; i < n; ++i) {
    y[i] = q0[i];
    y[n + i] = qd0[i];
  }
  CVodeInit(memory_, rhs_callback, t0, static_cast<N_Vector>(y_));
  CVodeSStolerances(memory_, settings_.relative_tolerance, settings_.absolute_tolerance);
  CVodeSetUserData(memory_, this);
  CVodeSetLinearSolver(memory_, static_cast<SUNLinearSolver>(solver_), static_cast<SUNMatrix>(matrix_));
  CVodeSetJacFn(memory_, jacobian_callback);
  CVodeSetMaxNumSteps(memory_, settings_.max_steps);
}

int Cvode::right_hand_side(double t, const double* y, double* ydot) {
  const int n = model_.nq;
  qt_ = Eigen::Map<const Eigen::VectorXd>(y, n);
  qdt_ = Eigen::Map<const Eigen::VectorXd>(y + n, n);
  u_trial_ = u_;
  if (provider_) provider_->evaluate(t, qt_, qdt_, u_trial_);
  // qdd by the model's straight-line factorization of M where it has one (rigid robots)
  compute_forward_dynamics(model_, data_, t, qt_, qdt_, u_trial_);
  qdd_ = data_.acceleration;
  if (!qdd_.allFinite()) return 1;  // recoverable: CVODE retries with a smaller step
  for (int i = 0; i < n; ++i) {
    ydot[i] = qdt_[i];
    ydot[n + i] = qdd_[i];
  }
  return 0;
}

int Cvode::jacobian(double t, const double* y, double* J) {
  const int n = model_.nq;
  right_hand_side(t, y, scratch_.data());  // refreshes qdd at this state
  compute_dynamics(model_, data_, t, qt_, qdt_, u_trial_);  // and M, for the solves below
  ldlt_.compute(data_.mass_matrix);
  compute_jacobians(model_, data_, t, qt_, qdt_, qdd_, u_trial_);
  Eigen::Map<Eigen::MatrixXd> jac(J, 2 * n, 2 * n);
  jac.setZero();
  jac.block(0, n, n, n).setIdentity();
  // d(qdd)/dq = M^-1 (df/dq - d(M qdd)/dq), d(qdd)/dqd = M^-1 df/dqd
  jac.block(n, 0, n, n) = ldlt_.solve(data_.dforces_dq - data_.dMqdd_dq);
  jac.block(n, n, n, n) = ldlt_.solve(data_.dforces_dqd);
  return jac.allFinite() ? 0 : 1;
}

void Cvode::advance(double t_out) {
  // Stops on every event of the inputs (a controller sample) on the way: the provider is told the
  // state there, and the solver restarts, since the inputs may jump.
  const int n = model_.nq;
  while (t_ < t_out - 1e-12 * std::max(1.0, std::abs(t_out))) {
    const double event = provider_ ? provider_->next_event_time(t_) : 1e300;
    const double slack = 1e-12 * std::max(1.0, std::abs(t_out));
    const bool to_event = event <= t_out + slack && event > t_ + slack;
    const double t_stop = to_event ? event : t_out;
    CVodeSetStopTime(memory_, t_stop);
    double t_reached = t_;
    const int flag = CVode(memory_, t_stop, static_cast<N_Vector>(y_), &t_reached, CV_NORMAL);
    if (flag < 0) {
      throw IntegrationFailure(std::string("CVODE failed (") + CVodeGetReturnFlagName(flag) + ") between t = " +
                                   std::to_string(t_) + " s and " + std::to_string(t_stop) + " s",
                               t_);
    }
    const double* y = N_VGetArrayPointer(static_cast<N_Vector>(y_));
    t_ = t_reached;
    q_ = Eigen::Map<const Eigen::VectorXd>(y, n);
    qd_ = Eigen::Map<const Eigen::VectorXd>(y + n, n);
    if (provider_) provider_->accept(t_, q_, qd_);
    if (to_event) CVodeReInit(memory_, t_, static_cast<N_Vector>(y_));
  }
}

}  // namespace robomill
