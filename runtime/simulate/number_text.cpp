#include "simulate/number_text.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace robomill {
namespace {

// 10^k, k in [-300, 300], as the sum of two doubles (from the extended-precision power).
struct Powers {
  std::array<double, 601> hi, lo;
  Powers() {
    for (int k = -300; k <= 300; ++k) {
      const long double p = std::pow(10.0L, k);
      hi[size_t(k + 300)] = static_cast<double>(p);
      lo[size_t(k + 300)] = static_cast<double>(p - static_cast<long double>(hi[size_t(k + 300)]));
    }
  }
};
const Powers& powers() {
  static const Powers table;
  return table;
}

// a * b - p exactly, p = a * b rounded (the fma instruction when the build targets it, else
// Dekker's product of halves: both without a library call)
inline double product_error(double a, double b, double p) {
#ifdef __FMA__
  return std::fma(a, b, -p);
#else
  constexpr double split = 134217729.0;  // 2^27 + 1
  const double ca = split * a, cb = split * b;
  const double ah = ca - (ca - a), al = a - ah, bh = cb - (cb - b), bl = b - bh;
  return ((ah * bh - p) + ah * bl + al * bh) + al * bl;
#endif
}

char* exact(char* out, double v) {
  return std::to_chars(out, out + 24, v, std::chars_format::general, 10).ptr;
}

const char digit_pairs[] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";

}  // namespace

// |v| times 10^(9 - X) as a sum of two doubles (an exact product by fma and the power's second
// part) is within about 1e-9 of its exact value below 1e10 (the power is good to about 2^-64
// relative: powl's error); its rounding to an integer, the 10 significant digits, is certain
// unless its fraction is within 1e-6 of one half, where (one number in about a million) the
// exact conversion decides. Zero, non-finite numbers, magnitudes outside [1e-290, 1e290] and
// targets without an extended long double (the table's source) take the exact path.
char* write_number_10g(char* out, double v) {
  if constexpr (std::numeric_limits<long double>::digits < 64) return exact(out, v);
  if (v == 0) {  // (two fifths of the paper flexible case's numbers)
    if (std::signbit(v)) *out++ = '-';
    *out++ = '0';
    return out;
  }
  const double a = std::fabs(v);
  if (!(a >= 1e-290 && a <= 1e290)) return exact(out, v);
  uint64_t bits;
  std::memcpy(&bits, &a, sizeof bits);
  const int e2 = int(bits >> 52) - 1023;  // a in [2^e2, 2^(e2+1)): a normal number here
  int x = (e2 * 78913) >> 18;  // floor(e2 log10(2)) (|e2| < 2600): the decimal exponent, maybe one low
  const Powers& pw = powers();
  double h = 0, l = 0;
  auto scale = [&] {
    const size_t k = size_t(9 - x + 300);
    h = a * pw.hi[k];
    l = product_error(a, pw.hi[k], h) + a * pw.lo[k];
  };
  scale();
  if (h >= 1e10) {
    ++x;
    scale();
  } else if (h < 1e9) {
    --x;
    scale();
  }
  // h + l: whole part w and fraction f (h - w is exact below 2^52; h is positive, so truncation
  // is the floor, without a library call)
  double w = double(static_cast<int64_t>(h));
  double f = (h - w) + l;
  if (f < 0) w -= 1, f += 1;
  else if (f >= 1) w += 1, f -= 1;
  if (std::fabs(f - 0.5) < 1e-6) return exact(out, v);
  uint64_t r = static_cast<uint64_t>(w) + (f > 0.5 ? 1 : 0);
  if (r >= 10000000000ULL) r /= 10, ++x;  // 9.9999999996 -> 10.00000000
  if (r < 1000000000ULL || r >= 10000000000ULL) return exact(out, v);  // (h, l at a boundary)
  // the 10 digits, then without trailing zeros; copies of a fixed length (no library call), the
  // text ending where the digits do
  char d[24] = {};
  for (int i = 8; i >= 0; i -= 2) {
    std::memcpy(d + i, digit_pairs + 2 * (r % 100), 2);
    r /= 100;
  }
  int nd = 10;
  while (nd > 1 && d[nd - 1] == '0') --nd;
  char* p = out;
  if (v < 0) *p++ = '-';
  if (x >= -4 && x < 10) {  // fixed
    if (x >= 0) {
      const int integer = x + 1;
      std::memcpy(p, d, 10);
      p += integer;
      if (nd > integer) {
        *p++ = '.';
        std::memcpy(p, d + integer, 10);
        p += nd - integer;
      }
    } else {
      std::memcpy(p, "0.0000", 6);
      p += 1 - x;  // "0." and -x - 1 zeros
      std::memcpy(p, d, 10);
      p += nd;
    }
  } else {  // scientific, at least two exponent digits
    *p++ = d[0];
    if (nd > 1) {
      *p++ = '.';
      std::memcpy(p, d + 1, 10);
      p += nd - 1;
    }
    *p++ = 'e';
    *p++ = x < 0 ? '-' : '+';
    int ex = x < 0 ? -x : x;
    if (ex >= 100) *p++ = char('0' + ex / 100), ex %= 100;
    std::memcpy(p, digit_pairs + 2 * ex, 2);
    p += 2;
  }
  return p;
}

}  // namespace robomill
