#include "replay/replay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.hpp"
#include "core/files.hpp"
#include "core/tools_dir.hpp"

namespace robomill::replay {
namespace fs = std::filesystem;
namespace {

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return int(i);
    return -1;
  }
};

// A numeric CSV with a header line; a malformed row is FILE:LINE.
Table read_csv(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw UserError(path.string() + ": cannot read");
  Table t;
  std::string line;
  if (!std::getline(in, line)) throw UserError(path.string() + ":1: empty file (no header)");
  {
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) t.header.push_back(cell);
  }
  long number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    std::vector<double> row;
    row.reserve(t.header.size());
    const char* p = line.c_str();
    while (*p) {
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      if (end == p) throw UserError(path.string() + ":" + std::to_string(number) + ": not a number");
      row.push_back(v);
      p = end;
      if (*p == ',') ++p;
      else if (*p) throw UserError(path.string() + ":" + std::to_string(number) + ": not a number");
    }
    if (row.size() != t.header.size())
      throw UserError(path.string() + ":" + std::to_string(number) + ": " + std::to_string(row.size()) +
                      " values, the header has " + std::to_string(t.header.size()));
    t.rows.push_back(std::move(row));
  }
  return t;
}

// frames.bin: rows of `columns` float64 values (little-endian, as written on this machine).
Table read_binary(const fs::path& path, int columns) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UserError(path.string() + ": cannot read");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t row_bytes = sizeof(double) * size_t(columns);
  if (bytes.size() % row_bytes != 0)
    throw UserError(path.string() + ": " + std::to_string(bytes.size()) + " bytes, not rows of " + std::to_string(columns) +
                    " float64 values (a run cut off while writing?)");
  Table t;
  t.header.assign(size_t(columns), "");
  for (size_t at = 0; at < bytes.size(); at += row_bytes) {
    std::vector<double> row(static_cast<size_t>(columns), 0.0);
    std::memcpy(row.data(), bytes.data() + at, row_bytes);
    t.rows.push_back(std::move(row));
  }
  return t;
}

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw UserError(path.string() + ": cannot read");
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw UserError(path.string() + ": not valid JSON (" + e.what() + ")");
  }
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UserError(path.string() + ": cannot read (install Debian's libjs-three: tools/install-deps.sh)", 1);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Numbers as a JSON array, with `digits` significant digits (the page needs no more).
class NumberList {
 public:
  explicit NumberList(int digits) : digits_(digits) { text_ = "["; }
  void add(double v) {
    char buf[40];
    if (!std::isfinite(v)) std::snprintf(buf, sizeof buf, "%snull", count_ ? "," : "");
    else std::snprintf(buf, sizeof buf, "%s%.*g", count_ ? "," : "", digits_, v);
    text_ += buf;
    ++count_;
  }
  std::string str() const { return text_ + "]"; }

 private:
  int digits_;
  std::string text_;
  long count_ = 0;
};

// The time (s) at which the tool first reached each point of the final surface (infinity: never,
// the stock's own boundary), from the tool centre's path (timeseries cut_x, cut_y, cut_z): within
// the tool radius (and the centre's largest move between rows), and in space with the tip below
// the point's layer. A grid of the tool centres
// keeps this linear in the run.
class ReachTimes {
 public:
  // reach: the radius, 0.1 % and the farthest the centre moves between two rows (the boundary was
  // cut between them)
  ReachTimes(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& centre, double radius)
      : t_(t), centre_(centre), reach_(radius * 1.001 + 1e-7 + largest_step(centre)), cell_(reach_) {
    for (size_t i = 0; i < centre.size(); ++i) cells_[key(centre[i].x(), centre[i].y())].push_back(int(i));
  }
  // z_top: the layer's top (the tip must be below it); +inf in the plane
  double first(const Eigen::Vector2d& p, double z_top) const {
    double best = std::numeric_limits<double>::infinity();
    const long ix = long(std::floor(p.x() / cell_)), iy = long(std::floor(p.y() / cell_));
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy) {
        auto it = cells_.find({ix + dx, iy + dy});
        if (it == cells_.end()) continue;
        for (int i : it->second) {  // in time order: the first hit is the earliest in this cell
          if (t_[i] >= best) break;
          const Eigen::Vector3d& c = centre_[i];
          if (c.z() < z_top && (c.head<2>() - p).norm() <= reach_) {
            best = t_[i];
            break;
          }
        }
      }
    return best;
  }

 private:
  static double largest_step(const std::vector<Eigen::Vector3d>& c) {
    double d = 0;
    for (size_t i = 1; i < c.size(); ++i) d = std::max(d, (c[i].head<2>() - c[i - 1].head<2>()).norm());
    return d;
  }
  std::pair<long, long> key(double x, double y) const { return {long(std::floor(x / cell_)), long(std::floor(y / cell_))}; }
  const std::vector<double>& t_;
  const std::vector<Eigen::Vector3d>& centre_;
  double reach_, cell_;
  std::map<std::pair<long, long>, std::vector<int>> cells_;
};

}  // namespace

std::string three_js_directory() {
  if (const char* d = std::getenv("ROBOMILL_THREE_DIR"); d && *d) return d;
#ifdef ROBOMILL_THREE_DIR
  return ROBOMILL_THREE_DIR;
#else
  return "/usr/share/javascript/three";
#endif
}

void write_scene_json(const std::string& run_dir, const machining::MachiningScene& s) {
  nlohmann::json j;
  j["tool_frame"] = s.tool_frame;
  j["tool_axis"] = {s.tool_axis.x(), s.tool_axis.y(), s.tool_axis.z()};
  j["tool_radius"] = s.tool_radius;
  j["depth_limit"] = s.depth_limit;
  j["axial_depth"] = s.axial_depth;
  j["discs"] = s.discs;
  j["workpiece"] = s.box ? "box" : "planar";
  j["stock"] = s.dexel ? "dexel" : "layered";
  j["size"] = {s.size.x(), s.size.y(), s.size.z()};
  j["origin"] = {s.origin.x(), s.origin.y(), s.origin.z()};
  nlohmann::json R = nlohmann::json::array();
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) R.push_back(s.rotation(i, k));
  j["rotation"] = R;  // row-major: workpiece axes in ground
  write_file_atomically((fs::path(run_dir) / "scene.json").string(), j.dump(2) + "\n");
}

std::string write_replay(const std::string& run_dir, const ReplaySettings& settings) {
  const fs::path dir(run_dir);
  if (!fs::is_directory(dir)) throw UserError(run_dir + ": not a run directory");
  if (!fs::exists(dir / "frames.json"))
    throw UserError(run_dir + ": no frames.json: simulate with --frames (or --replay, or frames = true in the case)");
  if (settings.max_samples < 2) throw UserError("--max-samples must be at least 2");
  if (!(settings.deformation_scale >= 0) || !std::isfinite(settings.deformation_scale))
    throw UserError("--scale must be a finite number >= 0");

  // three.js first: a missing package fails before any reading
  const fs::path three_dir(three_js_directory());
  const std::string three = read_text(three_dir / "three.min.js");
  const std::string orbit = read_text(three_dir / "examples/js/controls/OrbitControls.js");

  const nlohmann::json meta = read_json(dir / "frames.json");
  const auto& list = meta.at("frames");
  const int nf = int(list.size());
  const fs::path frames_path = dir / meta.value("file", "frames.csv");
  if (!fs::exists(frames_path))
    throw UserError(run_dir + ": no " + frames_path.filename().string() + ": simulate with --frames (or --replay, or frames = true in the case)");
  Table frames;
  if (frames_path.extension() == ".bin") frames = read_binary(frames_path, 1 + 6 * nf);
  else frames = read_csv(frames_path);
  if (int(frames.header.size()) != 1 + 6 * nf)
    throw UserError(frames_path.string() + ":1: " + std::to_string(frames.header.size()) +
                    " columns, frames.json lists " + std::to_string(nf) + " frames (1 + 6 each)");
  if (frames.rows.empty()) throw UserError(frames_path.string() + ": no rows");
  std::map<std::string, int> index;
  for (int k = 0; k < nf; ++k) index[list[k].at("name").get<std::string>()] = k;

  Table series;
  if (fs::exists(dir / "timeseries.csv")) series = read_csv(dir / "timeseries.csv");
  const size_t rows = frames.rows.size();
  const bool aligned = series.rows.size() == rows;  // one loop writes both

  nlohmann::json scene;
  const bool milling = fs::exists(dir / "scene.json");
  if (milling) scene = read_json(dir / "scene.json");

  // The tool point: the milling tool frame, else the model's first output frame, else the last frame.
  int tool = nf - 1;
  if (milling && index.count(scene.at("tool_frame").get<std::string>())) tool = index[scene["tool_frame"].get<std::string>()];
  else
    for (const auto& o : meta.value("outputs", nlohmann::json::array()))
      if (index.count(o.get<std::string>())) {
        tool = index[o.get<std::string>()];
        break;
      }

  // Samples: every stride-th row and the last.
  const size_t stride = std::max<size_t>(1, (rows - 1 + settings.max_samples - 2) / (settings.max_samples - 1));
  std::vector<size_t> sample;
  for (size_t r = 0; r < rows; r += stride) sample.push_back(r);
  if (sample.back() != rows - 1) sample.push_back(rows - 1);

  NumberList times(10), poses(9), setpoint(9);
  for (size_t r : sample) {
    times.add(frames.rows[r][0]);
    for (int c = 1; c <= 6 * nf; ++c) poses.add(frames.rows[r][c]);
  }
  const int ref = series.column("tcp_ref_x");
  const bool has_setpoint = aligned && ref >= 0 && series.column("tcp_ref_y") == ref + 1 && series.column("tcp_ref_z") == ref + 2;
  if (has_setpoint)
    for (size_t r : sample)
      for (int i = 0; i < 3; ++i) setpoint.add(series.rows[r][ref + i]);

  nlohmann::json frame_list = nlohmann::json::array();
  for (int k = 0; k < nf; ++k) {
    const std::string parent = list[k].at("parent").get<std::string>();
    frame_list.push_back({{"name", list[k].at("name")},
                          {"parent", parent == "ground" ? -1 : index.at(parent)},
                          {"rest_length", list[k].value("rest_length", 0.0)}});
  }

  // The machined surface: segments of the final boundary, each shown from the time the tool
  // reached both its ends (workpiece coordinates; z the top of the segment's layer).
  std::string surface_json = "null";
  long surface_segments = 0, surface_points = 0;
  if (milling && fs::exists(dir / "surface.csv")) {
    const Table surface = read_csv(dir / "surface.csv");
    const int cx = series.column("cut_x"), cy = series.column("cut_y"), cz = series.column("cut_z");
    const bool box = scene.value("workpiece", "") == "box";
    const int discs = scene.value("discs", 1);
    const double depth = scene.value("depth_limit", 0.0), db = discs > 0 ? depth / discs : 0;
    std::vector<double> t;
    std::vector<Eigen::Vector3d> centre;
    if (cx >= 0 && cy >= 0)
      for (const auto& row : series.rows) {
        t.push_back(row[0]);
        centre.emplace_back(row[cx], row[cy], cz >= 0 ? row[cz] : -std::numeric_limits<double>::infinity());
      }
    const ReachTimes reach(t, centre, scene.value("tool_radius", 0.0));
    struct Segment {
      double t;
      Eigen::Vector3d a, b;
    };
    // Runs of consecutive segments of one chain, all machined or all the stock's, in the chain's
    // order: decimation merges segments within a run only, so every segment drawn joins two
    // points of one chain with only that chain's points between them (no fans across chains or
    // layers, whatever the surface's size).
    std::vector<std::vector<Segment>> machined_runs, stock_runs;
    size_t start = 0;
    auto close_chain = [&](size_t begin, size_t end) {
      if (end - begin < 2) return;
      const int disc = int(surface.rows[begin][0]);
      // layers from the bottom of the modelled depth up (in space); the plane: all at z = 0
      const double z_top = box ? -depth + (disc + 1) * db : 0.0;
      const double z_gate = box ? z_top : std::numeric_limits<double>::infinity();
      std::vector<double> when;
      for (size_t i = begin; i < end; ++i)
        when.push_back(reach.first(Eigen::Vector2d(surface.rows[i][2], surface.rows[i][3]), z_gate));
      surface_points += long(end - begin);
      bool last_machined = false;
      for (size_t i = begin; i < end; ++i) {
        const size_t j = i + 1 < end ? i + 1 : begin;  // closed: the last point joins the first
        const Segment s{std::max(when[i - begin], when[j - begin]),
                        Eigen::Vector3d(surface.rows[i][2], surface.rows[i][3], z_top),
                        Eigen::Vector3d(surface.rows[j][2], surface.rows[j][3], z_top)};
        const bool is_machined = std::isfinite(s.t);
        auto& runs = is_machined ? machined_runs : stock_runs;
        if (i == begin || is_machined != last_machined) runs.emplace_back();
        runs.back().push_back(s);
        last_machined = is_machined;
      }
    };
    for (size_t i = 1; i <= surface.rows.size(); ++i)
      if (i == surface.rows.size() || surface.rows[i][0] != surface.rows[start][0] || surface.rows[i][1] != surface.rows[start][1]) {
        close_chain(start, i);
        start = i;
      }
    // Very fine surfaces: every `merge` consecutive segments of a run become one (from the first's
    // start to the last's end, shown once the tool reached all of them), the smallest merge that
    // keeps the drawing within ~40,000 segments (the page's budget) where the runs allow it.
    const size_t budget = 40000;
    auto merge_for = [&](const std::vector<std::vector<Segment>>& runs) {
      size_t total = 0, longest = 1;
      for (const auto& r : runs) total += r.size(), longest = std::max(longest, r.size());
      size_t m = std::max<size_t>(1, (total + budget - 1) / budget);
      auto drawn = [&](size_t k) {
        size_t n = 0;
        for (const auto& r : runs) n += (r.size() + k - 1) / k;
        return n;
      };
      while (m < longest && drawn(m) > budget) m = std::min(longest, m + std::max<size_t>(1, m / 4));
      return m;
    };
    auto decimate = [](const std::vector<std::vector<Segment>>& runs, size_t m) {
      std::vector<Segment> out;
      for (const auto& r : runs)
        for (size_t i = 0; i < r.size(); i += m) {
          const size_t last = std::min(r.size(), i + m) - 1;
          double t = r[i].t;
          for (size_t k = i + 1; k <= last; ++k) t = std::max(t, r[k].t);
          out.push_back({t, r[i].a, r[last].b});
        }
      return out;
    };
    const size_t merge = merge_for(machined_runs);
    std::vector<Segment> machined = decimate(machined_runs, merge);
    const std::vector<Segment> stock = decimate(stock_runs, merge_for(stock_runs));
    // in time order for the page's draw range; each segment stays a pair of its own points
    std::stable_sort(machined.begin(), machined.end(), [](const Segment& a, const Segment& b) { return a.t < b.t; });
    NumberList when(7), points(8), stock_points(8);
    for (const Segment& s : machined) {
      when.add(s.t);
      for (int c = 0; c < 3; ++c) points.add(s.a[c]);
      for (int c = 0; c < 3; ++c) points.add(s.b[c]);
      ++surface_segments;
    }
    for (const Segment& s : stock) {
      for (int c = 0; c < 3; ++c) stock_points.add(s.a[c]);
      for (int c = 0; c < 3; ++c) stock_points.add(s.b[c]);
    }
    surface_json = "{\"time\":" + when.str() + ",\"segments\":" + points.str() + ",\"stock\":" + stock_points.str() +
                   ",\"points\":" + std::to_string(surface_points) + ",\"merged\":" + std::to_string(merge) + "}";
  }

  // The dexel stock's height map (stock_height.csv: x_m, y_m, height_m, x fastest; nan where no
  // material is left): the machined part's top at the end of the run, drawn as the workpiece's
  // surface, every k-th line so that a side has at most 250 points.
  std::string stock_json = "null";
  if (milling && fs::exists(dir / "stock_height.csv")) {
    const fs::path path = dir / "stock_height.csv";
    const Table h = read_csv(path);
    if (h.column("x_m") != 0 || h.column("y_m") != 1 || h.column("height_m") != 2 || h.rows.empty())
      throw UserError(path.string() + ":1: expected x_m,y_m,height_m and rows");
    size_t nx = 1;
    while (nx < h.rows.size() && h.rows[nx][0] > h.rows[nx - 1][0]) ++nx;
    const size_t ny = h.rows.size() / nx;
    if (nx * ny != h.rows.size() || nx < 2 || ny < 2) throw UserError(path.string() + ": not a regular grid with x fastest");
    const size_t step = std::max<size_t>(1, size_t(std::ceil(double(std::max(nx, ny)) / 250)));
    NumberList heights(6);
    size_t mx = 0, my = 0;
    for (size_t j = 0; j < ny; j += step, ++my)
      for (size_t i = 0; i < nx; i += step) heights.add(h.rows[j * nx + i][2]);
    for (size_t i = 0; i < nx; i += step) ++mx;
    char head_text[300];
    std::snprintf(head_text, sizeof head_text, "{\"nx\":%zu,\"ny\":%zu,\"x0\":%.9g,\"y0\":%.9g,\"dx\":%.9g,\"dy\":%.9g,\"h\":", mx, my,
                  h.rows[0][0], h.rows[0][1], double(step) * (h.rows[1][0] - h.rows[0][0]),
                  double(step) * (h.rows[nx][1] - h.rows[0][1]));
    stock_json = head_text + heights.str() + "}";
  }

  nlohmann::json summary;
  if (fs::exists(dir / "summary.json")) summary = read_json(dir / "summary.json");
  nlohmann::json head;
  head["model"] = meta.value("model", "");
  head["case"] = summary.value("case", "");
  head["status"] = summary.value("status", "");
  head["frames"] = frame_list;
  head["tool"] = tool;
  head["source_rows"] = rows;
  head["frames_file"] = frames_path.filename().string();
  head["stride"] = stride;
  head["scale"] = settings.deformation_scale;
  head["scene"] = milling ? scene : nlohmann::json();
  std::string data = head.dump();
  data.pop_back();  // the big arrays, written compactly
  data += ",\"t\":" + times.str() + ",\"pose\":" + poses.str() + ",\"setpoint\":" + (has_setpoint ? setpoint.str() : "null") +
          ",\"surface\":" + surface_json + ",\"stock_height\":" + stock_json + "}";

  const fs::path template_path = fs::path(tools_directory()) / "replay" / "replay.html";
  std::string page = read_text(template_path);
  auto put = [&](const std::string& marker, const std::string& text) {
    const size_t at = page.find(marker);
    if (at == std::string::npos) throw UserError(template_path.string() + ": no " + marker, 1);
    page.replace(at, marker.size(), text);
  };
  put("/*@THREE_JS@*/", three);
  put("/*@ORBIT_CONTROLS@*/", orbit);
  put("/*@REPLAY_DATA@*/", data);
  const std::string out = settings.out.empty() ? (dir / "replay.html").string() : settings.out;
  write_file_atomically(out, page);
  return out;
}

}  // namespace robomill::replay
