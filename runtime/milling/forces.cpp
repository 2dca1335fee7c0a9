#include "milling/forces.hpp"

#include <cmath>
#include <numeric>

#include "core/error.hpp"
#include "milling/surface.hpp"

namespace robomill::milling {

Tool make_tool(const ToolGeometry& g, double axial_depth, double max_disc_thickness) {
  if (!(g.diameter > 0)) throw UserError("tool diameter must be positive");
  if (g.teeth < 1) throw UserError("tool needs at least one tooth");
  if (!(axial_depth > 0)) throw UserError("axial depth of cut must be positive");
  if (!(max_disc_thickness > 0)) throw UserError("maximum disc thickness must be positive");
  // bounded before the discs are allocated (and before the count overflows an int)
  if (axial_depth > 1) throw UserError("an axial depth of cut of more than 1 m is not milling");
  if (axial_depth / max_disc_thickness > 10000)
    throw UserError("more than 10000 axial discs: give a larger maximum disc thickness");
  if (!(std::abs(g.helix_angle) < 0.5 * M_PI)) throw UserError("helix angle must be below 90 deg");
  if (g.runout_offset < 0 || g.runout_offset >= 0.5 * g.diameter)
    throw UserError("runout offset must be in [0, radius)");
  Tool t;
  t.radius = 0.5 * g.diameter;
  t.teeth = g.teeth;
  std::vector<double> pitch = g.pitch_angles;
  if (pitch.empty()) pitch.assign(g.teeth, 2 * M_PI / g.teeth);
  if (int(pitch.size()) != g.teeth)
    throw UserError("tool has " + std::to_string(g.teeth) + " teeth but " +
                    std::to_string(pitch.size()) + " pitch angles");
  double total = std::accumulate(pitch.begin(), pitch.end(), 0.0);
  if (std::abs(total - 2 * M_PI) > 1e-6)
    throw UserError("tool pitch angles must add up to 2*pi rad (they add up to " +
                    std::to_string(total) + ")");
  for (double p : pitch)
    if (!(p > 0)) throw UserError("tool pitch angles must be positive");
  t.tooth_angle.resize(g.teeth);
  double a = 0;
  for (int j = 0; j < g.teeth; ++j) t.tooth_angle[j] = a, a += pitch[j];
  t.helix_angle = g.helix_angle;
  t.runout_offset = g.runout_offset;
  t.runout_angle = g.runout_angle;
  t.direction = g.rotation == Rotation::counter_clockwise ? 1.0 : -1.0;
  t.axial_depth = axial_depth;
  t.discs = std::max(1, int(std::ceil(axial_depth / max_disc_thickness - 1e-12)));
  t.disc_thickness = axial_depth / t.discs;
  t.edge_length = t.disc_thickness / std::cos(g.helix_angle);
  for (int k = 0; k < t.discs; ++k) {
    double z = (k + 0.5) * t.disc_thickness;
    t.disc_height.push_back(z);
    t.disc_lag.push_back(z * std::tan(g.helix_angle) / t.radius);
  }
  for (int k = 0; k < t.discs; ++k)
    for (int j = 0; j < t.teeth; ++j) {
      const double a = tooth_direction(t, j, k, 0.0);
      t.tooth_offset.emplace_back(std::cos(a), std::sin(a));
    }
  return t;
}

ForceWorkspace::ForceWorkspace(const Tool& tool)
    : chip_thickness(Eigen::MatrixXd::Zero(tool.teeth, tool.discs)),
      dforce_dcentre(Eigen::Matrix3d::Zero()),
      frozen(size_t(tool.teeth) * tool.discs) {
  candidates.reserve(4096);
}

Eigen::Vector3d cutting_force(const Tool& tool, const CuttingLaw& law, const Surface& surface,
                              double theta, const Eigen::Vector3d& tool_centre,
                              ForceWorkspace& ws) {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  ws.dforce_dcentre.setZero();
  const double R = tool.radius;
  const Eigen::Vector2d centre = runout_centre(tool, theta, tool_centre.head<2>());
  const bool again = ws.freeze && theta == ws.frozen_angle;
  if (ws.freeze) ws.frozen_angle = theta;
  const Eigen::Vector2d turn(std::cos(tool.direction * theta), std::sin(tool.direction * theta));
  for (int k = 0; k < tool.discs; ++k) {
    const double e = ws.engagement.empty() ? 1.0 : ws.engagement[size_t(k)];
    const double db = tool.disc_thickness * e;
    const double dS = (law.edge_per == EdgeMeasure::edge_length ? tool.edge_length : tool.disc_thickness) * e;
    for (int j = 0; j < tool.teeth; ++j) {
      if (!(e > 0)) {
        ws.chip_thickness(j, k) = 0;
        continue;
      }
      const Eigen::Vector2d radial = tooth_radial(tool, j, k, turn);
      const Eigen::Vector2d tangential = tool.direction * Eigen::Vector2d(-radial.y(), radial.x());
      ChipHit hit;
      ChipHit& kept = ws.frozen[size_t(k) * tool.teeth + j];
      if (again) {
        hit = surface.chip_again(k, centre, radial, R, kept);
      } else {
        ws.candidates.clear();  // only the cells the tooth's radial line crosses
        surface.gather_segment(k, centre, centre + R * radial, ws.candidates);
        hit = surface.chip(k, centre, radial, R, ws.candidates);
        if (ws.freeze) kept = hit;
      }
      ws.chip_thickness(j, k) = hit.thickness;
      if (hit.thickness <= 0) continue;
      const double h = hit.thickness;
      // Edge weight: the ramp in h times the exit fade (both 1 past the first edge_ramp of chip).
      // The ramp x (4 - 3 x), x = h / edge_ramp, rises from 0 to 1 with a mean of 1 over x in
      // [0, 1]: where h grows linearly with the tooth angle (a tooth entering or leaving at
      // h = 0) the mean force is that of the full edge force from h = 0, to O(edge_ramp / c)^2.
      const bool ramping = h < law.edge_ramp;
      const double x = h / law.edge_ramp;
      const double ramp = ramping ? x * (4 - 3 * x) : 1.0, w = ramp * hit.fade;
      const double dramp_dh = ramping ? (4 - 6 * x) / law.edge_ramp : 0.0;
      const double Ft = law.Kte * dS * w + law.Ktc * h * db;
      const double Fr = law.Kre * dS * w + law.Krc * h * db;
      const double Fa = law.Kae * dS * w + law.Kac * h * db;
      // [B] of Eq. 5: the tangential force opposes the cutting velocity, the radial force pushes
      // the tool away from the material.
      force.head<2>() += -Ft * tangential - Fr * radial;
      force.z() += Fa;
      Eigen::Vector3d dF_dh, dF_dw;
      dF_dh.head<2>() = (-law.Ktc * tangential - law.Krc * radial) * db;
      dF_dh.z() = law.Kac * db;
      dF_dw.head<2>() = (-law.Kte * tangential - law.Kre * radial) * dS;
      dF_dw.z() = law.Kae * dS;
      const Eigen::Vector2d dw = hit.fade * dramp_dh * hit.dthickness_dcentre + ramp * hit.dfade_dcentre;
      ws.dforce_dcentre.leftCols<2>() += dF_dh * hit.dthickness_dcentre.transpose() + dF_dw * dw.transpose();
    }
  }
  return force;
}

}  // namespace robomill::milling
