#include "integrators/generalized_alpha.hpp"


#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace robomill {
namespace {
std::string describe_state(const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  std::ostringstream out;
  out.precision(6);
  for (int i = 0; i < model.nq; ++i)
    out << (i ? ", " : "") << model.coordinate_names[i] << "=" << q[i] << " (rate " << qd[i] << ")";
  return out.str();
}
}  // namespace

GeneralizedAlpha::GeneralizedAlpha(const Model& model, const GeneralizedAlphaSettings& s)
    : model_(model), data_(model), settings_(s) {
  const double rho = s.rho_infinity;
  if (!(rho >= 0 && rho <= 1)) throw std::invalid_argument("rho_infinity must lie in [0, 1]");
  if (!(s.step > 0)) throw std::invalid_argument("the time step must be positive");
  // Chung & Hulbert (1993) optimal parameters for a given spectral radius.
  alpha_m_ = (2 * rho - 1) / (rho + 1);
  alpha_f_ = rho / (rho + 1);
  gamma_ = 0.5 - alpha_m_ + alpha_f_;
  beta_ = 0.25 * (1 - alpha_m_ + alpha_f_) * (1 - alpha_m_ + alpha_f_);
  const int n = model.nq;
  for (auto* v : {&q_, &qd_, &qdd_, &acc_, &q_new_, &qd_new_, &qdd_new_, &acc_new_, &residual_, &delta_})
    v->setZero(n);
  u_.setZero(model.nu);
  u_trial_.setZero(model.nu);
  iteration_matrix_.setZero(n, n);
  du_dq_.setZero(model.nu, n);
  du_dqd_.setZero(model.nu, n);
  lu_ = Eigen::PartialPivLU<Eigen::MatrixXd>(n);
  mass_ldlt_ = Eigen::LDLT<Eigen::MatrixXd>(n);
}

void GeneralizedAlpha::initialize(double t0, const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0,
                                  const Eigen::VectorXd& u, InputProvider* inputs) {
  provider_ = inputs;
  t_ = t0;
  q_ = q0;
  qd_ = qd0;
  u_ = u;
  start_accelerations();
  if (!qdd_.allFinite())
    throw IntegrationFailure("initial accelerations are not finite at t = " + std::to_string(t_) +
                                 " s; state: " + describe_state(model_, q_, qd_),
                             t_);
  steps_ = 0;
  iterations_ = 0;
  jacobian_evaluations_ = 0;
  matrix_valid_ = false;
}

void GeneralizedAlpha::start_accelerations() {
  u_trial_ = u_;
  if (provider_) provider_->evaluate(t_, q_, qd_, u_trial_);
  compute_dynamics(model_, data_, t_, q_, qd_, u_trial_);
  mass_ldlt_.compute(data_.mass_matrix);
  qdd_ = mass_ldlt_.solve(data_.forces);
  acc_ = qdd_;
}

void GeneralizedAlpha::step(double t_end) {
  const double event = provider_ ? provider_->next_event_time(t_) : 1e300;
  double h = std::min({settings_.step, event - t_, t_end - t_});
  if (h <= 1e-15 * std::max(1.0, std::abs(t_))) h = settings_.step;  // event already reached
  const double t_new = t_ + h;
  const bool ends_on_event = t_new >= event - 1e-12 * std::max(1.0, std::abs(event));
  if (solve_step(h)) {
    commit(t_new);
  } else {
    // Sub-steps of h / 2^level up to t_new, the level raised while one fails. Each accepted
    // sub-step is a step for the providers (the surface loses what it swept); none reaches a
    // controller sample before t_new, since h ended on the next one at most.
    const double t0 = t_;
    int level = 1;
    long done = 0;
    double failed_end = t_new;
    while (true) {
      if (level > settings_.max_halvings) {
        std::ostringstream msg;
        msg << failure_text(failed_end);
        if (settings_.max_halvings > 0)
          msg << "; the step from t = " << t0 << " s to " << t_new << " s failed, and so did its sub-steps down to "
              << h / std::pow(2.0, settings_.max_halvings) << " s (1/" << (1L << settings_.max_halvings) << " of it)";
        msg << "; last accepted state: " << describe_state(model_, q_, qd_);
        throw IntegrationFailure(msg.str(), t_);
      }
      const double hs = h / std::pow(2.0, level);
      const bool last = t_new - t_ <= hs * (1 + 1e-9);
      const double hh = last ? t_new - t_ : hs;
      if (!solve_step(hh)) {
        failed_end = t_ + hh;
        ++level;
        continue;
      }
      commit(last ? t_new : t_ + hh);
      ++done;
      if (last) break;
    }
    ++recovered_steps_;
    substeps_ += done;
  }
  // A discrete controller changes its held output here: the accelerations restart from the new
  // inputs, so the jump is not smeared over the next step (which would make the hold first order).
  if (ends_on_event) start_accelerations();
}

std::string GeneralizedAlpha::failure_text(double t_new) const {
  std::ostringstream msg;
  msg << (q_new_.allFinite() && qd_new_.allFinite() ? "Newton iteration did not converge"
                                                    : "state became NaN/Inf")
      << " in the step from t = " << t_ << " s to " << t_new << " s after " << last_iterations_
      << " iterations (residual " << residual_.lpNorm<Eigen::Infinity>() << ")";
  return msg.str();
}

void GeneralizedAlpha::commit(double t_new) {
  t_ = t_new;
  q_.swap(q_new_);
  qd_.swap(qd_new_);
  qdd_.swap(qdd_new_);
  acc_.swap(acc_new_);
  ++steps_;
  if (provider_) provider_->accept(t_, q_, qd_);
}

bool GeneralizedAlpha::solve_step(double h) {
  const double t_new = t_ + h;
  const double scale = (1 - alpha_f_) / (1 - alpha_m_);  // d(acc_new)/d(qdd_new)
  const double dq = h * h * beta_ * scale;                 // d(q_new)/d(qdd_new)
  const double dqd = h * gamma_ * scale;                   // d(qd_new)/d(qdd_new)

  bool converged = false;
  int iteration = 0;
  // With jacobian_refresh = 0 the iteration matrix of an earlier step is kept while it makes the
  // residual fall fast; when it does not, or the step fails, the step starts over with a fresh one.
  // A step that ends on an output row or a controller sample differs from the nominal step by
  // round-off; only a real change of step (over 1 %) calls for a new matrix.
  bool fresh = false;  // the matrix was computed within this step
  for (int attempt = 0; attempt < 2 && !converged; ++attempt) {
    if (attempt > 0) {
      if (fresh) break;  // a fresh matrix failed too
      matrix_valid_ = false;
      iterations_ += iteration;
    }
    qdd_new_ = qdd_;  // predictor: constant acceleration
    double previous_residual = std::numeric_limits<double>::infinity();
    for (iteration = 0; iteration < settings_.max_iterations; ++iteration) {
      acc_new_ = ((1 - alpha_f_) * qdd_new_ + alpha_f_ * qdd_ - alpha_m_ * acc_) / (1 - alpha_m_);
      q_new_ = q_ + h * qd_ + h * h * ((0.5 - beta_) * acc_ + beta_ * acc_new_);
      qd_new_ = qd_ + h * ((1 - gamma_) * acc_ + gamma_ * acc_new_);
      u_trial_ = u_;
      if (provider_) provider_->evaluate(t_new, q_new_, qd_new_, u_trial_);
      // A kept matrix needs only the residual: M qdd without M when the model can (a pass linear
      // in the frames); full Newton needs M at every iteration anyway.
      bool have_mass_matrix = true;
      if (settings_.jacobian_refresh == 0) {
        have_mass_matrix = compute_mass_times_acceleration(model_, data_, t_new, q_new_, qd_new_, qdd_new_, u_trial_);
        residual_ = data_.mass_times_acceleration;
      } else {
        compute_dynamics(model_, data_, t_new, q_new_, qd_new_, u_trial_);
        residual_.noalias() = data_.mass_matrix * qdd_new_;
      }
      const double size = residual_.lpNorm<Eigen::Infinity>() + data_.forces.lpNorm<Eigen::Infinity>();
      residual_ -= data_.forces;
      if (!residual_.allFinite()) break;
      const double r = residual_.lpNorm<Eigen::Infinity>();
      if (iteration > 0 && (r <= settings_.tolerance * size || r <= 1e-300)) {
        converged = true;
        break;
      }
      const bool refresh =
          settings_.jacobian_refresh > 0
              ? iteration % settings_.jacobian_refresh == 0
              : !matrix_valid_ || std::abs(h - matrix_step_) > 0.01 * h ||
                    (!fresh && r > settings_.kept_contraction * previous_residual);
      previous_residual = r;
      if (refresh) {
        if (!have_mass_matrix) compute_dynamics(model_, data_, t_new, q_new_, qd_new_, u_trial_);
        compute_jacobians(model_, data_, t_new, q_new_, qd_new_, qdd_new_, u_trial_);
        iteration_matrix_ = data_.mass_matrix;
        iteration_matrix_.noalias() += dq * (data_.dMqdd_dq - data_.dforces_dq);
        iteration_matrix_.noalias() -= dqd * data_.dforces_dqd;
        if (provider_ && model_.nu > 0 &&
            provider_->input_jacobians(t_new, q_new_, qd_new_, du_dq_, du_dqd_)) {
          iteration_matrix_.noalias() -= dq * (data_.dforces_du * du_dq_);
          iteration_matrix_.noalias() -= dqd * (data_.dforces_du * du_dqd_);
        }
        lu_.compute(iteration_matrix_);
        matrix_valid_ = true, matrix_step_ = h, fresh = true;
        ++jacobian_evaluations_;
      }
      delta_ = lu_.solve(residual_);
      qdd_new_ -= delta_;
      // An increment at round-off level of the accelerations, or one that moves the new positions
      // by less than 1e-13 of their size, ends the iteration too: near a static balance the net
      // force is a small difference of large ones, so the residual test alone can stall at a
      // level that no longer changes the state.
      const double increment = delta_.lpNorm<Eigen::Infinity>();
      if (increment <= 1e-14 * (qdd_new_.lpNorm<Eigen::Infinity>() + 1e-300) ||
          (iteration > 0 && dq * increment <= 1e-13 * q_new_.lpNorm<Eigen::Infinity>() &&
           dqd * increment <= 1e-13 * (qd_new_.lpNorm<Eigen::Infinity>() +
                                        q_new_.lpNorm<Eigen::Infinity>() / h))) {
        acc_new_ = ((1 - alpha_f_) * qdd_new_ + alpha_f_ * qdd_ - alpha_m_ * acc_) / (1 - alpha_m_);
        q_new_ = q_ + h * qd_ + h * h * ((0.5 - beta_) * acc_ + beta_ * acc_new_);
        qd_new_ = qd_ + h * ((1 - gamma_) * acc_ + gamma_ * acc_new_);
        converged = true;
        ++iteration;
        break;
      }
    }
    if (converged && !(q_new_.allFinite() && qd_new_.allFinite())) converged = false;
  }
  iterations_ += iteration;
  last_iterations_ = iteration;
  return converged && q_new_.allFinite() && qd_new_.allFinite();
}

}  // namespace robomill
