#pragma once
// A double as printf's "%.10g" writes it (the time series' number format), several times faster
// than std::to_chars with a precision, which gives the same text.
#include <string>

namespace robomill {

// Writes v as "%.10g" would into out (at least 32 chars, some written past the end); returns the end of the text.
char* write_number_10g(char* out, double v);

// Appends v as "%.10g" would write it.
inline void append_number_10g(std::string& line, double v) {
  char buf[32];
  line.append(buf, write_number_10g(buf, v));
}

}  // namespace robomill
