#pragma once
// Reading the machined part a dexel run writes (stock.stl, stock_height.csv) as a user would: from
// the files alone, not the stock's code, so that the tests' references are independent of it.
#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <unordered_map>
#include <vector>

namespace robomill::test {

// A binary STL's triangles, the vertices as written (float), in the file's order.
struct StlMesh {
  std::vector<std::array<Eigen::Vector3f, 3>> triangles;

  // A triangle with two vertices at one point (a wall between two columns whose tops differ by
  // less than a float's resolution, written as floats): no area, no volume, no edge of the solid.
  static bool degenerate(const std::array<Eigen::Vector3f, 3>& t) { return t[0] == t[1] || t[1] == t[2] || t[2] == t[0]; }
  size_t degenerate_count() const {
    size_t n = 0;
    for (const auto& t : triangles) n += degenerate(t);
    return n;
  }
  // The directed edges a -> b of the triangles with an area, counted.
  struct EdgeCount {
    size_t faces = 0;
    size_t unmatched = 0;     // edges used more often one way than the other: the mesh is open there
    size_t non_manifold = 0;  // edges (either way) used more than once each way: two columns touching along an edge
  };
  EdgeCount edges() const {
    using Key = std::array<uint32_t, 6>;  // the two ends' bits
    struct Hash {
      size_t operator()(const Key& k) const {
        uint64_t h = 1469598103934665603ull;
        for (uint32_t v : k) h = (h ^ v) * 1099511628211ull;
        return size_t(h);
      }
    };
    auto key = [](const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
      const float v[6] = {a.x() + 0.f, a.y() + 0.f, a.z() + 0.f, b.x() + 0.f, b.y() + 0.f, b.z() + 0.f};  // -0 as +0
      Key k;
      std::memcpy(k.data(), v, sizeof v);
      return k;
    };
    std::unordered_map<Key, int, Hash> count;
    count.reserve(3 * triangles.size());
    EdgeCount out;
    for (const auto& t : triangles) {
      if (degenerate(t)) continue;
      ++out.faces;
      for (int k = 0; k < 3; ++k) ++count[key(t[size_t(k)], t[size_t((k + 1) % 3)])];
    }
    for (const auto& [k, n] : count) {
      const Key reverse = {k[3], k[4], k[5], k[0], k[1], k[2]};
      const auto r = count.find(reverse);
      if (r == count.end() || r->second != n) ++out.unmatched;
      if (n > 1 && k < reverse) ++out.non_manifold;
    }
    return out;
  }
  // Closed and consistently oriented: every directed edge a -> b met as often by b -> a (the
  // triangles without area left out). Vertices compared as floats (a writer that welds its
  // vertices writes the same floats for the same point).
  bool closed_and_oriented() const {
    const EdgeCount e = edges();
    return e.faces > 0 && e.unmatched == 0;
  }
  // Enclosed volume by the divergence theorem: the sum of the signed tetrahedra (origin, a, b, c).
  double volume() const {
    double v = 0;
    for (const auto& t : triangles) {
      const Eigen::Vector3d a = t[0].cast<double>(), b = t[1].cast<double>(), c = t[2].cast<double>();
      v += a.dot(b.cross(c)) / 6;
    }
    return v;
  }
  Eigen::AlignedBox3d bounds() const {
    Eigen::AlignedBox3d box;
    for (const auto& t : triangles)
      for (const auto& p : t) box.extend(p.cast<double>());
    return box;
  }
  // The top of the part over each cell: of the faces facing up (the geometric normal, from the
  // vertex order, along +z), the highest over each (x, y) square of side `cell` whose lower corner
  // is (x0 + i cell, y0 + j cell); keyed by (i, j).
  std::map<std::pair<int, int>, double> top_heights(double x0, double y0, double cell) const {
    std::map<std::pair<int, int>, double> top;
    for (const auto& t : triangles) {
      const Eigen::Vector3d a = t[0].cast<double>(), b = t[1].cast<double>(), c = t[2].cast<double>();
      const Eigen::Vector3d n = (b - a).cross(c - a);
      if (!(n.z() > 0.999 * n.norm()) || a.z() != b.z() || a.z() != c.z()) continue;
      const Eigen::Vector3d centroid = (a + b + c) / 3;
      const std::pair<int, int> key(int(std::floor((centroid.x() - x0) / cell)), int(std::floor((centroid.y() - y0) / cell)));
      const auto it = top.find(key);
      if (it == top.end() || it->second < a.z()) top[key] = a.z();
    }
    return top;
  }
};

// Reads a binary STL: an 80-byte header, the triangle count (uint32, little-endian), then per
// triangle the normal and three vertices (12 floats) and a 2-byte attribute. Throws when the file
// is not one (its length must be 84 + 50 n).
inline StlMesh read_binary_stl(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path.string());
  char header[80];
  uint32_t n = 0;
  in.read(header, 80);
  in.read(reinterpret_cast<char*>(&n), 4);
  if (!in || std::filesystem::file_size(path) != 84 + 50 * uint64_t(n))
    throw std::runtime_error(path.string() + " is not a binary STL");
  StlMesh m;
  m.triangles.resize(n);
  char record[50];
  for (uint32_t i = 0; i < n; ++i) {
    in.read(record, 50);
    float f[12];
    std::memcpy(f, record, sizeof f);
    for (int v = 0; v < 3; ++v) m.triangles[i][size_t(v)] = Eigen::Vector3f(f[3 + 3 * v], f[4 + 3 * v], f[5 + 3 * v]);
  }
  return m;
}

}  // namespace robomill::test
