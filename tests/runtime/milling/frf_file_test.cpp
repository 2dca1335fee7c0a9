#include "milling/frf_file.hpp"

#include <catch2/catch.hpp>
#include <cstdio>
#include <fstream>

#include "core/error.hpp"

using namespace robomill;
using namespace robomill::milling;

namespace {
std::string write(const std::string& name, const std::string& text) {
  std::ofstream(name) << text;
  return name;
}
std::string error_of(const std::string& path) {
  try {
    read_frf_csv(path);
  } catch (const UserError& e) {
    std::remove(path.c_str());
    return e.what();
  }
  std::remove(path.c_str());
  return "";
}
std::string rows(int n, double f0 = 10) {
  std::string s;
  for (int i = 0; i < n; ++i) {
    const double f = f0 + i;
    s += std::to_string(f) + "," + std::to_string(f * 1e-6) + ",-1e-7,0,0,0,0," + std::to_string(2 * f * 1e-6) + ",3e-7\n";
  }
  return s;
}
const std::string header = "frequency_hz,xx_re,xx_im,xy_re,xy_im,yx_re,yx_im,yy_re,yy_im\n";
}  // namespace

TEST_CASE("an FRF CSV is read entry by entry and interpolated linearly between its rows", "[milling][frf]") {
  // Reference: the values written; xx_re = f * 1e-6 is linear in f, so its interpolation is exact.
  const std::string path = write("frf_file_test.csv", "# a comment\n" + header + rows(10));
  const MeasuredFrf frf = read_frf_csv(path);
  std::remove(path.c_str());
  REQUIRE(frf.axes == 2);
  REQUIRE(frf.frequency_hz.size() == 10);
  CHECK(frf.H[3](0, 0).real() == Approx(13e-6));
  CHECK(frf.H[3](1, 1) == std::complex<double>(26e-6, 3e-7));
  const Eigen::Matrix2cd G = in_plane_receptance(frf, 2 * M_PI * 12.25);
  CHECK(G(0, 0).real() == Approx(12.25e-6));
  CHECK(G(1, 1).real() == Approx(24.5e-6));
  CHECK_THROWS_AS(in_plane_receptance(frf, 2 * M_PI * 25), UserError);
}

TEST_CASE("a bad FRF CSV is refused with its line", "[milling][frf]") {
  CHECK(error_of(write("f1.csv", "frequency_hz,xx_re,xx_im\n" + rows(10))).find("f1.csv:1: missing column 'xy_re'") !=
        std::string::npos);
  CHECK(error_of(write("f2.csv", header + rows(3) + "12,1,1,1,1,1,1,1,1\n" + rows(6, 20))).find("f2.csv:5: the frequency must be above") !=
        std::string::npos);
  CHECK(error_of(write("f3.csv", header + rows(3) + "13.5,1,nan,1,1,1,1,1,1\n" + rows(6, 20))).find("f3.csv:5: 'nan'") !=
        std::string::npos);
  CHECK(error_of(write("f4.csv", header + rows(4))).find("at least 8 rows") != std::string::npos);
  CHECK(error_of(write("f5.csv", "frequency_hz,xx_re,xx_im,xy_re,xy_im,yx_re,yx_im,yy_re,yy_im,qq_re\n" + rows(10)))
            .find("unknown column 'qq_re'") != std::string::npos);
}
