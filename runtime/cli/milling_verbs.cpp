// robomill lobes / robomill mill: stability lobes and time-domain milling runs of a case file.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/verbs.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "core/stop.hpp"
#include "core/progress.hpp"
#include "milling/case_file.hpp"
#include "milling/case_lobes.hpp"
#include "milling/mill_run.hpp"
#include "milling/frf_file.hpp"
#include "milling/modal_fit.hpp"
#include "milling/lobes.hpp"
#include "milling/lobes_time_domain.hpp"
#include "milling/simulation.hpp"

namespace robomill::cli {

namespace {
namespace fs = std::filesystem;
using namespace robomill::milling;

void write_atomically(const fs::path& path, const std::string& text) { write_file_atomically(path.string(), text); }

// "5000:25000:201" -> 201 speeds in rpm
std::vector<double> parse_speeds(const std::string& spec) {
  double a, b;
  int n;
  char c1, c2;
  std::istringstream in(spec);
  if (!(in >> a >> c1 >> b >> c2 >> n) || c1 != ':' || c2 != ':' || !(in >> std::ws).eof() ||
      !(a > 0) || !(b >= a) || !std::isfinite(b) || n < 1 || n > max_lobe_speeds)
    throw UserError("--speeds must be FIRST:LAST:COUNT in rpm with 0 < FIRST <= LAST and COUNT at most " +
                    std::to_string(max_lobe_speeds) + ", got '" + spec + "'");
  std::vector<double> out;
  for (int i = 0; i < n; ++i) out.push_back(n == 1 ? a : a + (b - a) * i / (n - 1));
  return out;
}


struct LobesOptions {
  std::string case_file, method = "sdm", speeds = "5000:25000:201", out = "results/lobes", frf;
  double depth_max = 0;
  bool quiet = false, no_clobber = false;
};

void run_lobes(const LobesOptions& o) {
  const std::vector<double> rpm = parse_speeds(o.speeds);
  const LobesPlan plan = plan_lobes(o.case_file, rpm, o.depth_max, o.method, {"--speeds", "--depth-max", "--method", "--frf"}, o.frf);
  prepare_run_directory(o.out, o.no_clobber);  // only now that the whole input is checked
  install_stop_handlers();  // Ctrl-C, SIGTERM: the speeds done are written, status "interrupted"
  const auto start = std::chrono::steady_clock::now();
  CaseLobes lobes;
  {
    ProgressLine progress("lobes", double(rpm.size()), "speeds", !o.quiet);
    lobes = run_lobes(plan, [&](size_t done, size_t) { progress.update(double(done)); },
                      [] { return stop_requested().load(); });
    progress.finish();
  }
  const size_t done = lobes.spindle_speed_rpm.size();
  std::ostringstream csv;
  csv.precision(10);
  if (plan.method == LobesMethod::zoa) {
    csv << "spindle_speed_rpm,critical_depth_m\n";
    for (size_t i = 0; i < done; ++i) csv << rpm[i] << ',' << lobes.critical_depth[i] << '\n';
  } else if (plan.method == LobesMethod::sdm || plan.method == LobesMethod::fdm) {
    if (!o.quiet)
      std::fprintf(stderr, "%s: %zu speeds x %zu depths in %.3f s\n", o.method.c_str(), rpm.size(), lobes.depths.size(),
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    csv << "spindle_speed_rpm,critical_depth_m,bifurcation\n";
    for (size_t i = 0; i < done; ++i) csv << rpm[i] << ',' << lobes.critical_depth[i] << ',' << lobes.bifurcation[i] << '\n';
    std::ostringstream grid;
    grid.precision(10);
    grid << "spindle_speed_rpm,depth_m,spectral_radius\n";
    for (size_t i = 0; i < done; ++i)
      for (size_t j = 0; j < lobes.depths.size(); ++j)
        grid << rpm[i] << ',' << lobes.depths[j] << ',' << lobes.spectral_radius(i, j) << '\n';
    write_atomically(fs::path(o.out) / "grid.csv", grid.str());
  } else {
    csv << "spindle_speed_rpm,critical_depth_m,metric,bifurcation,multiplier,runs\n";
    for (size_t i = 0; i < done; ++i)
      csv << rpm[i] << ',' << lobes.critical_depth[i] << ',' << lobes.metric[i] << ',' << lobes.bifurcation[i] << ','
          << lobes.multiplier[i] << ',' << lobes.runs[i] << '\n';
  }
  const fs::path csv_path = fs::path(o.out) / "lobes.csv";
  write_atomically(csv_path, csv.str());
  nlohmann::json j = {{"case", o.case_file}, {"method", o.method}, {"speeds", rpm.size()}, {"speeds_done", done},
                      {"status", lobes.interrupted ? "interrupted" : "complete"}};
  if (!o.frf.empty()) j["frf"] = o.frf;
  write_atomically(fs::path(o.out) / "summary.json", j.dump(2) + "\n");
  if (lobes.interrupted)
    throw UserError("interrupted after " + std::to_string(done) + " of " + std::to_string(rpm.size()) + " speeds; " +
                        o.out + "/lobes.csv holds them, summary.json says \"status\": \"interrupted\"",
                    130);
  plot("plot_lobes.py", csv_path.string(), (fs::path(o.out) / "lobes.png").string());
  std::cout << "wrote " << csv_path.string() << "\n";
}

struct MillOptions {
  std::string case_file, out = "results/mill";
  bool no_clobber = false;
  std::shared_ptr<std::string> plots = std::make_shared<std::string>();
};

// The same contract as simulate: every row kept; an integration failure is "status":
// "incomplete" and exit 3, a SIGINT/SIGTERM "interrupted" and exit 130, after all is written.
void run_mill(const MillOptions& o) {
  install_stop_handlers();
  const MillRunStatus r = mill_case_file(o.case_file, o.out, o.no_clobber, &stop_requested());
  if (r.status == "interrupted")
    throw UserError("interrupted at t = " + std::to_string(r.end_time) + " s; " + o.out +
                        "/summary.json says \"status\": \"interrupted\"",
                    130);
  if (r.status == "incomplete")
    throw UserError("milling run stopped early: " + r.message + "; " + o.out +
                        " holds the rows up to there (\"status\": \"incomplete\")",
                    3);
  std::cout << "verdict: " << r.verdict << " (" << r.kind << ", metric " << r.metric << "), wrote " << o.out << std::endl;
  if (fs::exists(fs::path(o.out) / "stock_height.csv"))  // the dexel stock (docs/stock.md)
    plot("plot_stock_height.py", (fs::path(o.out) / "stock_height.csv").string(),
         (fs::path(o.out) / "stock_height.png").string(), plot_mode(*o.plots));
  else
    plot("plot_surface.py", (fs::path(o.out) / "surface.csv").string(), (fs::path(o.out) / "surface.png").string(),
         plot_mode(*o.plots));
}

struct FitModesOptions {
  std::string frf, band, out;
  int modes = 0;
};

void run_fit_modes(const FitModesOptions& o) {
  ModalFitSettings s;
  s.modes = o.modes;
  if (!o.band.empty()) {
    std::istringstream in(o.band);
    char colon = 0;
    if (!(in >> s.band_lo_hz >> colon >> s.band_hi_hz) || colon != ':' || !(in >> std::ws).eof() ||
        !(s.band_lo_hz > 0) || !(s.band_hi_hz > s.band_lo_hz) || !std::isfinite(s.band_hi_hz))
      throw UserError("--band must be A:B in Hz with 0 < A < B, got '" + o.band + "'");
  }
  if (o.modes < 1 || o.modes > 20) throw UserError("--modes must be from 1 to 20, got " + std::to_string(o.modes));
  const MeasuredFrf frf = read_frf_csv(o.frf);
  if (s.band_lo_hz > 0 && (s.band_lo_hz < frf.frequency_hz.front() || s.band_hi_hz > frf.frequency_hz.back())) {
    char text[300];
    std::snprintf(text, sizeof text, "--band %s is not within the file's %.6g to %.6g Hz", o.band.c_str(),
                  frf.frequency_hz.front(), frf.frequency_hz.back());
    throw UserError(text);
  }
  const ModalFit fit = fit_modes(frf, s);
  write_atomically(o.out, modes_toml(fit, o.frf));
  std::printf("%d modes fitted over %.6g to %.6g Hz (%d frequencies, %s): fit error %.3g %% of the FRF's rms, %.3g %% "
              "of its peak (%.3g %% of its rms with full residue matrices and residual terms)\n",
              int(fit.modes.size()), fit.band_lo_hz, fit.band_hi_hz, fit.points, frf.axes == 3 ? "x, y, z" : "x, y",
              100 * fit.fit_error, 100 * fit.fit_error_of_peak, 100 * fit.full_matrix_error);
  for (const FittedMode& m : fit.modes)
    std::printf("  %9.4f Hz  zeta %.4f  direction [%.3f, %.3f, %.3f]  residue [%.4g, %.4g] m/N  rank-one error %.3g\n",
                m.frequency_hz, m.damping_ratio, m.direction.x(), m.direction.y(), m.direction.z(), m.residue.real(),
                m.residue.imag(), m.rank1_error);
  std::printf("wrote %s\n", o.out.c_str());
}

}  // namespace

void add_milling_verbs(CLI::App& app) {
  auto fit = std::make_shared<FitModesOptions>();
  CLI::App* f = app.add_subcommand("fit-modes", "Fit a modal set ([dynamics] modes) to a measured tool-point FRF (CSV)");
  f->add_option("frf", fit->frf, "FRF CSV: frequency_hz, xx_re, xx_im, ..., yy_im (and xz_ to zz_), m/N")
      ->required()
      ->check(CLI::ExistingFile);
  f->add_option("--modes", fit->modes, "number of modes in the band")->required();
  f->add_option("--band", fit->band, "A:B, the band fitted (Hz); default: the whole file");
  f->add_option("--out", fit->out, "MODES.toml to write")->required();
  f->callback([fit] { run_fit_modes(*fit); });

  auto lobes = std::make_shared<LobesOptions>();
  CLI::App* l = app.add_subcommand("lobes", "Stability lobes of a milling case (critical axial depth per spindle speed)");
  l->add_option("case", lobes->case_file, "milling case file (TOML)")->required()->check(CLI::ExistingFile);
  l->add_option("--method", lobes->method, "time-domain, sdm (semi-discretization), fdm (full discretization) or zoa (zero-order)");
  l->add_option("--speeds", lobes->speeds, "FIRST:LAST:COUNT spindle speeds in rpm");
  l->add_option("--depth-max", lobes->depth_max, "largest axial depth considered (m)")->required();
  l->add_option("--out", lobes->out, "output directory (lobes.csv, lobes.png)");
  l->add_option("--frf", lobes->frf, "measured FRF CSV (zoa): its x, y block instead of the case's modes")
      ->check(CLI::ExistingFile);
  l->add_flag("--quiet", lobes->quiet, "no progress line on stderr");
  l->add_flag("--no-clobber", lobes->no_clobber, "refuse an --out that holds a previous run");
  l->callback([lobes] { run_lobes(*lobes); });

  auto mill = std::make_shared<MillOptions>();
  CLI::App* m = app.add_subcommand("mill", "Time-domain milling run of a case on its modal tool model");
  m->add_option("case", mill->case_file, "milling case file (TOML)")->required()->check(CLI::ExistingFile);
  m->add_option("--out", mill->out, "output directory (timeseries.csv, summary.json, surface.csv, surface.png)");
  m->add_flag("--no-clobber", mill->no_clobber, "refuse an --out that holds a previous run");
  add_plots_option(m, mill->plots);
  m->callback([mill] { run_mill(*mill); });
}

}  // namespace robomill::cli
