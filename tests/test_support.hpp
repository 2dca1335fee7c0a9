#pragma once
// Helpers shared by the tests: random states and running the command-line tools.
#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>
#include <filesystem>
#include <unistd.h>
#include <random>
#include <string>

namespace robomill::test {

// Removes the directories handed to it when the test process exits, so that a test run leaves
// nothing in the temporary directory; ROBOMILL_KEEP_TEST_FILES=1 keeps them for a look.
inline void remove_at_exit(const std::filesystem::path& dir) {
  struct Sweeper {
    std::vector<std::filesystem::path> dirs;
    ~Sweeper() {
      if (const char* keep = std::getenv("ROBOMILL_KEEP_TEST_FILES"); keep && *keep) return;
      for (const auto& d : dirs) {
        std::error_code ignored;  // a directory already gone is not an error at exit
        std::filesystem::remove_all(d, ignored);
      }
    }
  };
  static Sweeper sweeper;
  sweeper.dirs.push_back(dir);
}

// A fresh, empty directory under the system's temporary directory, unique to this process and
// removed when it exits.
inline std::filesystem::path scratch_dir(const std::string& tag) {
  std::filesystem::path d =
      std::filesystem::temp_directory_path() / ("robomill_test_" + tag + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  remove_at_exit(d);
  return d;
}

// An error message with its leading "PATH:" written as "NAME:" (a scratch file's path is not
// known to the test's expected text).
inline std::string named_as(const std::string& message, const std::string& path, const std::string& name) {
  return message.rfind(path + ":", 0) == 0 ? name + message.substr(path.size()) : message;
}

// The whole text of a file ("" when it cannot be read).
inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A CSV file with a header row (no quoted commas): its cells as text, by row and column name.
struct CsvTable {
  std::vector<std::string> names;
  std::vector<std::vector<std::string>> rows;
  std::string text(size_t row, const std::string& name) const {
    for (size_t k = 0; k < names.size(); ++k)
      if (names[k] == name) return k < rows[row].size() ? rows[row][k] : std::string();
    throw std::runtime_error("no column '" + name + "'");
  }
  double number(size_t row, const std::string& name) const {  // NaN when not a number
    const std::string cell = text(row, name);
    char* end = nullptr;
    const double v = std::strtod(cell.c_str(), &end);
    return end != cell.c_str() && *end == '\0' ? v : std::nan("");
  }
};

inline CsvTable read_csv(const std::filesystem::path& path) {
  CsvTable t;
  std::ifstream in(path);
  std::string line, cell;
  auto split = [&](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream s(l);
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    if (!l.empty() && l.back() == ',') cells.emplace_back();
    return cells;
  };
  if (std::getline(in, line)) t.names = split(line);
  while (std::getline(in, line)) t.rows.push_back(split(line));
  return t;
}

inline Eigen::VectorXd random_vector(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> d(-scale, scale);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = d(rng);
  return v;
}

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// Runs a shell command, capturing its output and exit code.
inline CommandResult run_command(const std::string& command) {
  CommandResult r;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace robomill::test
