#pragma once
// What a run writes of the dexel stock: the machined part as a closed triangle mesh (stock.stl)
// and its height map (stock_height.csv).
#include <Eigen/Dense>
#include <array>
#include <string>
#include <vector>

#include "stock/dexel.hpp"

namespace robomill::stock {

using Triangle = std::array<Eigen::Vector3d, 3>;  // counter-clockwise seen from outside

// The boundary of the union of the z lines' columns: each segment is a prism of its cell's
// cross-section, so the mesh's volume is the z lines' volume exactly. Faces: each segment's top
// and bottom square, and the side walls where a neighbouring column (or the outside) has no
// material; the walls' vertical edges are split at every segment end on their corner line, so
// that each edge of the mesh is met by triangles on both sides (closed, no T-junctions).
std::vector<Triangle> stock_mesh(const DexelStock& stock);

// Volume enclosed by a closed mesh (divergence theorem), m^3.
double mesh_volume(const std::vector<Triangle>& mesh);

// Binary STL (m) of stock_mesh, atomically.
void write_stock_stl(const DexelStock& stock, const std::string& path);

// x_m,y_m,height_m at every z line's cell centre, x fastest; height the top of its material,
// "nan" where none is left. Atomically.
void write_stock_height_csv(const DexelStock& stock, const std::string& path);

}  // namespace robomill::stock
