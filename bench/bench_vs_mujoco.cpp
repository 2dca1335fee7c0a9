// robomill's generated equations of motion against MuJoCo (Debian's libmujoco-dev) on the same
// robots: the rigid 3R arm (models/planar3r_rigid.toml, tests/data/mjcf/planar3r_rigid.xml) and the
// 7-DOF KUKA iiwa (rbd-benchmarks' simplified URDF imported into tests/models/iiwa_simplified.toml,
// tests/data/mjcf/iiwa_simplified.xml). Run a Release build: build/bench_vs_mujoco
//
// First, at every one of the 65,536 random states, M, the bias forces f and qdd (and the inverse
// dynamics) of the two must agree to 1e-12 relative (to the largest entry); if they do not, no
// ratio is printed and the exit code is 1. Then each pair of kernels runs alternately, 7 rounds of
// all the states each in chunks of 2048 states, and the best chunk of each is reported (the machine
// is shared: the best chunk is the least disturbed one):
//   qdd:     robomill compute_forward_dynamics (the generated straight-line L D L^T of M) vs  mj_forward
//   M + f:   robomill compute_dynamics                                 vs  mj_fwdPosition + mj_fwdVelocity
//   inverse: robomill M qdd - f (compute_mass_times_acceleration)      vs  mj_kinematics, mj_comPos, mj_comVel, mj_rne
#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>

#include "core/model.hpp"
#include "core/registry.hpp"
#include "loader.hpp"

using namespace robomill;

namespace {
constexpr int kStates = 65536;
constexpr int kRounds = 7;
constexpr int kChunk = 2048;
constexpr double kTolerance = 1e-12;

struct Robot {
  std::string label;
  Model model;
  mjModel* m = nullptr;
  Eigen::MatrixXd q, qd, qdd;  // nq x kStates
};

double relative_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), 1e-300);
}

// The worst relative disagreement of M, f, qdd and the inverse dynamics over all states.
bool check_agreement(Robot& r) {
  const int n = r.model.nq;
  Data data(r.model);
  mjData* d = mj_makeData(r.m);
  Eigen::VectorXd q(n), qd(n), qdd(n), u = Eigen::VectorXd::Zero(r.model.nu);
  Eigen::MatrixXd mj_mass(n, n);
  double worst[4] = {0, 0, 0, 0};
  for (int k = 0; k < kStates; ++k) {
    q = r.q.col(k);
    qd = r.qd.col(k);
    qdd = r.qdd.col(k);
    compute_forward_dynamics(r.model, data, 0.0, q, qd, u);
    const Eigen::VectorXd acceleration = data.acceleration;
    compute_dynamics(r.model, data, 0.0, q, qd, u);
    const Eigen::MatrixXd mass = data.mass_matrix;
    const Eigen::VectorXd forces = data.forces;
    compute_mass_times_acceleration(r.model, data, 0.0, q, qd, qdd, u);
    const Eigen::VectorXd inverse = data.mass_times_acceleration - data.forces;

    std::copy(q.data(), q.data() + n, d->qpos);
    std::copy(qd.data(), qd.data() + n, d->qvel);
    mj_forward(r.m, d);
    mj_fullM(r.m, mj_mass.data(), d->qM);  // symmetric: row- or column-major alike
    const Eigen::VectorXd mj_forces = -Eigen::Map<Eigen::VectorXd>(d->qfrc_bias, n);
    const Eigen::VectorXd mj_acceleration = Eigen::Map<Eigen::VectorXd>(d->qacc, n);
    std::copy(qdd.data(), qdd.data() + n, d->qacc);
    Eigen::VectorXd mj_inverse(n);
    mj_rne(r.m, d, 1, mj_inverse.data());

    worst[0] = std::max(worst[0], relative_error(mass, mj_mass));
    worst[1] = std::max(worst[1], relative_error(forces, mj_forces));
    worst[2] = std::max(worst[2], relative_error(acceleration, mj_acceleration));
    worst[3] = std::max(worst[3], relative_error(inverse, mj_inverse));
  }
  mj_deleteData(d);
  std::printf("%s: agreement over %d states, worst relative difference: M %.1e, f %.1e, qdd %.1e, M qdd - f %.1e\n",
              r.label.c_str(), kStates, worst[0], worst[1], worst[2], worst[3]);
  return *std::max_element(worst, worst + 4) <= kTolerance;
}

// Nanoseconds per call of `call(k)` over the states [begin, end).
double time_chunk(const std::function<double(int)>& call, int begin, int end) {
  double sink = 0;
  const auto start = std::chrono::steady_clock::now();
  for (int k = begin; k < end; ++k) sink += call(k);
  const auto stop = std::chrono::steady_clock::now();
  if (sink == 12345.678) std::printf(" ");  // keeps the results alive
  return std::chrono::duration<double, std::nano>(stop - start).count() / (end - begin);
}

// Each round times the states in chunks of kChunk (a few milliseconds, about a scheduler slice),
// the two kernels alternating chunk by chunk; the best chunk of each is the least disturbed on a
// shared machine.
void compare(const char* what, const std::string& label, const std::function<double(int)>& ours,
             const std::function<double(int)>& peer, const char* peer_name) {
  double best_ours = 1e300, best_peer = 1e300;
  for (int round = 0; round < kRounds; ++round)
    for (int begin = 0; begin < kStates; begin += kChunk) {
      best_ours = std::min(best_ours, time_chunk(ours, begin, begin + kChunk));
      best_peer = std::min(best_peer, time_chunk(peer, begin, begin + kChunk));
    }
  std::printf("| %s, %s vs %s | %.0f ns | %.0f ns | %.1fx |\n", label.c_str(), what, peer_name, best_ours, best_peer,
              best_peer / best_ours);
}

void time_robot(Robot& r) {
  const int n = r.model.nq;
  Data data(r.model);
  mjData* d = mj_makeData(r.m);
  Eigen::VectorXd q(n), qd(n), qdd(n), u = Eigen::VectorXd::Zero(r.model.nu);
  std::vector<double> mj_inverse(n);
  auto load_ours = [&](int k) {
    q = r.q.col(k);
    qd = r.qd.col(k);
  };
  auto load_peer = [&](int k) {
    std::copy(r.q.col(k).data(), r.q.col(k).data() + n, d->qpos);
    std::copy(r.qd.col(k).data(), r.qd.col(k).data() + n, d->qvel);
  };
  compare(
      "qdd", r.label,
      [&](int k) {
        load_ours(k);
        compute_forward_dynamics(r.model, data, 0.0, q, qd, u);
        return data.acceleration[0];
      },
      [&](int k) {
        load_peer(k);
        mj_forward(r.m, d);
        return d->qacc[0];
      },
      "`mj_forward`");
  compare(
      "M + f", r.label,
      [&](int k) {
        load_ours(k);
        compute_dynamics(r.model, data, 0.0, q, qd, u);
        return data.forces[0];
      },
      [&](int k) {
        load_peer(k);
        mj_fwdPosition(r.m, d);
        mj_fwdVelocity(r.m, d);
        return d->qfrc_bias[0];
      },
      "`mj_fwdPosition` + `mj_fwdVelocity`");
  compare(
      "inverse dynamics (M qdd - f)", r.label,
      [&](int k) {
        load_ours(k);
        qdd = r.qdd.col(k);
        compute_mass_times_acceleration(r.model, data, 0.0, q, qd, qdd, u);
        return data.mass_times_acceleration[0] - data.forces[0];
      },
      [&](int k) {
        load_peer(k);
        std::copy(r.qdd.col(k).data(), r.qdd.col(k).data() + n, d->qacc);
        mj_kinematics(r.m, d);
        mj_comPos(r.m, d);
        mj_comVel(r.m, d);
        mj_rne(r.m, d, 1, mj_inverse.data());
        return mj_inverse[0];
      },
      "`mj_rne` chain");
  mj_deleteData(d);
}

mjModel* load_mjcf(const std::string& path) {
  char error[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof error);
  if (!m) std::fprintf(stderr, "%s: %s\n", path.c_str(), error);
  return m;
}

// Uniform random states: angles in [-pi, pi], rates in [-2, 2] rad/s, accelerations in [-5, 5] rad/s^2.
void random_states(Robot& r, std::mt19937_64& rng) {
  const int n = r.model.nq;
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), rate(-2, 2), acceleration(-5, 5);
  r.q.resize(n, kStates);
  r.qd.resize(n, kStates);
  r.qdd.resize(n, kStates);
  for (int k = 0; k < kStates; ++k)
    for (int i = 0; i < n; ++i) {
      r.q(i, k) = angle(rng);
      r.qd(i, k) = rate(rng);
      r.qdd(i, k) = acceleration(rng);
    }
}
}  // namespace

int main() {
  const std::string source = ROBOMILL_SOURCE_DIR;
  Robot arm{"rigid 3R arm", load_model("planar3r_rigid")};
  // as the MJCF: in-plane gravity, and no back-EMF (MuJoCo would need it as joint damping)
  set_parameter(arm.model, "g_plane", 9.81);
  set_parameter(arm.model, "Kb", 0.0);
  arm.m = load_mjcf(source + "/tests/data/mjcf/planar3r_rigid.xml");
  const auto iiwa_library = compile_model_file(source + "/tests/models/iiwa_simplified.toml");
  Robot iiwa{"7-DOF KUKA iiwa", load_model_library(iiwa_library.library)};
  iiwa.m = load_mjcf(source + "/tests/data/mjcf/iiwa_simplified.xml");
  if (!arm.m || !iiwa.m) return 2;
  std::mt19937_64 rng(24);
  bool agree = true;
  for (Robot* r : {&arm, &iiwa}) {
    if (r->m->nv != r->model.nq) {
      std::fprintf(stderr, "%s: MuJoCo has %d degrees of freedom, robomill %d\n", r->label.c_str(), r->m->nv,
                   r->model.nq);
      return 2;
    }
    random_states(*r, rng);
    agree = check_agreement(*r) && agree;
  }
  if (!agree) {
    std::printf("the two disagree beyond %.0e: no timings (a benchmark of different dynamics means nothing)\n",
                kTolerance);
    return 1;
  }
  std::printf("\nbest chunk of %d states in %d alternated rounds of %d random states, ns per call (MuJoCo %s)\n\n",
              kChunk, kRounds, kStates, mj_versionString());
  std::printf("| what | robomill | MuJoCo | ratio |\n|---|---|---|---|\n");
  for (Robot* r : {&arm, &iiwa}) time_robot(*r);
  mj_deleteModel(arm.m);
  mj_deleteModel(iiwa.m);
  return 0;
}
