// The time series' number text against its reference, C's printf "%.10g" (snprintf), and the
// exact std::to_chars the writer used before: byte for byte.
#include <catch2/catch.hpp>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "simulate/number_text.hpp"

namespace {
std::string fast(double v) {
  char buf[32];
  return std::string(buf, robomill::write_number_10g(buf, v));
}
std::string printf_10g(double v) {
  char buf[64];
  return std::string(buf, size_t(std::snprintf(buf, sizeof buf, "%.10g", v)));
}
std::string to_chars_10g(double v) {
  char buf[64];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 10).ptr);
}
}  // namespace

TEST_CASE("number text: %.10g for random, rounding-edge and special numbers", "[simulate][number_text]") {
  std::mt19937_64 random(24);
  std::normal_distribution<double> normal;
  std::vector<double> values;
  for (int i = 0; i < 200000; ++i) values.push_back(normal(random) * std::pow(10.0, int(random() % 60) - 30));
  for (int i = 0; i < 200000; ++i) {  // every bit pattern, subnormals, NaN and infinities among them
    const uint64_t bits = random();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    values.push_back(v);
  }
  for (int k = -320; k <= 308; ++k) {  // powers of ten, their neighbours, ten digits and a half
    const double p = std::pow(10.0, k);
    for (double m : {1.0, -1.0, 9.9999999995, 9.99999999949999, 9.9999999994999999, 1.00000000005, 1.23456789015,
                     2.5, 0.5, 5.0000000005})
      values.push_back(m * p);
    values.push_back(std::nextafter(p, 0.0));
    values.push_back(std::nextafter(p, 2 * p));
  }
  for (int i = 0; i < 20000; ++i) {  // decimal fractions, binary fractions, large integers, ties
    values.push_back(i / 1000.0);
    values.push_back(i * 0.25);
    values.push_back(double(random() % 100000000000ULL));
    values.push_back(double(random() % 10000000000ULL) + 0.5);
  }
  for (double v : {0.0, -0.0, 1e-4, 9.99999999995e-5, 1e10, 9999999999.5, 1e-290, 1e290, 5e-324,
                   std::numeric_limits<double>::max(), std::numeric_limits<double>::min(),
                   std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()})
    values.push_back(v);
  long differ_printf = 0, differ_to_chars = 0;
  for (double v : values) {
    const std::string text = fast(v);
    if (!std::isnan(v) && text != printf_10g(v)) ++differ_printf;  // (printf may write -nan)
    if (text != to_chars_10g(v)) ++differ_to_chars;
  }
  INFO(values.size() << " numbers");
  CHECK(differ_printf == 0);
  CHECK(differ_to_chars == 0);
  CHECK(fast(-0.0) == "-0");
  CHECK(fast(0.1) == "0.1");
  CHECK(fast(1.0 / 3) == "0.3333333333");
  CHECK(fast(-1.5e-7) == "-1.5e-07");
  CHECK(fast(123456789012.0) == "1.23456789e+11");
  CHECK(fast(0.99999999996) == "1");
}

TEST_CASE("number text: appended to a line", "[simulate][number_text]") {
  std::string line = "t=";
  robomill::append_number_10g(line, 2.5e-4);
  line += ',';
  robomill::append_number_10g(line, -1.570796327);
  CHECK(line == "t=0.00025,-1.570796327");
}
