#include "stock/stock_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>

#include "core/files.hpp"

namespace robomill::stock {
namespace {
using Eigen::Vector3d;

// The segments of column (ix, iy), none outside the grid.
const std::vector<Segment>& column(const DexelStock& s, int ix, int iy) {
  static const std::vector<Segment> none;
  if (ix < 0 || iy < 0 || ix >= s.cells(0) || iy >= s.cells(1)) return none;
  return s.grid(2).line[size_t(ix) + size_t(s.cells(0)) * iy];
}

// a minus b for sorted disjoint segment lists
void difference(const std::vector<Segment>& a, const std::vector<Segment>& b, std::vector<Segment>& out) {
  out.clear();
  size_t j = 0;
  for (const Segment& s : a) {
    double lo = s.lo;
    while (j < b.size() && b[j].hi <= lo) ++j;
    size_t m = j;
    while (lo < s.hi) {
      if (m >= b.size() || b[m].lo >= s.hi) {
        out.push_back({lo, s.hi});
        break;
      }
      if (b[m].lo > lo) out.push_back({lo, b[m].lo});
      lo = std::max(lo, b[m].hi);
      ++m;
    }
  }
}

struct MeshBuilder {
  const DexelStock& s;
  std::vector<Triangle> out;
  std::vector<double> left, right;
  double X(int i) const { return s.lower().x() + i * s.cell().x(); }
  double Y(int j) const { return s.lower().y() + j * s.cell().y(); }
  // The segment ends on the corner line at grid vertex (I, J) strictly between z0 and z1, with both.
  void breakpoints(int I, int J, double z0, double z1, std::vector<double>& z) const {
    z.clear();
    z.push_back(z0);
    for (int di = -1; di <= 0; ++di)
      for (int dj = -1; dj <= 0; ++dj)
        for (const Segment& g : column(s, I + di, J + dj))
          for (double e : {g.lo, g.hi})
            if (e > z0 && e < z1) z.push_back(e);
    std::sort(z.begin(), z.end());
    z.erase(std::unique(z.begin(), z.end()), z.end());
    z.push_back(z1);
  }
  void add(const Vector3d& a, const Vector3d& b, const Vector3d& c, const Vector3d& normal) {
    if ((b - a).cross(c - a).dot(normal) >= 0)
      out.push_back({a, b, c});
    else
      out.push_back({a, c, b});
  }
  // A vertical wall between corner points pa and pb (x, y) over [z0, z1], facing `normal`: a strip
  // between the two split vertical edges.
  void wall(int Ia, int Ja, int Ib, int Jb, double z0, double z1, const Vector3d& normal) {
    breakpoints(Ia, Ja, z0, z1, left);
    breakpoints(Ib, Jb, z0, z1, right);
    const double xa = X(Ia), ya = Y(Ja), xb = X(Ib), yb = Y(Jb);
    size_t i = 0, j = 0;
    while (i + 1 < left.size() || j + 1 < right.size()) {
      const Vector3d A(xa, ya, left[i]), B(xb, yb, right[j]);
      if (j + 1 < right.size() && (i + 1 >= left.size() || right[j + 1] <= left[i + 1])) {
        add(A, B, Vector3d(xb, yb, right[j + 1]), normal);
        ++j;
      } else {
        add(A, B, Vector3d(xa, ya, left[i + 1]), normal);
        ++i;
      }
    }
  }
  void square(int ix, int iy, double z, const Vector3d& normal) {
    const Vector3d a(X(ix), Y(iy), z), b(X(ix + 1), Y(iy), z), c(X(ix + 1), Y(iy + 1), z), d(X(ix), Y(iy + 1), z);
    add(a, b, c, normal);
    add(a, c, d, normal);
  }
};
}  // namespace

std::vector<Triangle> stock_mesh(const DexelStock& s) {
  MeshBuilder m{s, {}, {}, {}};
  std::vector<Segment> d;
  const int nx = s.cells(0), ny = s.cells(1);
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix)
      for (const Segment& g : column(s, ix, iy)) {
        m.square(ix, iy, g.hi, Vector3d::UnitZ());
        m.square(ix, iy, g.lo, -Vector3d::UnitZ());
      }
  // walls between x neighbours (ix - 1, iy) | (ix, iy) at x = X(ix), and y neighbours
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix <= nx; ++ix) {
      const auto &a = column(s, ix - 1, iy), &b = column(s, ix, iy);
      difference(a, b, d);
      for (const Segment& g : d) m.wall(ix, iy, ix, iy + 1, g.lo, g.hi, Vector3d::UnitX());
      difference(b, a, d);
      for (const Segment& g : d) m.wall(ix, iy, ix, iy + 1, g.lo, g.hi, -Vector3d::UnitX());
    }
  for (int iy = 0; iy <= ny; ++iy)
    for (int ix = 0; ix < nx; ++ix) {
      const auto &a = column(s, ix, iy - 1), &b = column(s, ix, iy);
      difference(a, b, d);
      for (const Segment& g : d) m.wall(ix, iy, ix + 1, iy, g.lo, g.hi, Vector3d::UnitY());
      difference(b, a, d);
      for (const Segment& g : d) m.wall(ix, iy, ix + 1, iy, g.lo, g.hi, -Vector3d::UnitY());
    }
  return std::move(m.out);
}

double mesh_volume(const std::vector<Triangle>& mesh) {
  double v = 0;
  for (const auto& t : mesh) v += t[0].dot(t[1].cross(t[2]));
  return v / 6;
}

void write_stock_stl(const DexelStock& stock, const std::string& path) {
  const auto mesh = stock_mesh(stock);
  std::string bytes(80, '\0');
  std::memcpy(bytes.data(), "robomill dexel stock, m", 23);
  const uint32_t n = uint32_t(mesh.size());
  bytes.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : mesh) {
    const Vector3d nrm = (t[1] - t[0]).cross(t[2] - t[0]).normalized();
    float f[12];
    for (int i = 0; i < 3; ++i) f[i] = float(nrm[i]);
    for (int v = 0; v < 3; ++v)
      for (int i = 0; i < 3; ++i) f[3 + 3 * v + i] = float(t[size_t(v)][i]);
    bytes.append(reinterpret_cast<const char*>(f), sizeof f);
    bytes.append(2, '\0');
  }
  write_file_atomically(path, bytes);
}

void write_stock_height_csv(const DexelStock& stock, const std::string& path) {
  std::ostringstream o;
  o.precision(10);
  o << "x_m,y_m,height_m\n";
  for (int iy = 0; iy < stock.cells(1); ++iy)
    for (int ix = 0; ix < stock.cells(0); ++ix) {
      const double h = stock.height(ix, iy);
      o << stock.centre(0, ix) << ',' << stock.centre(1, iy) << ',';
      if (std::isnan(h))
        o << "nan\n";
      else
        o << h << '\n';
    }
  write_file_atomically(path, o.str());
}

}  // namespace robomill::stock
