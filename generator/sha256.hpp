#pragma once
#include <string>

namespace robomill::gen {
// SHA-256 (FIPS 180-4) of a byte string, as 64 lowercase hex digits.
std::string sha256_hex(const std::string& data);
}
