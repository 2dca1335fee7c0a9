// `robomill modes CASE.toml` and `robomill frf CASE.toml`: a robot case's tool-point dynamics
// held at its set point (machining/robot_modes.hpp), clamped and with the controller closed, at
// the initial pose or along the path (docs/kr500.md).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/robot_modes_verbs.hpp"
#include "cli/verbs.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "core/toml_input.hpp"
#include "machining/robot_modes.hpp"

namespace robomill::cli {
namespace {
namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

json matrix_json(const Eigen::Matrix3d& m) {
  json j = json::array();
  for (int r = 0; r < 3; ++r) j.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return j;
}
json vector_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

json stiffness_json(const Eigen::Matrix3d& compliance) {
  // the stiffness of the tool point, N/um: the matrix (a force per displacement, all directions
  // free), a force along x, y, z alone (1/C_ii), and the principal stiffnesses
  json j;
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(compliance);
  if (!lu.isInvertible() || !compliance.allFinite()) return json(nullptr);
  const Eigen::Matrix3d K = compliance.inverse() * 1e-6;
  j["matrix_n_per_um"] = matrix_json(K);
  j["directional_n_per_um"] = vector_json(Eigen::Vector3d(1e-6 / compliance(0, 0), 1e-6 / compliance(1, 1),
                                                          1e-6 / compliance(2, 2)));
  j["principal_n_per_um"] =
      vector_json(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(0.5 * (K + K.transpose())).eigenvalues());
  return j;
}

bool is_case_file(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  try {  // a case names its model; a model file has a `name` and no `model`
    const toml::table t = parse_case_file(path);
    return t.get("model") != nullptr;
  } catch (const UserError&) {
    return false;  // the model reader then says what is wrong with it
  }
}

void run_case_modes(const CaseModesOptions& o) {
  if (o.along_path_given && o.along_path < 1) throw UserError("--along-path must be between 1 and 10000 poses");
  if (o.first < 1 || o.first > 50) throw UserError("--first must be between 1 and 50 modes");
  machining::LoopSettings settings;
  settings.controller = machining::parse_controller_model(o.controller);
  const machining::RobotModes r = machining::robot_modes(o.case_file, o.along_path_given ? o.along_path : 0, settings);

  auto pose_json = [&](const machining::PoseModes& p) {
    json j;
    j["time_s"] = p.time;
    j["setpoint_m"] = vector_json(p.setpoint);
    j["q"] = json::object();  // the static state linearized about (the motors winding the springs)
    for (size_t i = 0; i < r.coordinates.size(); ++i) j["q"][r.coordinates[i]] = p.q[Eigen::Index(i)];
    j["clamped"] = {{"coordinates", r.clamped}};
    j["clamped"]["frequencies_hz"] = json::array();
    j["clamped"]["tool_direction"] = json::array();
    for (Eigen::Index k = 0; k < p.clamped_hz.size(); ++k) {
      j["clamped"]["frequencies_hz"].push_back(p.clamped_hz[k]);
      j["clamped"]["tool_direction"].push_back(vector_json(p.clamped_direction[size_t(k)]));
    }
    j["clamped"]["tool_point_stiffness"] = r.clamped.empty() ? json(nullptr) : stiffness_json(p.clamped_compliance);
    j["closed_loop"]["controller"] = o.controller;
    j["closed_loop"]["modes"] = json::array();
    for (const machining::LoopMode& m : p.loop)
      j["closed_loop"]["modes"].push_back({{"frequency_hz", m.frequency_hz},
                                           {"damping_ratio", m.damping_ratio},
                                           {"peak_compliance_um_per_n", m.peak_compliance * 1e6},
                                           {"tool_direction", vector_json(m.direction)}});
    j["closed_loop"]["tool_point_stiffness"] = stiffness_json(p.loop_compliance);
    return j;
  };

  if (!o.along_path_given) {
    json j;
    j["case"] = o.case_file;
    j["model"] = r.model;
    j.update(pose_json(r.poses.at(0)));
    std::cout << j.dump(2) << "\n";
    return;
  }

  // Along the path: the first modes per pose, and how far each moves.
  const int n = o.first;
  std::ostringstream csv;
  csv.precision(10);
  csv << "pose,time_s,x_m,y_m,z_m";
  for (int k = 1; k <= n; ++k) csv << ",clamped_" << k << "_hz";
  for (int k = 1; k <= n; ++k) csv << ",loop_" << k << "_hz,loop_" << k << "_damping_ratio";
  csv << ",clamped_kx_n_per_um,clamped_ky_n_per_um,clamped_kz_n_per_um,loop_kx_n_per_um,loop_ky_n_per_um,loop_kz_n_per_um\n";
  json out;
  out["case"] = o.case_file;
  out["model"] = r.model;
  out["poses"] = json::array();
  std::vector<double> cmin(n, INFINITY), cmax(n, -INFINITY), lmin(n, INFINITY), lmax(n, -INFINITY);
  for (size_t i = 0; i < r.poses.size(); ++i) {
    const machining::PoseModes& p = r.poses[i];
    csv << i << ',' << p.time << ',' << p.setpoint.x() << ',' << p.setpoint.y() << ',' << p.setpoint.z();
    for (int k = 0; k < n; ++k) {
      if (k < p.clamped_hz.size()) {
        csv << ',' << p.clamped_hz[k];
        cmin[k] = std::min(cmin[k], p.clamped_hz[k]), cmax[k] = std::max(cmax[k], p.clamped_hz[k]);
      } else {
        csv << ",nan";
      }
    }
    const std::vector<machining::LoopMode> first = machining::first_structural_modes(p.loop, n);
    for (int k = 0; k < n; ++k) {
      if (k < int(first.size())) {
        csv << ',' << first[k].frequency_hz << ',' << first[k].damping_ratio;
        lmin[k] = std::min(lmin[k], first[k].frequency_hz), lmax[k] = std::max(lmax[k], first[k].frequency_hz);
      } else {
        csv << ",nan,nan";
      }
    }
    for (const Eigen::Matrix3d* c : {&p.clamped_compliance, &p.loop_compliance})
      for (int a = 0; a < 3; ++a) csv << ',' << ((*c)(a, a) > 0 ? 1e-6 / (*c)(a, a) : NAN);
    csv << '\n';
    out["poses"].push_back(pose_json(p));
  }
  // the shift of each mode along the path: (highest - lowest) / lowest
  out["shift_percent"] = {{"clamped", json::array()}, {"closed_loop", json::array()}};
  for (int k = 0; k < n; ++k) {
    out["shift_percent"]["clamped"].push_back(std::isfinite(cmin[k]) ? json(100 * (cmax[k] - cmin[k]) / cmin[k]) : json(nullptr));
    out["shift_percent"]["closed_loop"].push_back(std::isfinite(lmin[k]) ? json(100 * (lmax[k] - lmin[k]) / lmin[k]) : json(nullptr));
  }
  prepare_run_directory(o.out, false);
  const std::string csv_path = (fs::path(o.out) / "modes_along_path.csv").string();
  const std::string json_path = (fs::path(o.out) / "modes_along_path.json").string();
  const std::string png_path = (fs::path(o.out) / "modes_along_path.png").string();
  write_file_atomically(csv_path, csv.str());
  write_file_atomically(json_path, out.dump(2) + "\n");
  std::printf("wrote %s and %s (%zu poses)\n", csv_path.c_str(), json_path.c_str(), r.poses.size());
  for (int k = 0; k < n; ++k)
    if (std::isfinite(cmin[k]) || std::isfinite(lmin[k]))
      std::printf("mode %d: clamped %.3g-%.3g Hz, closed loop %.3g-%.3g Hz along the path\n", k + 1, cmin[k], cmax[k],
                  lmin[k], lmax[k]);
  if (run_tool_script("plot_modes_along_path.py", {csv_path, png_path, r.model}) != 0)
    std::cerr << "warning: could not draw " << png_path << " (tools/plot_modes_along_path.py failed)\n";
  else
    std::printf("wrote %s\n", png_path.c_str());
}

machining::ClosedLoop case_closed_loop(const std::string& case_file, const std::string& controller,
                                       Eigen::Matrix3d& tool_rotation, std::string& model_name) {
  machining::LoopSettings settings;
  settings.controller = machining::parse_controller_model(controller);
  CaseSpec cs = read_case_file(case_file);
  const machining::MachiningSpec spec = machining::read_machining(case_file);
  if (!spec.controller)
    throw UserError(case_file + ": the FRF of a robot case needs its [controller] (the set point the arm is held at)");
  machining::check_stability_case(spec);
  machining::apply_to_case(spec, cs);
  const Model model = load_case_model(cs);
  std::vector<machining::StabilityPose> poses = machining::stability_poses(spec, cs, model, 0, settings);
  Data data(model);
  const int frame = model.output_index(spec.milling->tool_frame);
  compute_outputs(model, data, poses[0].time, poses[0].loop.q, Eigen::VectorXd::Zero(model.nq));
  tool_rotation = data.output_rotation.block<3, 3>(0, 3 * frame);
  model_name = model.name;
  return std::move(poses[0].loop);
}

}  // namespace robomill::cli
