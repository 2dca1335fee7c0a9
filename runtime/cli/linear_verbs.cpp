// Verbs about the model linearized at rest: modes, frf.
//   robomill modes MODEL [--q ...] [--clamp q0,q1] [--set name=value ...]
//   robomill frf MODEL --frame tcp [--q ...] [--clamp ...] --freq a:b:n [--axes ground|tool]
//                [--damping-ratio Z] [--out DIR]
//   robomill modes ... [--frame tcp [--tool-axis z]]: each mode's tool point motion, in or out of
//                the cutting plane (normal to the tool axis), and the frame point's static stiffness
//   robomill modes CASE.toml [--along-path N --out DIR] [--controller ...]: a robot case held at its
//                set point, clamped and closed loop (runtime/cli/robot_modes_verbs.cpp)
//   robomill frf CASE.toml --freq a:b:n [--controller ...]: the closed loop's tool-point receptance
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/options.hpp"
#include "cli/robot_modes_verbs.hpp"
#include "machining/robot_modes.hpp"
#include "cli/verbs.hpp"
#include "core/error.hpp"
#include "core/registry.hpp"
#include "core/files.hpp"
#include "linear/frf.hpp"
#include "linear/linearize.hpp"
#include "linear/modes.hpp"

namespace robomill::cli {
namespace {
namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

struct LinearOptions {
  StateOptions state;
  std::vector<std::string> clamp;
};

void add_linear_options(CLI::App* cmd, LinearOptions& o) {
  cmd->add_option("model", o.state.model, "shipped model name or model file")->required();
  add_state_options(cmd, o.state);
  cmd->add_option("--clamp", o.clamp, "coordinates held fixed, comma-separated")->delimiter(',');
}

struct Linearized {
  Model model;
  std::unique_ptr<Data> data;
  std::unique_ptr<LinearSystem> lin;
};

// Loads the model, applies --set, linearizes at (t, q, qd = 0, u). Everything is checked here,
// before any output is written.
Linearized linearize_from_options(const LinearOptions& o) {
  Linearized r{load_model(o.state.model), nullptr, nullptr};
  const State s = resolve_state(r.model, o.state);
  if (!o.state.qd.empty() && s.qd.cwiseAbs().maxCoeff() != 0)
    throw UserError("--qd: the linearization is about a state at rest (qd = 0)");
  r.data = std::make_unique<Data>(r.model);
  r.lin = std::make_unique<LinearSystem>(r.model, o.clamp);
  linearize(r.model, *r.data, *r.lin, s.q, s.u, s.t);
  return r;
}

json named(const Model& model, const std::vector<int>& index, const Eigen::VectorXd& v) {
  json j = json::object();
  for (size_t k = 0; k < index.size(); ++k) j[model.coordinate_names[index[k]]] = v(k);
  return j;
}

// With a case, the case sets the model, its parameters and the pose: the model's options are refused.
void refuse_model_options(CLI::App* cmd, const std::string& verb) {
  for (const char* flag : {"--q", "--qd", "--t", "--input", "--set", "--clamp", "--frame", "--tool-axis", "--damping-ratio"})
    if (const CLI::Option* given = cmd->get_option_no_throw(flag); given && given->count() > 0)
      throw UserError(std::string(flag) + ": robomill " + verb +
                      " of a case takes the pose, the parameters and the tool frame from the case (give a model for " + flag + ")");
}

struct FrequencyGrid {
  double a, b;
  int n;
};

FrequencyGrid parse_grid(const std::string& text) {
  const auto bad = [&](const std::string& why) {
    return UserError("--freq '" + text + "': " + why + " (expected a:b:n, frequencies in Hz, n points)");
  };
  const auto c1 = text.find(':');
  const auto c2 = c1 == std::string::npos ? c1 : text.find(':', c1 + 1);
  if (c2 == std::string::npos) throw bad("missing ':'");
  FrequencyGrid g{};
  try {
    size_t used = 0;
    const std::string sa = text.substr(0, c1), sb = text.substr(c1 + 1, c2 - c1 - 1),
                      sn = text.substr(c2 + 1);
    g.a = std::stod(sa, &used);
    if (used != sa.size()) throw std::invalid_argument("a");
    g.b = std::stod(sb, &used);
    if (used != sb.size()) throw std::invalid_argument("b");
    g.n = std::stoi(sn, &used);
    if (used != sn.size()) throw std::invalid_argument("n");
  } catch (const std::exception&) {
    throw bad("not numbers");
  }
  if (!std::isfinite(g.a) || !std::isfinite(g.b) || g.a < 0 || g.b < g.a)
    throw bad("need 0 <= a <= b");
  if (g.n < 1 || g.n > 10000000) throw bad("need 1 <= n <= 1e7");
  if (g.n == 1 && g.b != g.a) throw bad("one point needs a = b");
  if (g.n > 1 && g.b == g.a) throw bad("several points need a < b");
  return g;
}

int frame_index(const Model& model, const std::string& frame) {
  const int k = model.output_index(frame);
  if (k < 0) {
    std::string known;
    for (const auto& n : model.output_names) known += (known.empty() ? "" : ", ") + n;
    throw UserError("--frame: model " + model.name + " has no output frame '" + frame + "' (it has " +
                    (known.empty() ? "none" : known) + ")");
  }
  return k;
}

Eigen::Vector3d axis_vector(const std::string& text, const std::string& option) {
  const bool minus = !text.empty() && text[0] == '-';
  const std::string name = minus ? text.substr(1) : text;
  if (name != "x" && name != "y" && name != "z")
    throw UserError(option + " '" + text + "': give x, y, z, -x, -y or -z");
  return Eigen::Vector3d::Unit(name[0] - 'x') * (minus ? -1.0 : 1.0);
}

// DIR/frf.csv (the x, y block first, then the z row and column) and DIR/frf.png.
void write_frf(const Eigen::VectorXd& f_hz, const std::vector<Eigen::Matrix3cd>& H, const std::string& out,
               const std::string& title) {
  int singular = 0;
  for (const auto& h : H) singular += h.allFinite() ? 0 : 1;
  if (singular > 0)
    std::cerr << "warning: the dynamic stiffness is singular at " << singular
              << " frequencies (an undamped natural frequency on the grid, or a free rigid-body "
                 "coordinate at 0 Hz: clamp it); those rows are not finite\n";

  std::ostringstream csv;
  // the x, y block first (the planar columns), then the z row and column
  csv << "frequency_hz,re_xx,im_xx,re_xy,im_xy,re_yx,im_yx,re_yy,im_yy,re_xz,im_xz,re_yz,im_yz,re_zx,im_zx,re_zy,im_zy,re_zz,im_zz\n";
  const int order[9][2] = {{0, 0}, {0, 1}, {1, 0}, {1, 1}, {0, 2}, {1, 2}, {2, 0}, {2, 1}, {2, 2}};
  char cell[64];
  for (int i = 0; i < int(f_hz.size()); ++i) {
    std::snprintf(cell, sizeof cell, "%.10g", f_hz(i));
    csv << cell;
    for (const auto& rc : order) {
      const std::complex<double> h = H[size_t(i)](rc[0], rc[1]);
      std::snprintf(cell, sizeof cell, ",%.10e,%.10e", h.real(), h.imag());
      csv << cell;
    }
    csv << "\n";
  }
  prepare_run_directory(out, false);  // exit 2 naming it if it cannot be made or written
  const std::string csv_path = (fs::path(out) / "frf.csv").string();
  const std::string png_path = (fs::path(out) / "frf.png").string();
  write_file_atomically(csv_path, csv.str());
  std::printf("wrote %s (%d frequencies, %g to %g Hz, %s)\n", csv_path.c_str(), int(f_hz.size()), f_hz(0),
              f_hz(f_hz.size() - 1), title.c_str());

  // The plot is a convenience: its failure is a warning, the CSV is the result.
  if (run_tool_script("plot_frf.py", {csv_path, png_path, title}) != 0)
    std::cerr << "warning: could not draw " << png_path << " (tools/plot_frf.py failed)\n";
  else
    std::printf("wrote %s\n", png_path.c_str());
}

void add_modes_verb(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "modes", "Undamped natural frequencies (Hz) and mass-normalized mode shapes at rest, as JSON");
  auto opt = std::make_shared<LinearOptions>();
  auto frame = std::make_shared<std::string>();
  auto axis = std::make_shared<std::string>("z");
  auto case_opt = std::make_shared<CaseModesOptions>();
  add_linear_options(cmd, *opt);
  cmd->add_option("--frame", *frame, "output frame (the tool): each mode's motion there, in or out of the cutting plane");
  cmd->add_option("--tool-axis", *axis, "the frame's axis along the tool (x, y, z, -x, -y, -z; default z)");
  cmd->add_option("--along-path", case_opt->along_path, "a case: the first modes at N set points along its path (DIR/modes_along_path.*)");
  cmd->add_option("--first", case_opt->first, "a case along its path: how many modes per pose (default 3)");
  cmd->add_option("--controller", case_opt->controller, "a case: the PID in the closed loop, continuous (default), sampled or none");
  cmd->add_option("--out", case_opt->out, "a case along its path: the output directory (default results/modes)");
  cmd->callback([cmd, opt, frame, axis, case_opt] {
    const bool case_only = cmd->count("--along-path") || cmd->count("--first") || cmd->count("--controller") || cmd->count("--out");
    if (is_case_file(opt->state.model)) {
      refuse_model_options(cmd, "modes");
      case_opt->case_file = opt->state.model;
      case_opt->along_path_given = cmd->count("--along-path") > 0;
      if (!case_opt->along_path_given && (cmd->count("--first") || cmd->count("--out")))
        throw UserError("--first and --out go with --along-path");
      run_case_modes(*case_opt);
      return;
    }
    if (case_only)
      throw UserError("--along-path, --first, --controller and --out need a robot case file, not a model ('" +
                      opt->state.model + "')");
    Linearized r = linearize_from_options(*opt);
    const Model& model = r.model;
    const LinearSystem& lin = *r.lin;
    Modes modes(lin);
    compute_modes(lin, modes);
    const int k_frame = frame->empty() ? -1 : frame_index(model, *frame);
    const Eigen::Vector3d tool_axis = axis_vector(*axis, "--tool-axis");
    std::vector<std::string> warnings = equilibrium_warnings(model, lin);
    warnings.insert(warnings.end(), modes.warnings.begin(), modes.warnings.end());

    json j;
    j["model"] = model.name;
    std::vector<int> all(model.nq);
    for (int i = 0; i < model.nq; ++i) all[i] = i;
    j["q"] = named(model, all, lin.q);
    j["clamped"] = json::array();
    for (int i : lin.clamped) j["clamped"].push_back(model.coordinate_names[i]);
    j["frequencies_hz"] = json::array();
    for (int k = 0; k < lin.size(); ++k) j["frequencies_hz"].push_back(modes.frequencies_hz(k));
    j["mode_shapes"] = json::array();  // column k of Φ, ΦᵀMΦ = I (SI units of each coordinate)
    for (int k = 0; k < lin.size(); ++k)
      j["mode_shapes"].push_back(named(model, lin.retained, modes.shapes.col(k)));
    if (k_frame >= 0) {
      // the tool point's motion in each mode, and its share in the cutting plane (normal to the
      // tool axis at this pose): "in" when most of it is in the plane
      Eigen::MatrixXd J(3, lin.size());
      frame_jacobian_translation(model, *r.data, lin, k_frame, J);
      const Eigen::Vector3d a = (r.data->output_rotation.block<3, 3>(0, 3 * k_frame) * tool_axis).normalized();
      j["tool_axis_ground"] = {a.x(), a.y(), a.z()};
      j["tool_point_modes"] = json::array();
      for (int m = 0; m < lin.size(); ++m) {
        const Eigen::Vector3d v = J * modes.shapes.col(m);
        const double total = v.squaredNorm(), axial = a.dot(v) * a.dot(v);
        const double in_plane = total > 0 ? (total - axial) / total : 0;
        j["tool_point_modes"].push_back({{"frequency_hz", modes.frequencies_hz(m)},
                                         {"motion_m", {v.x(), v.y(), v.z()}},
                                         {"cutting_plane_fraction", in_plane},
                                         {"cutting_plane", total == 0 ? "none" : in_plane >= 0.5 ? "in" : "out"}});
      }
      // the frame point's static stiffness: (J K⁻¹ Jᵀ)⁻¹ with the linearized K (gravity's part
      // included); null when K is singular (a coordinate nothing holds)
      const Eigen::FullPivLU<Eigen::MatrixXd> k_lu(lin.K);
      j["tool_point_stiffness"] =
          k_lu.isInvertible() ? stiffness_json(J * k_lu.solve(J.transpose())) : nlohmann::ordered_json(nullptr);
      if (!k_lu.isInvertible())
        warnings.push_back("the stiffness matrix is singular (a coordinate nothing holds): no tool-point stiffness");
    }
    j["residual_force"] = named(model, lin.retained, lin.residual);
    j["stiffness_asymmetry"] = modes.stiffness_asymmetry;
    j["warnings"] = warnings;
    for (const auto& w : warnings) std::cerr << "warning: " << w << "\n";
    std::cout << j.dump(2) << "\n";
  });
}

void add_frf_verb(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "frf", "3 x 3 receptance at an output frame (x, y, z direct and cross, m/N): DIR/frf.csv and DIR/frf.png");
  auto opt = std::make_shared<LinearOptions>();
  auto frame = std::make_shared<std::string>();
  auto grid = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>("results");
  auto axes = std::make_shared<std::string>("ground");
  auto zeta = std::make_shared<double>(std::nan(""));
  auto controller = std::make_shared<std::string>("continuous");
  add_linear_options(cmd, *opt);
  cmd->add_option("--frame", *frame, "output frame where the force acts and the motion is read (a model; required)");
  cmd->add_option("--controller", *controller, "a case: the PID in the closed loop, continuous (default), sampled or none");
  cmd->add_option("--freq", *grid, "frequency grid a:b:n (Hz, n points, linear)")->required();
  cmd->add_option("--axes", *axes, "axes of the 3 x 3 receptance: ground (default) or tool (the frame's)");
  cmd->add_option("--damping-ratio", *zeta, "modal damping ratio added to every mode (for models without damping)");
  cmd->add_option("--out", *out, "output directory (default: results)");
  cmd->callback([cmd, opt, frame, grid, out, axes, zeta, controller] {
    const FrequencyGrid g = parse_grid(*grid);
    if (cmd->count("--damping-ratio") && !(*zeta >= 0 && *zeta < 1)) throw UserError("--damping-ratio must be in [0, 1)");
    if (*axes != "ground" && *axes != "tool") throw UserError("--axes '" + *axes + "': give ground or tool");
    const Eigen::VectorXd f_hz =
        g.n == 1 ? Eigen::VectorXd(Eigen::VectorXd::Constant(1, g.a)) : Eigen::VectorXd(Eigen::VectorXd::LinSpaced(g.n, g.a, g.b));
    std::vector<Eigen::Matrix3cd> H(size_t(g.n));
    if (is_case_file(opt->state.model)) {  // the closed loop at the case's initial pose
      refuse_model_options(cmd, "frf");
      Eigen::Matrix3d R;
      std::string name;
      machining::ClosedLoop loop = case_closed_loop(opt->state.model, *controller, R, name);
      if (*axes == "tool") loop.C_point = R.transpose() * loop.C_point, loop.B_force = loop.B_force * R;
      machining::LoopFrfWorkspace ws(loop);
      for (int i = 0; i < g.n; ++i) machining::loop_receptance(loop, 2 * M_PI * f_hz(i), ws, H[size_t(i)]);
      write_frf(f_hz, H, *out, name + ", tool point, closed loop (" + *controller + "), " + *axes + " axes");
      return;
    }
    if (cmd->count("--controller")) throw UserError("--controller needs a robot case file, not a model");
    if (frame->empty()) throw UserError("--frame is required with a model: the output frame where the force acts");
    Linearized r = linearize_from_options(*opt);
    const Model& model = r.model;
    LinearSystem& lin = *r.lin;
    const int k = frame_index(model, *frame);
    for (const auto& w : equilibrium_warnings(model, lin)) std::cerr << "warning: " << w << "\n";
    if (!std::isnan(*zeta)) {  // the model's own damping plus zeta on every mode
      if (!(*zeta >= 0 && *zeta < 1)) throw UserError("--damping-ratio must be in [0, 1)");
      Modes modes(lin);
      compute_modes(lin, modes);
      add_modal_damping(lin, modes, *zeta);
    }
    Eigen::MatrixXd J(3, lin.size());
    frame_jacobian_translation(model, *r.data, lin, k, J);
    // tool axes: H_tool = R^T H R with R the frame's rotation at the linearized pose
    const Eigen::Matrix3d R = r.data->output_rotation.block<3, 3>(0, 3 * k);
    if (*axes == "tool") J = R.transpose() * J;
    FrfWorkspace ws(lin, 3);
    for (int i = 0; i < g.n; ++i) {
      receptance(lin, J, 2 * M_PI * f_hz(i), ws, ws.h);
      H[size_t(i)] = ws.h;
    }

    write_frf(f_hz, H, *out, model.name + ", frame " + *frame + ", " + *axes + " axes");
  });
}

}  // namespace

void add_linear_verbs(CLI::App& app) {
  add_modes_verb(app);
  add_frf_verb(app);
}

}  // namespace robomill::cli
