#pragma once
// What every TOML input of robomill (model files, simulation cases, milling cases) checks the same
// way: syntax errors and unknown keys reported as FILE:LINE: what is wrong.
#include <initializer_list>
#include <string>
#include <toml++/toml.h>

#include "core/error.hpp"

namespace robomill {

inline int toml_line(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

// Parses TOML text; a syntax error becomes UserError("FILE:LINE: ...").
inline toml::table parse_toml(const std::string& text, const std::string& file) {
  try {
    return toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw UserError(file + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
  }
}

// A misspelt key is a mistake, not something to ignore.
inline void check_known_keys(const toml::table& t, std::initializer_list<const char*> keys,
                             const std::string& where, const std::string& file) {
  for (auto&& [k, v] : t) {
    bool ok = false;
    for (auto* key : keys) ok = ok || k.str() == key;
    if (!ok)
      throw UserError(file + ":" + std::to_string(toml_line(v)) + ": unknown key '" + std::string(k.str()) + "' in " + where);
  }
}

}  // namespace robomill
