#include "milling/frf_file.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.hpp"

namespace robomill::milling {

MeasuredFrf read_frf_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UserError(path + ": no such FRF file");
  MeasuredFrf frf;
  frf.file = path;
  auto fail = [&](int line, const std::string& what) -> void {
    throw UserError(path + ":" + std::to_string(line) + ": " + what);
  };
  std::string text;
  int line = 0;
  std::vector<std::string> header;
  while (std::getline(in, text)) {  // the header: the first line that is not a comment
    ++line;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (text.empty() || text[0] == '#') continue;
    std::stringstream s(text);
    for (std::string cell; std::getline(s, cell, ',');) {
      cell.erase(0, cell.find_first_not_of(" \t"));
      cell.erase(cell.find_last_not_of(" \t") + 1);
      header.push_back(cell);
    }
    break;
  }
  if (header.empty()) fail(1, "no header line (frequency_hz, xx_re, xx_im, ...)");
  const char* axis = "xyz";
  std::map<std::string, int> column;
  for (size_t i = 0; i < header.size(); ++i) {
    if (column.count(header[i])) fail(line, "column '" + header[i] + "' appears twice");
    column[header[i]] = int(i);
  }
  if (!column.count("frequency_hz") || column.at("frequency_hz") != 0)
    fail(line, "the first column must be 'frequency_hz'");
  frf.axes = column.count("zz_re") || column.count("xz_re") ? 3 : 2;
  std::vector<std::array<int, 2>> where(9, {-1, -1});  // entry (r, c) -> re, im columns
  size_t expected = 1;
  for (int r = 0; r < frf.axes; ++r)
    for (int c = 0; c < frf.axes; ++c)
      for (int part = 0; part < 2; ++part) {
        const std::string name = std::string{axis[r], axis[c]} + (part == 0 ? "_re" : "_im");
        if (!column.count(name))
          fail(line, "missing column '" + name + "' (" +
                         (frf.axes == 3 ? "with a z column, the whole 3 x 3 matrix: xx_ to zz_)"
                                        : "the 2 x 2 matrix needs xx_, xy_, yx_ and yy_ _re and _im)"));
        where[size_t(3 * r + c)][size_t(part)] = column.at(name);
        ++expected;
      }
  if (header.size() != expected)
    for (const auto& h : header) {
      bool known = h == "frequency_hz";
      for (int r = 0; r < frf.axes; ++r)
        for (int c = 0; c < frf.axes; ++c)
          known = known || h == std::string{axis[r], axis[c]} + "_re" || h == std::string{axis[r], axis[c]} + "_im";
      if (!known) fail(line, "unknown column '" + h + "'");
    }
  while (std::getline(in, text)) {
    ++line;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (text.empty() || text[0] == '#') continue;
    std::vector<double> v;
    std::stringstream s(text);
    for (std::string cell; std::getline(s, cell, ',');) {
      char* end = nullptr;
      const double x = std::strtod(cell.c_str(), &end);
      while (end && (*end == ' ' || *end == '\t')) ++end;
      if (cell.find_first_not_of(" \t") == std::string::npos || !end || *end != '\0' || !std::isfinite(x))
        fail(line, "'" + cell + "' in column " + std::to_string(v.size() + 1) + " is not a finite number");
      v.push_back(x);
    }
    if (v.size() != header.size())
      fail(line, "the row has " + std::to_string(v.size()) + " values, the header " + std::to_string(header.size()));
    if (!(v[0] > 0)) fail(line, "the frequency must be positive (Hz)");
    if (!frf.frequency_hz.empty() && !(v[0] > frf.frequency_hz.back()))
      fail(line, "the frequency must be above the previous row's (Hz, increasing)");
    Eigen::Matrix3cd H = Eigen::Matrix3cd::Zero();
    for (int r = 0; r < frf.axes; ++r)
      for (int c = 0; c < frf.axes; ++c) {
        const auto& w = where[size_t(3 * r + c)];
        H(r, c) = {v[size_t(w[0])], v[size_t(w[1])]};
      }
    frf.frequency_hz.push_back(v[0]);
    frf.H.push_back(H);
  }
  if (frf.frequency_hz.size() < 8) fail(line, "an FRF needs at least 8 rows (frequencies)");
  return frf;
}

Eigen::Matrix2cd in_plane_receptance(const MeasuredFrf& frf, double w) {
  const auto& fs = frf.frequency_hz;
  double f = w / (2 * M_PI);
  // the band's own ends, through 2 pi and back, may round a few ulps outside it
  if (f < fs.front() && f > fs.front() * (1 - 1e-12)) f = fs.front();
  if (f > fs.back() && f < fs.back() * (1 + 1e-12)) f = fs.back();
  if (!(f >= fs.front() && f <= fs.back())) {
    char text[200];
    std::snprintf(text, sizeof text, "%.6g Hz is outside the measured band %.6g to %.6g Hz", f, fs.front(), fs.back());
    throw UserError(frf.file + ": " + text);
  }
  size_t i = size_t(std::upper_bound(fs.begin(), fs.end(), f) - fs.begin());
  i = std::clamp<size_t>(i, 1, fs.size() - 1);
  const double s = (f - fs[i - 1]) / (fs[i] - fs[i - 1]);
  return ((1 - s) * frf.H[i - 1] + s * frf.H[i]).topLeftCorner<2, 2>();
}

}  // namespace robomill::milling
