#pragma once
// Writing a result file so that a reader never sees it half-written.
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <unistd.h>
#include <vector>

#include "core/error.hpp"

namespace robomill {

// Writes `content` to `path` through a temporary file and a rename, so a reader never sees a
// half-written file and a failure leaves nothing behind. Header-only: the generator writes its
// files this way too without linking the runtime.
inline void write_file_atomically(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  if (target.has_parent_path()) fs::create_directories(target.parent_path());
  const fs::path tmp = target.string() + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary);
    out << content;
    out.close();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw UserError(path + ": cannot write the file");
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw UserError(path + ": cannot write the file (" + ec.message() + ")");
  }
}

// The files a run of simulate, mill or lobes (and robomill plot) writes into its directory. A new
// run removes those of the previous one, so that no stale file (a surface.csv of an earlier milling
// run) is read as this run's; other files in the directory are left alone.
inline const std::vector<std::string>& run_file_names() {
  static const std::vector<std::string> names = {
      "timeseries.csv", "timeseries.csv.partial", "summary.json", "surface.csv", "lobes.csv", "grid.csv",
      "frf.csv", "timeseries.png", "tool_point.png", "tracking.png", "tool_error_3d.png", "cutting_force.png",
      "surface.png", "lobes.png", "frf.png", "frames.csv", "frames.bin", "frames.csv.partial", "frames.bin.partial", "frames.json", "scene.json", "replay.html",
      "stock.stl", "stock_height.csv", "stock_height.png"};
  return names;
}

// Makes `dir` ready for a run whose input has been checked (so a refused input leaves no
// directory behind): created if missing, checked writable, and cleared of the previous run's
// files, or, with `no_clobber`, refused if it holds any. UserError (exit 2) naming the path.
inline void prepare_run_directory(const std::string& dir, bool no_clobber) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (dir.empty()) throw UserError("--out: the output directory's name is empty");
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw UserError(dir + ": the output directory is a file");
  fs::create_directories(dir, ec);
  if (ec) throw UserError(dir + ": cannot create the output directory (" + ec.message() + ")");
  std::vector<fs::path> previous;
  for (const auto& name : run_file_names())
    if (fs::exists(fs::path(dir) / name, ec)) previous.push_back(fs::path(dir) / name);
  if (no_clobber && !previous.empty())
    throw UserError(dir + ": holds a previous run (" + previous.front().filename().string() +
                    "); --no-clobber keeps it: choose another --out or leave out --no-clobber");
  const fs::path probe = fs::path(dir) / (".robomill-write-test" + std::to_string(::getpid()));
  {
    std::ofstream out(probe, std::ios::binary);
    if (!out) throw UserError(dir + ": cannot write into the output directory");
  }
  fs::remove(probe, ec);
  for (const auto& p : previous) {
    fs::remove(p, ec);
    if (ec) throw UserError(p.string() + ": cannot remove the previous run's file (" + ec.message() + ")");
  }
}

}  // namespace robomill
