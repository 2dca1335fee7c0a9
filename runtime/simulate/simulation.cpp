#include "simulate/simulation.hpp"
#include "simulate/number_text.hpp"

#include <atomic>
#include <charconv>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <thread>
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
#include "control/numerical_ik.hpp"

namespace robomill {
namespace {

// A streamed file is written as PATH.partial and takes its name once complete.
void close_and_rename(std::ofstream& out, const std::string& path) {
  out.close();
  if (!out) throw UserError(path + ".partial: cannot write (disk full?)");
  std::error_code ec;
  std::filesystem::rename(path + ".partial", path, ec);
  if (ec) throw UserError(path + ": cannot write the file (" + ec.message() + ")");
}

// Appends v as printf's "%.10g" would write it (simulate/number_text.hpp: the same text as
// std::to_chars with a precision, which was itself several times faster than snprintf, then a
// third of the paper's flexible milling case, and still a fifth of it).
void append_number(std::string& line, double v) { append_number_10g(line, v); }

class CsvWriter {
 public:
  // Rows go to PATH.partial (flushed every block, so a run killed hard still leaves them) and the
  // file takes its name in finish(): a reader of PATH never sees half a file. The numbers are
  // turned into text on a second thread, a block of rows at a time: on the paper's flexible
  // milling case (a row of 64 numbers every step) that text was a sixth of the run.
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
    out_.flush();
    width_ = size_t(1 + 2 * model.nq + 3 * model.nout + model.nu) + (columns_ ? columns_->column_names().size() : 0);
    filling_.reserve(block_rows * width_);
    writer_ = std::thread([this] { write_blocks(); });
  }
  ~CsvWriter() { stop_writer(); }
  void row(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Data& data,
           const Eigen::VectorXd& u) {
    filling_.push_back(t);
    filling_.insert(filling_.end(), q.data(), q.data() + q.size());
    filling_.insert(filling_.end(), qd.data(), qd.data() + qd.size());
    for (int k = 0; k < data.output_position.cols(); ++k)
      for (int i = 0; i < 3; ++i) filling_.push_back(data.output_position(i, k));
    filling_.insert(filling_.end(), u.data(), u.data() + u.size());
    if (columns_) {
      columns_->column_values(t, extra_);
      filling_.insert(filling_.end(), extra_.begin(), extra_.end());
    }
    if (++rows_ % block_rows == 0) hand_over();
  }
  long rows() const { return rows_; }
  void finish() {
    hand_over();
    stop_writer();
    if (failed_) throw UserError(path_ + ".partial: cannot write (disk full?)");
    close_and_rename(out_, path_);
  }

 private:
  static constexpr long block_rows = 256;
  // Waits until the writer has taken the previous block, then gives it this one.
  void hand_over() {
    if (filling_.empty()) return;
    std::unique_lock<std::mutex> lock(mutex_);
    taken_.wait(lock, [this] { return !pending_ready_; });
    pending_.swap(filling_);
    pending_ready_ = true;
    filling_.clear();
    ready_.notify_one();
  }
  void stop_writer() {
    if (!writer_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    ready_.notify_one();
    writer_.join();
  }
  void write_blocks() {
    std::vector<double> block;
    std::string text;
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        ready_.wait(lock, [this] { return pending_ready_ || done_; });
        if (!pending_ready_) return;  // done, nothing left
        block.swap(pending_);
        pending_ready_ = false;
      }
      taken_.notify_one();
      // at most 24 characters a number and its separator, 32 room for the last one's writing
      text.resize(block.size() * 24 + 32);
      char* p = text.data();
      for (size_t i = 0; i < block.size(); ++i) {
        p = write_number_10g(p, block[i]);
        *p++ = i % width_ == width_ - 1 ? '\n' : ',';
      }
      out_.write(text.data(), p - text.data());
      out_.flush();  // what is computed is on disk, should the run fail later
      if (!out_) failed_ = true;
    }
  }

  std::string path_;
  std::ofstream out_;
  const OutputColumns* columns_;
  std::vector<double> extra_, filling_, pending_;
  size_t width_ = 0;  // numbers a row, as the header has columns
  long rows_ = 0;
  std::thread writer_;
  std::mutex mutex_;
  std::condition_variable ready_, taken_;
  bool pending_ready_ = false, done_ = false;
  std::atomic<bool> failed_{false};
};

// DIR/frames.csv: every frame's origin (ground axes) and rotation vector per output row, from
// the model's frames() (a path independent of outputs()); or the same values as rows of float64
// (little-endian) in DIR/frames.bin, 8 bytes a value instead of about 12 of text. Written as
// PATH.partial and renamed in finish(), as the time series.
class FrameWriter {
 public:
  FrameWriter(const std::string& dir, const Model& model, bool binary)
      : path_((std::filesystem::path(dir) / (binary ? "frames.bin" : "frames.csv")).string()),
        out_(path_ + ".partial", binary ? std::ios::binary : std::ios::out), binary_(binary) {
    if (!out_) throw UserError(path_ + ".partial: cannot write");
    if (binary_) return;
    out_ << "t";
    for (const auto& f : model.frame_names)
      for (const char* c : {"_x", "_y", "_z", "_rx", "_ry", "_rz"}) out_ << "," << f << c;
    out_ << "\n";
  }
  void row(double t, const Data& data) {
    values_.assign(1, t);
    for (int k = 0; k < data.frame_position.cols(); ++k) {
      const Eigen::Vector3d r = control::rotation_vector(data.frame_rotation.block<3, 3>(0, 3 * k));
      for (int i = 0; i < 3; ++i) values_.push_back(data.frame_position(i, k));
      for (int i = 0; i < 3; ++i) values_.push_back(r[i]);
    }
    if (binary_) {
      out_.write(reinterpret_cast<const char*>(values_.data()), std::streamsize(values_.size() * sizeof(double)));
    } else {
      line_.clear();
      for (size_t i = 0; i < values_.size(); ++i) {
        if (i) line_ += ',';
        append_number(line_, values_[i]);
      }
      line_ += '\n';
      out_ << line_;
    }
    if (++rows_ % 256 == 0) out_.flush();
  }
  void finish() {
    close_and_rename(out_, path_);
  }

 private:
  std::string path_;
  std::ofstream out_;
  bool binary_;
  std::vector<double> values_;
  std::string line_;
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

void write_frames_json(const std::string& out_dir, const Model& model, bool binary) {
  Data data(model);
  Eigen::VectorXd q = model.initial_q;
  compute_frames(model, data, 0, q);  // the rest lengths are constants
  nlohmann::json j;
  j["model"] = model.name;
  j["model_hash"] = model.source_hash;
  j["file"] = binary ? "frames.bin" : "frames.csv";
  j["format"] = binary ? "float64 little-endian, one row of 1 + 6 x frames values per output row" : "csv";
  j["columns"] = "t, then per frame x, y, z (origin, ground axes, m) and rx, ry, rz (rotation vector, rad)";
  nlohmann::json list = nlohmann::json::array();
  for (int k = 0; k < model.nframes; ++k)
    list.push_back({{"name", model.frame_names[k]},
                    {"parent", model.frame_parents[k] < 0 ? std::string("ground") : model.frame_names[model.frame_parents[k]]},
                    {"rest_length", data.frame_rest_length[k]}});
  j["frames"] = list;
  j["outputs"] = model.output_names;
  write_file_atomically((std::filesystem::path(out_dir) / "frames.json").string(), j.dump(2) + "\n");
}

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
  if (spec.equilibrium && spec.equilibrium_inputs.empty())
    throw std::logic_error("run_simulation: [initial] equilibrium = true is solved by machining::apply_to_case first");
  Eigen::VectorXd q, qd;
  initial_state(model, spec, q, qd);
  TimeFunctionInputs case_inputs(model, spec);
  InputStack inputs;
  inputs.add(&case_inputs);
  if (extra) inputs.add(extra);
  LimitWatch watch(limits);
  inputs.add(&watch);
  const Eigen::VectorXd u0 = Eigen::VectorXd::Zero(model.nu);

  if (spec.record_frames && model.nframes == 0)
    throw UserError(spec.where("frames") + ": model " + model.name +
                    " does not describe its frames (a hand-written model): it has no frames.csv to record");
  fs::create_directories(out_dir);
  CsvWriter csv((fs::path(out_dir) / "timeseries.csv").string(), model, columns);
  Data data(model);
  std::unique_ptr<FrameWriter> frames;
  if (spec.record_frames) {
    // auto: binary above 2 million values (about 25 MB of text)
    const double values = (spec.duration / spec.output_step + 1) * 6.0 * model.nframes;
    const bool binary = spec.frames_format == "binary" || (spec.frames_format == "auto" && values > 2e6);
    for (const char* stale : {"frames.csv", "frames.bin"}) fs::remove(fs::path(out_dir) / stale);
    frames = std::make_unique<FrameWriter>(out_dir, model, binary);
    write_frames_json(out_dir, model, binary);
  }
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
    // A row's output columns and, when recorded, every frame (computed once: the output poses
    // come from the frames when every output is one).
    auto write_row = [&](double t_row, const Eigen::VectorXd& q_row, const Eigen::VectorXd& qd_row,
                         const Eigen::VectorXd& u_row) {
      compute_output_poses(model, data, t_row, q_row, qd_row);
      csv.row(t_row, q_row, qd_row, data, u_row);
      if (!frames) return;
      if (model.output_frames.empty()) compute_frames(model, data, t_row, q_row);
      frames->row(t_row, data);
    };
    write_row(0, q, qd, u_now);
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
      write_row(t, *qs, *qds, *us);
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
  summary.rows = csv.rows();
  csv.finish();
  if (frames) frames->finish();
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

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
    // steps whose Newton iteration failed and that sub-steps completed (GeneralizedAlphaSettings)
    j["recovered_steps"] = alpha->recovered_steps();
    j["recovery_substeps"] = alpha->substeps();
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
  if (columns)
    for (const auto& [key, text] : columns->summary_texts()) j[key] = text;
  write_file_atomically((fs::path(out_dir) / "summary.json").string(), j.dump(2) + "\n");
  return summary;
}

}  // namespace robomill
