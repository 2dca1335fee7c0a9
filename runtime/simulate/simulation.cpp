#include "simulate/simulation.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/files.hpp"
#include "integrators/cvode.hpp"
#include "integrators/generalized_alpha.hpp"
#include "core/sha256.hpp"

namespace robomill {
namespace {

class CsvWriter {
 public:
  // Rows go to PATH.partial (flushed as they come, so a run killed hard still leaves them) and
  // the file takes its name in finish(): a reader of PATH never sees half a file.
  CsvWriter(const std::string& path, const Model& model, const OutputColumns* columns)
      : path_(path), out_(path + ".partial"), columns_(columns) {
    if (!out_) throw UserError(path + ".partial: cannot write");
    out_ << "t";
    for (const auto& c : model.coordinate_names) out_ << "," << c;
    for (const auto& c : model.coordinate_names) out_ << "," << c << "_dot";
    for (const auto& o : model.output_names) out_ << "," << o << "_x," << o << "_y," << o << "_z";
    for (const auto& u : model.input_names) out_ << "," << u;
    if (columns_)
      for (const auto& c : columns_->column_names()) out_ << "," << c;
    out_ << "\n";
  }
  void row(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Data& data,
           const Eigen::VectorXd& u) {
    char buf[32];
    auto put = [&](double v) {
      std::snprintf(buf, sizeof buf, ",%.10g", v);
      out_ << buf;
    };
    std::snprintf(buf, sizeof buf, "%.10g", t);
    out_ << buf;
    for (int i = 0; i < q.size(); ++i) put(q[i]);
    for (int i = 0; i < qd.size(); ++i) put(qd[i]);
    for (int k = 0; k < data.output_position.cols(); ++k)
      for (int i = 0; i < 3; ++i) put(data.output_position(i, k));
    for (int i = 0; i < u.size(); ++i) put(u[i]);
    if (columns_) {
      columns_->column_values(t, extra_);
      for (double v : extra_) put(v);
    }
    out_ << "\n";
    // Keep what we have on disk, so a run that fails later still leaves its rows.
    if (++rows_ % 256 == 0) out_.flush();
  }
  long rows() const { return rows_; }
  void finish() {
    out_.close();
    if (!out_) throw UserError(path_ + ".partial: cannot write (disk full?)");
    std::error_code ec;
    std::filesystem::rename(path_ + ".partial", path_, ec);
    if (ec) throw UserError(path_ + ": cannot write the file (" + ec.message() + ")");
  }

 private:
  std::string path_;
  std::ofstream out_;
  const OutputColumns* columns_;
  std::vector<double> extra_;
  long rows_ = 0;
};

// Last in the inputs' stack: after each accepted step it ends the run when its limits say so.
// (It owns no input, so it changes nothing the integrator computes.)
struct RunStopped {
  const char* status;
};
class LimitWatch : public InputProvider {
 public:
  explicit LimitWatch(const RunLimits& limits)
      : limits_(limits),
        deadline_(std::chrono::steady_clock::now() +
                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                      std::chrono::duration<double>(limits.wall_seconds > 0 ? limits.wall_seconds : 1e9))) {}
  void evaluate(double, const Eigen::VectorXd&, const Eigen::VectorXd&, Eigen::VectorXd&) override {}
  void accept(double, const Eigen::VectorXd&, const Eigen::VectorXd&) override { check(); }
  void check() const {
    if (limits_.stop && limits_.stop->load(std::memory_order_relaxed)) throw RunStopped{"interrupted"};
    if (limits_.wall_seconds > 0 && std::chrono::steady_clock::now() > deadline_) throw RunStopped{"timeout"};
  }

 private:
  const RunLimits& limits_;
  std::chrono::steady_clock::time_point deadline_;
};

}  // namespace

std::string file_sha256(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::ostringstream text;
  text << in.rdbuf();
  return sha256_hex(text.str());
}

SimulationSummary run_simulation(const CaseSpec& spec, const Model& model, const std::string& out_dir,
                                 InputProvider* extra, const OutputColumns* columns, const RunLimits& limits) {
  namespace fs = std::filesystem;
  Eigen::VectorXd q, qd;
  initial_state(model, spec, q, qd);
  TimeFunctionInputs case_inputs(model, spec);
  InputStack inputs;
  inputs.add(&case_inputs);
  if (extra) inputs.add(extra);
  LimitWatch watch(limits);
  inputs.add(&watch);
  const Eigen::VectorXd u0 = Eigen::VectorXd::Zero(model.nu);

  fs::create_directories(out_dir);
  CsvWriter csv((fs::path(out_dir) / "timeseries.csv").string(), model, columns);
  Data data(model);
  SimulationSummary summary;
  const auto start = std::chrono::steady_clock::now();
  const long n_rows = static_cast<long>(std::floor(spec.duration / spec.output_step + 1e-9));

  std::unique_ptr<GeneralizedAlpha> alpha;
  std::unique_ptr<Cvode> cvode;
  double t = 0;
  const Eigen::VectorXd* qs = &q;
  const Eigen::VectorXd* qds = &qd;
  const Eigen::VectorXd* us = &u0;
  try {
    if (spec.integrator.method == "cvode") {
      cvode = std::make_unique<Cvode>(model, CvodeSettings{spec.integrator.relative_tolerance,
                                                            spec.integrator.absolute_tolerance,
                                                            spec.integrator.max_steps});
      cvode->initialize(0, q, qd, u0, &inputs);
    } else {
      GeneralizedAlphaSettings s;
      s.step = spec.integrator.step;
      s.rho_infinity = spec.integrator.rho_infinity;
      s.tolerance = spec.integrator.tolerance;
      s.max_iterations = spec.integrator.max_iterations;
      s.jacobian_refresh = spec.integrator.jacobian_refresh;
      alpha = std::make_unique<GeneralizedAlpha>(model, s);
      alpha->initialize(0, q, qd, u0, &inputs);
      qs = &alpha->q();
      qds = &alpha->qd();
      us = &alpha->inputs();
    }
    Eigen::VectorXd u_now = u0;
    inputs.evaluate(0, q, qd, u_now);
    compute_outputs(model, data, 0, q, qd);
    csv.row(0, q, qd, data, u_now);
    for (long k = 1; k <= n_rows; ++k) {
      const double t_out = k * spec.output_step;
      if (cvode) {
        cvode->advance(t_out);
        t = cvode->time();
        qs = &cvode->q();
        qds = &cvode->qd();
        us = &cvode->inputs();
      } else {
        while (alpha->time() < t_out - 1e-12 * std::max(1.0, t_out)) alpha->step(t_out);
        t = alpha->time();
      }
      compute_outputs(model, data, t, *qs, *qds);
      csv.row(t, *qs, *qds, data, *us);
      if (limits.progress) limits.progress(t);
      watch.check();
    }
    summary.status = "complete";
  } catch (const IntegrationFailure& e) {
    summary.status = "incomplete";
    summary.message = e.what();
  } catch (const RunStopped& e) {
    summary.status = e.status;
    summary.message = summary.status == "timeout" ? "stopped after the run's time limit" : "stopped by a signal";
  }
  summary.end_time = cvode ? cvode->time() : alpha ? alpha->time() : 0;
  summary.steps = cvode ? cvode->steps() : alpha ? alpha->steps() : 0;
  summary.iterations = alpha ? alpha->iterations() : 0;
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary.rows = csv.rows();
  csv.finish();

  nlohmann::json j;
  j["case"] = fs::path(spec.file).filename().string();
  j["model"] = model.name;
  j["model_hash"] = model.source_hash;
  j["integrator"] = {{"method", spec.integrator.method}};
  if (alpha) {
    j["integrator"]["step"] = spec.integrator.step;
    j["integrator"]["rho_infinity"] = spec.integrator.rho_infinity;
    j["newton_iterations"] = summary.iterations;
    j["jacobian_evaluations"] = alpha->jacobian_evaluations();
  } else {
    j["integrator"]["relative_tolerance"] = spec.integrator.relative_tolerance;
    j["integrator"]["absolute_tolerance"] = spec.integrator.absolute_tolerance;
  }
  j["duration"] = spec.duration;
  j["end_time"] = summary.end_time;
  j["steps"] = summary.steps;
  j["rows"] = summary.rows;
  j["wall_time_s"] = summary.wall_seconds;
  j["status"] = summary.status;
  j["case_hash"] = file_sha256(spec.file);
  if (summary.status == "timeout") j["run_timeout_s"] = limits.wall_seconds;
  if (!summary.message.empty()) j["message"] = summary.message;
  if (columns)
    for (const auto& [key, value] : columns->summary_values()) j[key] = value;
  write_file_atomically((fs::path(out_dir) / "summary.json").string(), j.dump(2) + "\n");
  return summary;
}

}  // namespace robomill
