#pragma once
// A measured tool-point FRF (an impact test's receptance matrix) read from CSV: columns
// frequency_hz, xx_re, xx_im, xy_re, xy_im, yx_re, yx_im, yy_re, yy_im (m/N), and xz_... to zz_...
// when the z row and column were measured. See docs/stability.md (robomill fit-modes).
#include <Eigen/Dense>
#include <string>
#include <vector>

namespace robomill::milling {

struct MeasuredFrf {
  std::string file;
  int axes = 2;                           // 2: x, y; 3: x, y, z
  std::vector<double> frequency_hz;       // increasing, > 0
  std::vector<Eigen::Matrix3cd> H;        // per frequency; the axes x axes block is measured
};

// UserError "FILE:LINE: what is wrong" for a missing or unknown column, a value that is not a
// finite number, a frequency not above the previous one or not positive, fewer than 8 rows.
MeasuredFrf read_frf_csv(const std::string& path);

// The in-plane 2 x 2 block at w (rad/s), linear in the real and imaginary parts between the two
// samples about it; UserError outside the measured band.
Eigen::Matrix2cd in_plane_receptance(const MeasuredFrf& frf, double w);

}  // namespace robomill::milling
