#pragma once
// Stability lobes of a milling case file (`robomill lobes`, `robomill.lobes`): the case's straight
// cut and modal tool, a list of spindle speeds and one of four methods (ZOA, SDM, FDM, time
// domain). Planned first (every value checked, nothing computed), then run a block of speeds at a
// time so that a caller can show progress and stop between blocks.
#include <Eigen/Dense>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "milling/case_file.hpp"
#include "milling/frf_file.hpp"
#include "milling/lobes.hpp"
#include "milling/lobes_time_domain.hpp"

namespace robomill::milling {

enum class LobesMethod { zoa, sdm, fdm, time_domain };

struct LobesPlan {
  MillingCase milling_case;
  LobesMethod method = LobesMethod::sdm;
  std::string method_name;
  std::vector<double> spindle_speed_rpm;
  double depth_max = 0;  // m
  StabilityProblem problem;                           // zoa, sdm, fdm
  std::optional<StraightCut> cut;                     // time domain
  std::optional<TimeDomainSettings> time_domain;      // time domain
  std::optional<MeasuredFrf> frf;                     // zoa on a measured FRF instead of the modes
};

// The most spindle speeds one run takes (each is an eigenvalue search or time-domain runs).
constexpr int max_lobe_speeds = 100000;

// How the caller calls the three arguments, for the messages (the CLI's flags, Python's names).
struct LobesArgumentNames {
  std::string speeds = "speeds_rpm", depth_max = "depth_max", method = "method", frf = "frf";
};

// UserError (exit 2) for a method other than time-domain, sdm, fdm or zoa, a depth_max that is not
// positive (or above 1 m in the time domain), no speed or more than max_lobe_speeds, a speed outside
// (0, 1e6] rpm, and anything
// the case file or a time-domain run of it at the slowest speed and deepest cut refuses.
// `frf_file` (zoa only): a measured FRF CSV (frf_file.hpp) whose in-plane block replaces the
// case's modes; the case gives the cut.
LobesPlan plan_lobes(const std::string& case_file, const std::vector<double>& spindle_speed_rpm,
                     double depth_max, const std::string& method, const LobesArgumentNames& names = {},
                     const std::string& frf_file = "");

struct CaseLobes {
  std::vector<double> spindle_speed_rpm;  // the speeds done, in order
  std::vector<double> critical_depth;     // m; depth_max when the cut is stable up to it
  std::vector<std::string> bifurcation;   // none, hopf or flip (zoa: none)
  // sdm and fdm: the spectral radius of the delay map on the speeds done x depths grid
  std::vector<double> depths;
  Eigen::MatrixXd spectral_radius;
  // time domain: the chatter verdict's metric and multiplier at the critical depth, simulations run
  std::vector<double> metric, multiplier;
  std::vector<int> runs;
  bool interrupted = false;  // `stop` asked before every speed was done
};

// `progress(done, total)` after each block of speeds; `stop()` true ends the run between blocks
// (the speeds done are kept). Either may be empty.
CaseLobes run_lobes(const LobesPlan& plan, const std::function<void(size_t, size_t)>& progress = {},
                    const std::function<bool()>& stop = {});

}  // namespace robomill::milling
