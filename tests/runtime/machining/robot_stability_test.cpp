// The robot's linearized closed loop and its lobes (machining/robot_stability.hpp), checked against
// independent references: the model's receptance (runtime/linear/frf) with the controller removed,
// the PID's transfer function assembled in the frequency domain, Insperger & Stepan's modal SDM
// benchmark through a generated model, and the full nonlinear time-domain run of the paper robot.
#include "machining/robot_stability.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <regex>

#include "linear/frf.hpp"
#include "linear/linearize.hpp"
#include "milling/lobes.hpp"
#include "simulate/simulation.hpp"
#include "test_support.hpp"
#include "loaded_case.hpp"
#include "../milling/stability_benchmark.hpp"

using namespace robomill;
namespace fs = std::filesystem;

namespace {
using test::source;
using Loaded = test::LoadedCase;
Loaded load(const std::string& case_file) { return test::load_case(case_file); }

// The stability pose at a shipped case's initial pose.
machining::StabilityPose initial_pose(const std::string& case_file) {
  const Loaded c = load(source(case_file));
  return machining::stability_poses(c.machining, c.spec, c.model, 0, {}).at(0);
}

// C (i w I - A)^-1 B of the loop: the 3 x 3 ground-axis receptance of the tool point.
Eigen::Matrix3cd loop_receptance(const machining::ClosedLoop& loop, double omega) {
  Eigen::MatrixXcd S = -loop.A.cast<std::complex<double>>();
  S.diagonal().array() += std::complex<double>(0, omega);
  return loop.C_point.cast<std::complex<double>>() * S.partialPivLu().solve(loop.B_force.cast<std::complex<double>>());
}

// A copy of a case file with lines replaced (regex -> text), in `dir`.
std::string edited_case(const std::string& from, const fs::path& dir, const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string text = test::read_text(from);
  for (const auto& [pattern, with] : edits) {
    const std::string before = text;
    text = std::regex_replace(text, std::regex(pattern), with);
    REQUIRE(text != before);
  }
  const fs::path out = dir / fs::path(from).filename();
  std::ofstream(out) << text;
  return out.string();
}
}  // namespace

TEST_CASE("without its controller the loop's tool-point response is the model's receptance", "[stability]") {
  // Reference: runtime/linear/frf, H = J (K + i w C - w^2 M)^-1 J^T of the same model at the same
  // configuration (the paper's rigid robot on its y spring, Kr = 9e8 N/m, Cr = 100 N s/m), which
  // `robomill frf` prints: the first-order state space must carry exactly the second-order model.
  const Loaded c = load(source("cases/paper/milling_spring_rigid.toml"));
  const auto poses = machining::stability_poses(c.machining, c.spec, c.model, 0, {machining::ControllerModel::none});
  REQUIRE(poses.size() == 1);
  const machining::ClosedLoop& loop = poses[0].loop;
  REQUIRE(loop.A.rows() == 2 * c.model.nq);  // no controller states
  Data data(c.model);
  LinearSystem lin(c.model, {});
  linearize(c.model, data, lin, loop.q, loop.u, 0);
  Eigen::MatrixXd J(3, lin.size());
  frame_jacobian_translation(c.model, data, lin, c.model.output_index("tcp"), J);
  FrfWorkspace ws(lin, 3);
  Eigen::MatrixXcd H;
  for (double f : {0.5, 10.0, 200.0, 446.0, 1000.0, 5000.0}) {
    receptance(lin, J, 2 * M_PI * f, ws, H);
    const Eigen::Matrix3cd G = loop_receptance(loop, 2 * M_PI * f);
    INFO("f = " << f << " Hz");
    CHECK((G - H).norm() <= 1e-9 * H.norm());
  }
  // The y compliance at low frequency is the spring's (the robot's own stiffness is 1e-7 of it).
  receptance(lin, J, 2 * M_PI * 1.0, ws, H);
  CHECK(H(1, 1).real() == Approx(1 / 9e8).epsilon(1e-3));
}

TEST_CASE("the PID in the loop is kp + ki/s + kd s/(Tf s + 1) on the motor voltages", "[stability]") {
  // Reference: the controller's transfer function assembled in the frequency domain,
  // (K + i w C - w^2 M + (Km/Ra) S^T diag(C_pid(i w)) S) q = J^T F, with Km/Ra from the model's
  // parameters (Eq. 8) instead of the generated df/du; `sampled` multiplies C_pid by the hold's
  // Pade delay (1 - s h/4)/(1 + s h/4) and takes the derivative filter's pole from the discrete
  // filter, Tf' = -h / ln(Tf/(Tf + h)).
  const Loaded c = load(source("cases/paper/milling_spring_rigid.toml"));
  const double km_ra = 0.77 / 0.17;
  const auto& ctl = *c.machining.controller;
  for (const auto model : {machining::ControllerModel::continuous, machining::ControllerModel::sampled}) {
    const auto poses = machining::stability_poses(c.machining, c.spec, c.model, 0, {model});
    const machining::ClosedLoop& loop = poses[0].loop;
    Data data(c.model);
    LinearSystem lin(c.model, {});
    linearize(c.model, data, lin, loop.q, loop.u, 0);
    Eigen::MatrixXd J(3, lin.size());
    frame_jacobian_translation(c.model, data, lin, c.model.output_index("tcp"), J);
    const double h = 1 / ctl.sample_rate;
    for (double f : {0.05, 1.0, 30.0, 446.0, 2000.0}) {
      const std::complex<double> s(0, 2 * M_PI * f);
      Eigen::MatrixXcd D = lin.K.cast<std::complex<double>>() + s * lin.C.cast<std::complex<double>>() +
                           s * s * lin.M.cast<std::complex<double>>();
      for (int i = 0; i < 3; ++i) {
        const control::PidGains& g = ctl.gains[i];
        double tf = 1 / (2 * M_PI * g.derivative_cutoff);
        if (model == machining::ControllerModel::sampled) tf = -h / std::log(tf / (tf + h));
        std::complex<double> pid = g.kp + g.ki / s + g.kd * s / (tf * s + 1.0);
        if (model == machining::ControllerModel::sampled) pid *= (1.0 - s * h / 4.0) / (1.0 + s * h / 4.0);
        D(i, i) += km_ra * pid;  // joint i's motor acts on coordinate q_i
      }
      const Eigen::MatrixXcd Jc = J.cast<std::complex<double>>();
      const Eigen::MatrixXcd H = Jc * D.partialPivLu().solve(Jc.transpose());
      const Eigen::Matrix3cd G = loop_receptance(loop, 2 * M_PI * f);
      INFO(machining::controller_model_name(model) << " at f = " << f << " Hz");
      CHECK((G - H).norm() <= 1e-8 * H.norm());
    }
  }
}

TEST_CASE("lobes through a generated model equal the modal SDM benchmark", "[stability]") {
  // Reference: Insperger & Stepan's 1-DOF benchmark (tests/runtime/milling/stability_benchmark.hpp)
  // by the modal SDM, against the same mode written as a model that feeds itself
  // (cases/validation/feed_carriage_tool.toml) and read as a robot milling case: the immersion
  // comes from where the tool stands over the workpiece, and the problem's axes from the feed and
  // the tool's sense of rotation. Slot, down-milling at a/D = 0.05 (cw tool 4.5 mm above the
  // workpiece's edge) and its up-milling mirror (ccw).
  const std::string cache = test::scratch_dir("stability_cache").string();
  ::setenv("ROBOMILL_CACHE", cache.c_str(), 1);
  const fs::path dir = test::scratch_dir("stability_benchmark");
  struct Cut {
    const char* name;
    double radial_immersion;
    bool up;
    std::vector<std::pair<std::string, std::string>> edits;
  };
  const std::string model = "model = \"" + source("cases/validation/feed_carriage_tool.toml") + "\"";
  const std::string above = "[parameters]\ny_path = 0.0045\n[milling]\n";  // tool centre 4.5 mm above the edge
  const std::vector<Cut> cuts = {
      {"slot", 1.0, false, {{"model = \"feed_carriage_tool.toml\"", model}}},
      {"down 0.05", 0.05, false, {{"model = \"feed_carriage_tool.toml\"", model}, {"\\[milling\\]\n", above}}},
      {"up 0.05", 0.05, true,
       {{"model = \"feed_carriage_tool.toml\"", model}, {"\\[milling\\]\n", above},
        {"rotation = \"cw\"", "rotation = \"ccw\""}}},
  };
  for (const Cut& cut : cuts) {
    INFO(cut.name);
    const Loaded c = load(edited_case(source("cases/validation/feed_carriage_slot.toml"), dir, cut.edits));
    const auto poses = machining::stability_poses(c.machining, c.spec, c.model, 0, {});
    REQUIRE(poses.size() == 1);
    const machining::StabilityPose& pose = poses[0];
    REQUIRE(pose.cutting);
    const milling::StabilityProblem reference = test::stability_benchmark(cut.radial_immersion, cut.up);
    CHECK(pose.phi_start == Approx(reference.phi_start).margin(1e-9));
    CHECK(pose.phi_exit == Approx(reference.phi_exit).margin(1e-9));
    milling::SdmWorkspace robot(pose.problem, {40}), modal(reference, {40});
    for (double rpm : {5000.0, 10000.0, 16000.0}) {
      robot.set_speed(test::rpm(rpm));
      modal.set_speed(test::rpm(rpm));
      bool flip_robot = false, flip_modal = false;
      const double a = milling::critical_depth(robot, 0.02, 1e-9, &flip_robot);
      const double b = milling::critical_depth(modal, 0.02, 1e-9, &flip_modal);
      INFO(rpm << " rpm");
      CHECK(a == Approx(b).epsilon(1e-6));
      CHECK(flip_robot == flip_modal);
    }
  }
  fs::remove_all(dir);
  fs::remove_all(cache);
}

TEST_CASE("the robot's lobe separates stable from chattering time-domain runs", "[stability]") {
  // Reference: the full nonlinear model in the time domain (robomill simulate's machining run and
  // its chatter verdict) on the paper's rigid robot with the y spring, at 6000 and 7500 rpm, 30
  // steps per revolution as the main job's chart: 10 % below the lobe the run is stable, 10 % above
  // it chatters (period doubling, the lobe's flip type).
  const Loaded c = load(source("cases/paper/milling_spring_rigid.toml"));
  const auto poses = machining::stability_poses(c.machining, c.spec, c.model, 0, {});
  const fs::path dir = test::scratch_dir("stability_time_domain");
  for (double rpm : {6000.0, 7500.0}) {
    milling::SdmWorkspace ws(poses[0].problem, {40});
    ws.set_speed(test::rpm(rpm));
    bool flip = false;
    const double critical = milling::critical_depth(ws, 5e-3, 1e-7, &flip);
    REQUIRE(critical < 4e-3);
    CHECK(flip);
    for (double factor : {0.9, 1.1}) {
      char speed[80], depth[80];
      std::snprintf(speed, sizeof speed, "spindle_speed_rpm = %.17g\nsteps_per_revolution = 30", rpm);
      std::snprintf(depth, sizeof depth, "axial_depth = %.17g", factor * critical);
      const fs::path run = dir / (std::to_string(int(rpm)) + "_" + std::to_string(factor));
      fs::create_directories(run);
      const std::string file = edited_case(source("cases/paper/milling_spring_rigid.toml"), run,
                                           {{"spindle_speed_rpm = 8000\\.0", speed},
                                            {"axial_depth = 5e-5 ", depth + std::string(" ")},
                                            {"output_step = 2\\.5e-4", "output_step = 1.0"}});
      const Loaded r = load(file);
      machining::RobotMachining job(r.machining, r.spec, r.model);
      const SimulationSummary s = run_simulation(r.spec, r.model, run.string(), job.inputs(), &job);
      REQUIRE(s.status == "complete");
      double chatter = -1;
      for (const auto& [key, value] : job.summary_values())
        if (key == "chatter") chatter = value;
      INFO(rpm << " rpm at " << factor << " x the critical depth " << critical);
      CHECK(chatter == (factor > 1 ? 1.0 : 0.0));
    }
  }
  fs::remove_all(dir);
}

TEST_CASE("the flexible robot's lobe leaves out the modes the cut does not reach", "[stability]") {
  // Reference: structure and physics. planar3r_flexible's out-of-plane beam coordinates do not
  // enter its in-plane equations at the planar pose; some of their modes are undamped, so with
  // them the multiplier is 1 at zero depth and the lobe would sit at zero. Without them, at
  // 8000 rpm (no spring: the robot on its controller, Hopf) the links add little compliance to
  // the servo's: the lobe is within 1 % of the rigid robot's.
  const machining::StabilityPose f = initial_pose("cases/paper/milling_flexible.toml");
  const machining::StabilityPose r = initial_pose("cases/paper/milling_rigid.toml");
  CHECK(f.dropped_states > 0);
  CHECK(f.dropped_growth < 0);  // nothing grows by itself
  CHECK(r.dropped_states == 0);
  milling::LinearCuttingSystem full = machining::cutting_system(f.loop, f.plane);
  const Eigen::VectorXcd lambda = Eigen::EigenSolver<Eigen::MatrixXd>(full.A, false).eigenvalues();
  CHECK(lambda.real().maxCoeff() > -1e-6);  // the undamped ones, left out
  milling::SdmWorkspace wf(f.problem, {40}), wr(r.problem, {40});
  wf.set_speed(test::rpm(8000));
  wr.set_speed(test::rpm(8000));
  bool flip = true;
  const double af = milling::critical_depth(wf, 5e-3, 1e-8, &flip);
  CHECK(!flip);
  CHECK(af == Approx(milling::critical_depth(wr, 5e-3, 1e-8)).epsilon(0.01));
  CHECK(af > 1e-3);
}

TEST_CASE("the flexible robot on the y spring is held and has the rigid spring robot's lobe", "[stability]") {
  // Reference: the rigid robot on the same spring. The chatter mode is the tool on the 9e8 N/m
  // spring (446 Hz), which the links' compliance barely changes: flip lobes within 1 % of the
  // rigid robot's at 5000 and 7000 rpm. Found by this test: the statics stalled at a residual of
  // 8e-10 N (below the round-off of the spring's 1e9 N terms) and were refused, and the statics'
  // round-off in the out-of-plane coordinates (couplings 1e-35 of their rows) kept the undamped
  // out-of-plane modes in the lobe, which then sat at zero depth.
  const machining::StabilityPose f = initial_pose("cases/paper/milling_spring_flexible.toml");
  const machining::StabilityPose r = initial_pose("cases/paper/milling_spring_rigid.toml");
  CHECK(f.dropped_states > 0);
  CHECK(f.dropped_growth < 0);
  milling::SdmWorkspace wf(f.problem, {40}), wr(r.problem, {40});
  for (double rpm : {5000.0, 7000.0}) {
    wf.set_speed(test::rpm(rpm));
    wr.set_speed(test::rpm(rpm));
    bool flip_f = false, flip_r = false;
    const double af = milling::critical_depth(wf, 5e-3, 1e-8, &flip_f), ar = milling::critical_depth(wr, 5e-3, 1e-8, &flip_r);
    INFO(rpm << " rpm: flexible " << af << " m, rigid " << ar << " m");
    CHECK(flip_f);
    CHECK(flip_r);
    CHECK(af == Approx(ar).epsilon(0.01));
  }
}

TEST_CASE("[milling.tool_modes] puts the tool's modes in series with the robot's tool point", "[stability][modes]") {
  // Reference: compliances in series under one force add, H_tip = H_robot + sum d d^T h_r (the
  // receptance of the modes on their own, milling::ModalDynamics::receptance), at the paper's
  // rigid robot under its PID loop.
  const fs::path dir = fs::temp_directory_path() / "robomill_tool_modes_test";
  fs::create_directories(dir);
  const std::string text = test::read_text(source("cases/paper/milling_rigid.toml")) +
                           "\n[milling.tool_modes]\nmodes = [\n"
                           "  { frequency = 900.0, damping_ratio = 0.02, stiffness = 2e7, direction = [0.6, 0.0, 0.8] },\n"
                           "  { frequency = 1400.0, damping_ratio = 0.03, residue = [0, -2.9e-7], direction = [1, 1, 0] },\n"
                           "]\n";
  const std::string with_modes = (dir / "milling_rigid_tool_modes.toml").string();
  std::ofstream(with_modes) << text;
  const Loaded plain = load(source("cases/paper/milling_rigid.toml")), tooled = load(with_modes);
  const milling::ModalDynamics& modes = tooled.machining.milling->tool_modes;
  REQUIRE(modes.directed.size() == 2);
  const auto a = machining::stability_poses(plain.machining, plain.spec, plain.model, 0, {}).at(0);
  const auto b = machining::stability_poses(tooled.machining, tooled.spec, tooled.model, 0, {}).at(0);
  REQUIRE(b.loop.A.rows() == a.loop.A.rows() + 4);
  for (double f : {5.0, 120.0, 900.0, 1400.0, 3000.0}) {
    const Eigen::Matrix3cd expected = loop_receptance(a.loop, 2 * M_PI * f) + modes.receptance(2 * M_PI * f);
    INFO(f << " Hz");
    CHECK((loop_receptance(b.loop, 2 * M_PI * f) - expected).norm() <= 1e-9 * expected.norm());
  }
  fs::remove_all(dir);
}
