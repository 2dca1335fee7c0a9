#include "batch/sweep.hpp"

#include <toml++/toml.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <thread>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>

#include "batch/sweep_mpi.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "core/registry.hpp"
#include "core/stop.hpp"
#include "core/toml_input.hpp"
#include "core/files.hpp"
#include "machining/robot_machining.hpp"
#include "simulate/case_file.hpp"
#include "core/sha256.hpp"
#include "simulate/simulation.hpp"

namespace robomill::batch {
namespace fs = std::filesystem;

namespace {

// A whole-string number, or false.
bool parse_number(const std::string& text, double& value) {
  const char* begin = text.c_str();
  char* end = nullptr;
  value = std::strtod(begin, &end);
  return end != begin && *end == '\0' && std::isfinite(value);
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  size_t start = 0;
  for (;;) {
    const size_t at = text.find(separator, start);
    parts.push_back(text.substr(start, at == std::string::npos ? std::string::npos : at - start));
    if (at == std::string::npos) return parts;
    start = at + 1;
  }
}

}  // namespace

Axis parse_axis(const std::string& text) {
  const size_t eq = text.find('=');
  auto bad = [&](const std::string& why) {
    throw UserError("--vary must be KEY=FIRST:LAST:COUNT, KEY=FIRST:LAST:COUNT:log or KEY=V1,V2,... (a dotted "
                    "key of the case, e.g. milling.axial_depth=1e-5:5e-5:5), got '" + text + "'" +
                    (why.empty() ? "" : ": " + why));
  };
  if (eq == std::string::npos || eq == 0) bad("");
  Axis a;
  a.key = text.substr(0, eq);
  const std::string spec = text.substr(eq + 1);
  if (spec.find(':') == std::string::npos) {  // a list
    for (const auto& part : split(spec, ',')) {
      double v;
      if (!parse_number(part, v)) bad("'" + part + "' is not a number");
      a.values.push_back(v);
    }
    return a;
  }
  const auto parts = split(spec, ':');
  double first, last, count_value;
  if (parts.size() < 3 || parts.size() > 4 || !parse_number(parts[0], first) || !parse_number(parts[1], last) ||
      !parse_number(parts[2], count_value) || count_value < 1 || count_value != std::floor(count_value) ||
      count_value > 1e6)
    bad("");
  const bool geometric = parts.size() == 4;
  if (geometric && parts[3] != "log") bad("the fourth field can only be 'log'");
  if (geometric && !(first > 0 && last > 0)) bad("a log axis needs FIRST > 0 and LAST > 0");
  const int count = int(count_value);
  for (int i = 0; i < count; ++i) {
    const double f = count == 1 ? 0.0 : double(i) / (count - 1);
    a.values.push_back(i == count - 1 && count > 1 ? last
                       : geometric                  ? first * std::pow(last / first, f)
                                                    : first + (last - first) * f);
  }
  return a;
}

void parse_shard(const std::string& text, int& index, int& count) {
  const auto parts = split(text, '/');
  double i, n;
  if (parts.size() != 2 || !parse_number(parts[0], i) || !parse_number(parts[1], n) || i != std::floor(i) ||
      n != std::floor(n) || n < 1 || i < 0 || i >= n || n > 1e6)
    throw UserError("--shard must be I/N with 0 <= I < N (e.g. $SLURM_ARRAY_TASK_ID/8), got '" + text + "'");
  index = int(i), count = int(n);
}

namespace {

// Sets root[a.b.c] = value, creating the tables on the way; an existing non-table on the way is
// an error.
void set_key(toml::table& root, const std::string& key, double value, const std::string& file) {
  toml::table* t = &root;
  size_t start = 0;
  for (;;) {
    const size_t dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw UserError("--vary: '" + key + "' is not a dotted key");
    if (dot == std::string::npos) {
      const toml::node* old = t->get(part);
      if (old && !old->is_number())
        throw UserError(file + ":" + std::to_string(toml_line(*old)) + ": --vary " + key + ": '" + part +
                        "' is not a number in the case");
      t->insert_or_assign(part, value);
      return;
    }
    toml::node* n = t->get(part);
    if (!n) {
      t->insert_or_assign(part, toml::table{});
      n = t->get(part);
    }
    if (!n->is_table())
      throw UserError(file + ":" + std::to_string(toml_line(*n)) + ": --vary " + key + ": '" + part + "' is not a table");
    t = n->as_table();
    start = dot + 1;
  }
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace


namespace {

using nlohmann::json;
constexpr const char* manifest_format = "robomill sweep 1";

std::string run_name(size_t r) {
  char name[32];
  std::snprintf(name, sizeof name, "%04zu", r);
  return name;
}

// Everything a rank needs to run any run of the sweep, checked before a run starts.
struct SweepPlan {
  std::vector<std::string> texts;   // each run's case.toml
  std::vector<std::string> hashes;  // sha256 of each text
  std::vector<CaseSpec> specs;
  std::vector<machining::MachiningSpec> machining_specs;
  std::vector<Model> models;
  json manifest;
};

// The axes' values of run r (the last axis varies fastest).
std::vector<double> run_values(const json& axes, size_t r) {
  std::vector<double> values(axes.size());
  for (size_t k = axes.size(); k-- > 0;) {
    const auto& v = axes[k]["values"];
    values[k] = v[r % v.size()].get<double>();
    r /= v.size();
  }
  return values;
}

json axes_json(const std::vector<Axis>& axes) {
  json a = json::array();
  for (const auto& axis : axes) a.push_back({{"key", axis.key}, {"values", axis.values}});
  return a;
}

// A mistake found in a staged run's case file, told of the sweep's case and the run's values:
// "CASE.toml, run 3 (parameters.L=2): line 14 of its case file: ..."
std::string for_run(std::string message, const fs::path& staged, size_t r, const std::vector<Axis>& axes,
                    const std::vector<double>& values, const std::string& case_file) {
  std::ostringstream where;
  where.precision(10);
  where << case_file << ", run " << r << " (";
  for (size_t k = 0; k < axes.size(); ++k) where << (k ? ", " : "") << axes[k].key << "=" << values[k];
  where << ")";
  const std::string path = staged.string();
  if (message.compare(0, path.size() + 1, path + ":") == 0) {
    const size_t colon = message.find(':', path.size() + 1);
    const std::string line = message.substr(path.size() + 1, colon - path.size() - 1);
    if (colon != std::string::npos && !line.empty() && line.find_first_not_of("0123456789") == std::string::npos)
      return where.str() + ": line " + line + " of its case file:" + message.substr(colon + 1);
    return where.str() + ":" + message.substr(path.size() + 1);
  }
  return where.str() + ": " + message;
}

SweepPlan plan_sweep(const std::string& case_file, const std::vector<Axis>& axes, const SweepSettings& settings,
                     int rank) {
  toml::table root = parse_case_file(case_file);
  // the runs live elsewhere: a model file named relative to the case is made absolute
  if (auto model = root["model"].value<std::string>(); model && model->find(".toml") != std::string::npos) {
    fs::path p(*model);
    if (p.is_relative()) p = fs::absolute(fs::path(case_file).parent_path() / p).lexically_normal();
    root.insert_or_assign("model", p.string());
  }
  // and so is a G-code program named relative to it
  if (toml::table* trajectory = root["trajectory"].as_table())
    if (auto program = (*trajectory)["toolpath"].value<std::string>()) {
      fs::path p(*program);
      if (p.is_relative()) p = fs::absolute(fs::path(case_file).parent_path() / p).lexically_normal();
      trajectory->insert_or_assign("toolpath", p.string());
    }
  // checked on the parsed case first, where the nodes still know their lines
  for (const auto& a : axes) set_key(root, a.key, a.values.front(), case_file);
  size_t total = 1;
  for (const auto& a : axes) total *= a.values.size();
  if (total > 1000000) throw UserError("sweep: " + std::to_string(total) + " runs is more than a million");

  // Every run's case file is written into a staging directory and read back before anything
  // runs: a mistake in any grid point leaves OUT as it was.
  SweepPlan plan;
  plan.manifest = {{"format", manifest_format},
                   {"case", fs::absolute(case_file).lexically_normal().string()},
                   {"axes", axes_json(axes)},
                   {"summary_only", settings.summary_only},
                   {"runs", total}};
  const json& axes_j = plan.manifest["axes"];
  // in the node's temporary directory (a process killed here leaves nothing in OUT's file
  // system), unique to the process also when the temporary directory is shared
  char host[256] = "host";
  ::gethostname(host, sizeof host - 1);
  const fs::path staging = fs::temp_directory_path() / ("robomill-sweep-staging-" + std::string(host) + "-" +
                                                        std::to_string(::getpid()) + "-" + std::to_string(rank));
  fs::remove_all(staging);
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{staging};
  fs::create_directories(staging);
  plan.texts.resize(total);
  plan.hashes.resize(total);
  plan.specs.resize(total);
  plan.machining_specs.resize(total);
  for (size_t r = 0; r < total; ++r) {
    toml::table t = root;
    const std::vector<double> values = run_values(axes_j, r);
    for (size_t k = 0; k < axes.size(); ++k) set_key(t, axes[k].key, values[k], case_file);
    // --summary-only: one output row, at the run's end. The end is the case's duration once every
    // default is applied (a G-code case without one lasts its program's time and 0.2 s), so the case
    // is read first and its duration and output step set from what it read.
    for (int pass = settings.summary_only ? 0 : 1; pass < 2; ++pass) {
      if (pass == 1 && settings.summary_only) {
        // both written, so that they read back equal however the text rounds them
        t.insert_or_assign("duration", plan.specs[r].duration);
        t.insert_or_assign("output_step", plan.specs[r].duration);
      }
      std::ostringstream body;
      body << "# run " << r << " of the sweep of " << fs::path(case_file).filename().string() << "\n" << t << "\n";
      plan.texts[r] = body.str();
      plan.hashes[r] = sha256_hex(plan.texts[r]);
      const fs::path file = staging / (run_name(r) + ".toml");
      write_file_atomically(file.string(), plan.texts[r]);
      try {
        plan.specs[r] = read_case_file(file.string());
        plan.machining_specs[r] = machining::read_machining(plan.specs[r].file);
        machining::apply_to_case(plan.machining_specs[r], plan.specs[r]);
      } catch (const UserError& e) {
        throw UserError(for_run(e.what(), file, r, axes, values, case_file), e.exit_code);
      }
    }
  }
  plan.manifest["run_case_hashes"] = plan.hashes;
  // one load per distinct model (a model file compiles once); each run configures its copy, and
  // every name of every run is checked here
  std::map<std::string, Model> loaded;
  plan.models.reserve(total);
  for (size_t r = 0; r < total; ++r) {
    auto it = loaded.find(plan.specs[r].model);
    if (it == loaded.end()) it = loaded.emplace(plan.specs[r].model, load_model(plan.specs[r].model)).first;
    try {
      plan.models.push_back(configure_case_model(plan.specs[r], it->second));
      if (!plan.machining_specs[r].empty())
        machining::RobotMachining check(plan.machining_specs[r], plan.specs[r], plan.models[r]);
    } catch (const UserError& e) {
      throw UserError(for_run(e.what(), plan.specs[r].file, r, axes, run_values(axes_j, r), case_file), e.exit_code);
    }
  }
  return plan;
}

json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return nullptr;
  json j = json::parse(in, nullptr, false);
  return j.is_discarded() ? json(nullptr) : j;
}

// Run r's summary in OUT if it is there and of the same case, else null.
json run_summary(const fs::path& out, size_t r, const std::string& hash) {
  json s = read_json(out / "runs" / run_name(r) / "summary.json");
  if (!s.is_object() || s.value("case_hash", "") != hash) return nullptr;
  return s;
}

// A run already done is kept unless it may come out otherwise now: an error, a stop, or a time
// limit shorter than the one asked for now.
bool keep_run(const json& summary, double run_timeout) {
  const std::string status = summary.value("status", "");
  if (status == "complete" || status == "incomplete") return true;
  if (status == "timeout") return run_timeout > 0 && summary.value("run_timeout_s", 0.0) >= run_timeout;
  return false;
}

// "case.toml, 6 runs over parameters.L = 1..2 (3 values), duration = 1..5 (2 values)"
std::string describe(const json& manifest) {
  std::ostringstream text;
  text.precision(6);
  text << fs::path(manifest.value("case", "?")).filename().string() << ", " << manifest.value("runs", 0)
       << " runs over ";
  bool first = true;
  for (const auto& a : manifest.value("axes", json::array())) {
    const auto& v = a["values"];
    text << (first ? "" : ", ") << a.value("key", "") << " = " << v.front().get<double>() << ".."
         << v.back().get<double>() << " (" << v.size() << " values)";
    first = false;
  }
  if (manifest.value("summary_only", false)) text << ", --summary-only";
  return text.str();
}

// Two processes on the same runs would undo each other's work: a whole sweep holds OUT/.lock
// exclusively, a shard holds it shared and its own OUT/.lock-I-of-N exclusively, for as long as the
// returned descriptors are open. (Where the file system has no locks, nothing is checked.)
class OutLock {
 public:
  OutLock() = default;
  OutLock(const OutLock&) = delete;
  OutLock& operator=(const OutLock&) = delete;
  ~OutLock() {
    for (int fd : fds_) ::close(fd);
  }
  void take(const fs::path& file, bool exclusive, const std::string& who) {
    const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) return;
    if (::flock(fd, (exclusive ? LOCK_EX : LOCK_SH) | LOCK_NB) != 0 && errno == EWOULDBLOCK) {
      ::close(fd);
      throw UserError(who + " is being written by another robomill sweep now; wait for it to end (or stop it)");
    }
    fds_.push_back(fd);
  }

 private:
  std::vector<int> fds_;
};

// Checks OUT against the sweep, writes the manifest, returns the runs still to do (of this shard).
std::vector<size_t> prepare_out(const fs::path& out, const SweepPlan& plan, const SweepSettings& settings,
                                int& kept, int& kept_failed, OutLock& lock) {
  const fs::path manifest_path = out / "sweep.json";
  fs::create_directories(out);
  const bool sharded = settings.shard_count > 1;
  lock.take(out / ".lock", !sharded, out.string());
  if (sharded)
    lock.take(out / (".lock-" + std::to_string(settings.shard_index) + "-of-" + std::to_string(settings.shard_count)),
              true, out.string() + " (shard " + std::to_string(settings.shard_index) + "/" +
                        std::to_string(settings.shard_count) + ")");
  if (settings.fresh) {
    if (settings.resume) throw UserError("--fresh and --resume contradict each other");
    if (settings.shard_count > 1) throw UserError("--fresh with --shard would remove the other shards' runs");
    fs::remove_all(out / "runs");
    fs::remove(manifest_path);
    fs::remove(out / "sweep.csv");
    fs::remove(out / "summary.json");
  }
  json old = read_json(manifest_path);
  // a shard that started a moment earlier may have written the manifest and runs/ meanwhile
  if (old.is_null() && fs::exists(out / "runs")) old = read_json(manifest_path);
  if (!old.is_null()) {
    const bool same = old.value("format", "") == manifest_format && old["axes"] == plan.manifest["axes"] &&
                      old["run_case_hashes"] == plan.manifest["run_case_hashes"];
    if (!same)
      throw UserError(out.string() + " holds another sweep (" + describe(old) + "; this one is " +
                      describe(plan.manifest) + "): give another --out, or --fresh to replace it");
  } else {
    if (fs::exists(manifest_path))
      throw UserError(manifest_path.string() + ": not a sweep manifest; give another --out or remove it");
    if (settings.resume) throw UserError("--resume: " + out.string() + " holds no sweep (no sweep.json)");
    if (fs::exists(out / "runs") || fs::exists(out / "sweep.csv"))
      throw UserError(out.string() + " holds runs of a sweep without sweep.json (an older robomill); give another "
                      "--out, or --fresh to replace it");
    // the same text from every shard: whichever rename comes last, the manifest is the same
    write_file_atomically(manifest_path.string(), plan.manifest.dump(1) + "\n");
  }
  fs::create_directories(out / "runs");
  std::vector<size_t> todo;
  kept = kept_failed = 0;
  for (size_t r = 0; r < plan.texts.size(); ++r) {
    if (int(r % settings.shard_count) != settings.shard_index) continue;
    const json s = run_summary(out, r, plan.hashes[r]);
    if (!s.is_null() && keep_run(s, settings.run_timeout)) {
      ++kept;
      if (s.value("status", "") != "complete") ++kept_failed;
    } else {
      todo.push_back(r);
    }
  }
  return todo;
}

// One run in OUT/runs/.NNNN.partial, renamed to OUT/runs/NNNN when it is done: a run directory is
// either whole or absent, whenever the process is killed.
mpi::RunOutcome execute_run(size_t r, const SweepPlan& plan, const fs::path& out, const SweepSettings& settings) {
  const fs::path final_dir = out / "runs" / run_name(r);
  const fs::path partial = out / "runs" / ("." + run_name(r) + ".partial");
  std::error_code ec;
  CaseSpec spec = plan.specs[r];
  machining::MachiningSpec machining_spec = plan.machining_specs[r];
  spec.file = machining_spec.file = (partial / "case.toml").string();
  std::string status;
  try {
    fs::remove_all(partial, ec);
    fs::create_directories(partial);
    write_file_atomically(spec.file, plan.texts[r]);
    RunLimits limits;
    limits.wall_seconds = settings.run_timeout;
    limits.stop = &stop_requested();
    std::unique_ptr<machining::RobotMachining> job;
    if (!machining_spec.empty())
      job = std::make_unique<machining::RobotMachining>(machining_spec, spec, plan.models[r]);
    const SimulationSummary s = run_simulation(spec, plan.models[r], partial.string(),
                                               job ? job->inputs() : nullptr, job.get(), limits);
    if (job) job->write_outputs(partial.string());
    status = s.status;
  } catch (const std::exception& e) {
    status = "error";
    const json j = {{"case", "case.toml"}, {"status", "error"}, {"message", e.what()}, {"case_hash", plan.hashes[r]}};
    try {
      write_file_atomically((partial / "summary.json").string(), j.dump(2) + "\n");
    } catch (const std::exception&) {
      // nothing can be written there: the run stays undone, and is redone next time
    }
  }
  // an interrupted run is kept as such (rows, "status": "interrupted"): the sweep's table tells it
  // from the runs never started, and a resume redoes it (keep_run)
  fs::remove_all(final_dir, ec);
  fs::rename(partial, final_dir, ec);
  if (ec) {  // (another process on the same run, a full disk: it stays undone, `not run`)
    std::fprintf(stderr, "sweep: run %zu: cannot move %s to %s (%s)\n", r, partial.string().c_str(),
                 final_dir.string().c_str(), ec.message().c_str());
    return mpi::RunOutcome::failed;
  }
  return status == "complete"      ? mpi::RunOutcome::complete
         : status == "interrupted" ? mpi::RunOutcome::interrupted
                                   : mpi::RunOutcome::failed;
}

void print_number(std::ostream& csv, const json& v) {
  if (v.is_number_integer())
    csv << v.get<long long>();
  else
    csv << v.get<double>();
}

// OUT/sweep.csv from the manifest and the runs' summaries (written when `write`), and the counts
// over the runs r with r % shard_count == shard_index.
SweepResult tally(const fs::path& out, const json& manifest, bool write, int shard_index = 0,
                  int shard_count = 1) {
  const json& axes = manifest["axes"];
  const auto& hashes = manifest["run_case_hashes"];
  const size_t total = hashes.size();
  // the timing and the integrator's end are columns of their own; the other numbers follow by name
  static const std::set<std::string> not_numbers = {"duration", "end_time", "wall_time_s", "run_timeout_s"};
  std::vector<json> summaries(total);
  std::set<std::string> number_names;
  SweepResult result;
  for (size_t r = 0; r < total; ++r) {
    if (!write && int(r % shard_count) != shard_index) continue;
    summaries[r] = run_summary(out, r, hashes[r].get<std::string>());
    if (summaries[r].is_null()) continue;
    for (const auto& [k, v] : summaries[r].items())
      if (v.is_number() && !not_numbers.count(k)) number_names.insert(k);
  }
  std::ostringstream csv;
  csv.precision(10);
  csv << "run";
  for (const auto& a : axes) csv << ',' << csv_field(a["key"].get<std::string>());
  csv << ",status,end_time_s,wall_time_s";
  for (const auto& k : number_names) csv << ',' << k;
  csv << ",message\n";
  for (size_t r = 0; r < total; ++r) {
    if (int(r % shard_count) != shard_index) continue;
    ++result.runs;
    const json& s = summaries[r];
    const std::string status = s.is_null() ? "not run" : s.value("status", "?");
    if (status == "complete")
      ++result.complete;
    else if (s.is_null())
      ++result.not_run;
    else if (status == "interrupted")
      ++result.interrupted_runs;
    else
      ++result.failed;
    csv << r;
    for (double v : run_values(axes, r)) csv << ',' << v;
    csv << ',' << status << ',';
    if (!s.is_null()) {
      if (s.contains("end_time")) print_number(csv, s["end_time"]);
      csv << ',';
      if (s.contains("wall_time_s")) print_number(csv, s["wall_time_s"]);
    } else {
      csv << ',';
    }
    for (const auto& k : number_names) {
      csv << ',';
      if (!s.is_null() && s.contains(k) && s[k].is_number()) print_number(csv, s[k]);
    }
    csv << ',' << csv_field(s.is_null() ? "" : s.value("message", "")) << '\n';
  }
  if (write) {
    write_file_atomically((out / "sweep.csv").string(), csv.str());
    result.wrote_csv = true;
  }
  return result;
}

// OUT/summary.json: the sweep's status and counts, written with sweep.csv (last: a reader that
// finds it finds the table it describes).
void write_sweep_summary(const fs::path& out, const SweepResult& r, const std::string& status) {
  const json j = {{"sweep", "sweep.json"}, {"table", "sweep.csv"},       {"status", status},
                  {"runs", r.runs},         {"complete", r.complete},     {"failed", r.failed},
                  {"interrupted", r.interrupted_runs}, {"not_run", r.not_run}};
  write_file_atomically((out / "summary.json").string(), j.dump(2) + "\n");
}

std::string sweep_status(const SweepResult& r, bool stopped) {
  return stopped || r.interrupted_runs > 0 ? "interrupted" : r.complete == r.runs ? "complete" : "incomplete";
}

double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct MpiSession {
  mpi::World world = mpi::start();
  ~MpiSession() { mpi::finish(); }
};

}  // namespace

SweepResult run_sweep(const std::string& case_file, const std::vector<Axis>& axes, const std::string& out_dir,
                      const SweepSettings& settings) {
  const auto started = std::chrono::steady_clock::now();
  const double cpu_at_start = process_cpu_seconds();
  if (axes.empty()) throw UserError("sweep: give at least one --vary KEY=FIRST:LAST:COUNT");
  for (size_t i = 0; i < axes.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (axes[i].key == axes[j].key)
        throw UserError("--vary " + axes[i].key + " is given twice (give one axis its values as a list: --vary " +
                        axes[i].key + "=V1,V2,...)");
  if (settings.shard_count < 1 || settings.shard_index < 0 || settings.shard_index >= settings.shard_count)
    throw UserError("--shard I/N needs 0 <= I < N");
  if (!(settings.run_timeout >= 0)) throw UserError("--run-timeout must be a positive number of seconds");
  const MpiSession session;
  const mpi::World& world = session.world;
  if (world.size > 1 && settings.shard_count > 1)
    throw UserError("--shard and mpirun are two ways of splitting a sweep: use one of them");
  const fs::path out(out_dir);
  // Every rank checks the sweep, rank 0 alone looks at OUT; under MPI no rank goes on unless all
  // can (a rank left waiting for the others would hang the job).
  SweepPlan plan;
  OutLock lock;
  std::string failure;
  int failure_code = 2;
  std::vector<size_t> todo;
  int kept = 0, kept_failed = 0;
  try {
    plan = plan_sweep(case_file, axes, settings, world.rank);
    if (world.rank == 0) todo = prepare_out(out, plan, settings, kept, kept_failed, lock);
  } catch (const UserError& e) {
    if (world.size == 1) throw;
    failure = e.what(), failure_code = e.exit_code;
  } catch (const std::exception& e) {  // (a file system error)
    if (world.size == 1) throw;
    failure = e.what(), failure_code = 1;
  }
  bool first_go = true;
  if (!mpi::agree(world, failure.empty(), &first_go)) {
    // the message once: rank 0's, or that of a rank that alone could not go on
    const bool say = world.rank == 0 || (first_go && !failure.empty());
    throw UserError(say ? (world.rank == 0 ? "" : "rank " + std::to_string(world.rank) + ": ") + failure : "",
                    failure.empty() ? 2 : failure_code);
  }

  SweepResult result;
  result.ranks = world.size;
  result.rank = world.rank;
  const size_t in_shard = (plan.texts.size() + settings.shard_count - 1 - settings.shard_index) / settings.shard_count;
  ProgressLine progress(settings.shard_count > 1 ? "sweep shard " + std::to_string(settings.shard_index) + "/" +
                                                        std::to_string(settings.shard_count)
                                                  : "sweep",
                        double(in_shard), "runs", !settings.quiet && world.rank == 0, kept);
  std::atomic<int> ran{0}, failures{kept_failed};
  auto on_done = [&](size_t, mpi::RunOutcome outcome) {
    const int done = ++ran;
    if (outcome == mpi::RunOutcome::interrupted) return;  // not done: the sweep is ending
    if (outcome == mpi::RunOutcome::failed) ++failures;
    progress.update(kept + done, failures.load());
  };
  auto run_one = [&](size_t r) { return execute_run(r, plan, out, settings); };
  if (world.size > 1) {
    result.mpi_wait_per_run = mpi::distribute(world, todo, run_one, on_done, stop_requested());
  } else {
    std::atomic<size_t> next{0};
    auto work = [&] {
      for (size_t i; !stop_requested() && (i = next++) < todo.size();) {
        const mpi::RunOutcome outcome = run_one(todo[i]);
        if (outcome != mpi::RunOutcome::abandoned) on_done(todo[i], outcome);
      }
    };
    std::vector<std::thread> pool;
    const int threads = std::max(1, std::min<int>(settings.threads, int(todo.size())));
    for (int i = 1; i < threads; ++i) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
  }
  progress.finish();
  if (world.rank == 0) {
    const SweepResult counts =
        tally(out, plan.manifest, settings.shard_count == 1, settings.shard_index, settings.shard_count);
    result.runs = counts.runs, result.complete = counts.complete, result.failed = counts.failed;
    result.not_run = counts.not_run, result.wrote_csv = counts.wrote_csv;
    result.interrupted_runs = counts.interrupted_runs;
    if (result.wrote_csv) write_sweep_summary(out, result, sweep_status(result, stop_requested()));
  }
  result.kept = kept;
  result.ran = ran;
  result.interrupted = stop_requested();
  result.cpu_seconds = process_cpu_seconds() - cpu_at_start;
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

SweepResult collect_sweep(const std::string& out_dir) {
  const auto started = std::chrono::steady_clock::now();
  const fs::path out(out_dir);
  const json manifest = read_json(out / "sweep.json");
  if (!manifest.is_object() || manifest.value("format", "") != manifest_format || !manifest.contains("axes") ||
      !manifest.contains("run_case_hashes"))
    throw UserError("--collect: " + (out / "sweep.json").string() + " is missing or not a sweep manifest");
  SweepResult result = tally(out, manifest, true);
  write_sweep_summary(out, result, sweep_status(result, false));
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace robomill::batch
