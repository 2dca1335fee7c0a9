#include "milling/simulation.hpp"

#include "stock/shaped_workpiece.hpp"

#include <cmath>

#include "core/error.hpp"
#include "integrators/generalized_alpha.hpp"
#include "milling/modal_tool.hpp"

namespace robomill::milling {

int steps_per_tooth_period(const ModalDynamics& modes, int teeth, double spindle_speed,
                           int steps_per_revolution, int steps_per_mode_period) {
  if (steps_per_revolution < 30)
    throw UserError("at least 30 steps per spindle revolution are needed (seed Section II.C), got " +
                    std::to_string(steps_per_revolution));
  const double w_max = modes.max_natural_frequency();
  const double tooth_period = 2 * M_PI / (teeth * spindle_speed);
  int by_rev = int(std::ceil(double(steps_per_revolution) / teeth));
  int by_mode = int(std::ceil(tooth_period * w_max / (2 * M_PI) * steps_per_mode_period));
  return std::max(by_rev, by_mode);
}

MillingResult run_milling(const MillingScenario& sc, bool record, const ChatterSettings& chatter,
                          const std::atomic<bool>* stop) {
  MillingResult out;
  out.model = std::make_unique<Model>(make_modal_tool_model(sc.modes));
  const Model& model = *out.model;
  const Tool tool = make_tool(sc.tool, sc.axial_depth, sc.max_disc_thickness);
  if (sc.steps_per_tooth_period < 1) throw UserError("steps per tooth period must be positive");
  const double tooth_period = 2 * M_PI / (tool.teeth * sc.spindle_speed);
  const int m = sc.steps_per_tooth_period;
  out.steps_per_tooth_period = m;
  out.step = tooth_period / m;
  // the workpiece model, chosen once
  stock::PlanarCut cut;
  cut.tool_frame = model.output_index("tcp");
  cut.force_inputs = {model.input_index("Fx"), model.input_index("Fy"), model.input_index("Fz")};
  cut.tool = sc.tool, cut.law = sc.law, cut.spindle_speed = sc.spindle_speed, cut.path = sc.path;
  cut.workpiece = sc.workpiece, cut.axial_depth = sc.axial_depth, cut.max_disc_thickness = sc.max_disc_thickness;
  if (sc.dexel && !sc.precut.empty()) throw UserError("the dexel stock takes a [path] over a [workpiece], not a precut straight cut");
  // a ball or bull nose, a tilted axis, a flute length or a tool without centre cutting: the
  // general edge model's workpiece (stock/shaped_workpiece.hpp); a plain flat end mill keeps the
  // row-aligned one
  const bool shaped = sc.shape.line != 0 || sc.lead != 0 || sc.tilt != 0;
  if (sc.dexel && shaped) {
    stock::ShapedTool st;
    const double R = 0.5 * sc.tool.diameter;
    const double L = sc.shape.flute_length > 0 ? sc.shape.flute_length : 2 * sc.tool.diameter;
    st.shape = stock::make_end_mill(sc.shape.shape, R, sc.shape.corner_radius, L);
    st.centre_cutting = sc.shape.centre_cutting, st.lead = sc.lead, st.tilt = sc.tilt;
    out.workpiece = stock::make_shaped_dexel_workpiece(model, cut, st, sc.resolution, sc.process.spindle_angle0);
  } else {
    out.workpiece = sc.dexel ? stock::make_dexel_workpiece(model, cut, sc.resolution, sc.process.spindle_angle0)
                             : stock::make_layered_workpiece(model, cut, sc.cell_size, sc.process, sc.precut);
  }
  stock::Workpiece& process = *out.workpiece;
  GeneralizedAlphaSettings gs;
  gs.step = out.step;
  gs.rho_infinity = sc.rho_infinity;
  GeneralizedAlpha integrator(model, gs);
  Eigen::VectorXd q = model.initial_q, qd = model.initial_qd, u = Eigen::VectorXd::Zero(model.nu);
  process.start(0, q, qd);
  integrator.initialize(0, q, qd, u, &process);
  Data data(model);
  const long steps = long(std::ceil(sc.duration / out.step - 1e-9));
  if (steps < 1) throw UserError("milling run duration must be positive");
  std::vector<double> signal, force;  // deflection and cutting force magnitudes, every step
  signal.reserve(steps + 1);
  force.reserve(steps + 1);
  if (record) {
    out.t.reserve(steps + 1), out.deflection.reserve(steps + 1);
    out.centre.reserve(steps + 1), out.force.reserve(steps + 1);
  }
  auto sample = [&](long i) {
    compute_outputs(model, data, integrator.time(), integrator.q(), integrator.qd());
    Eigen::Vector2d X = data.output_position.col(0).head<2>();
    signal.push_back(X.norm());
    force.push_back(process.accepted_force().norm());
    if (i % m == 0) out.samples.push_back(X);
    if (record) {
      out.t.push_back(integrator.time());
      out.deflection.push_back(X);
      out.centre.push_back(process.accepted_centre());
      out.force.push_back(process.accepted_force());
    }
  };
  sample(0);
  for (long i = 1; i <= steps; ++i) {
    if (stop && *stop) {
      out.interrupted = true;
      break;
    }
    try {
      integrator.step(i * out.step);
    } catch (const stock::CutRefused& e) {  // what the workpiece cannot cut: the rows so far are kept
      out.integration_failure = e.what();
      out.refused = true;
      break;
    } catch (const IntegrationFailure& e) {
      // Newton stalls when a violent vibration makes the teeth jump in and out of the cut within
      // a step; the run ends there and counts as chatter (reported as such).
      out.integration_failure = e.what();
      break;
    }
    sample(i);
  }
  // only whole tooth periods count for the spectrum
  signal.resize((signal.size() - 1) / m * m);
  force.resize(signal.size());
  ChatterSettings cs = chatter;
  if (cs.feed_per_tooth == 0) cs.feed_per_tooth = sc.path.feed_speed() * tooth_period;
  out.verdict = assess_chatter(out.samples, signal, force, m, cs);
  if (!out.integration_failure.empty() && !out.refused) out.verdict.chatter = true, out.verdict.kind = "diverged";
  out.failed_erasures = out.workpiece->failed_updates();
  return out;
}

}  // namespace robomill::milling
