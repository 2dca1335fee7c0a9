#include "core/registry.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>

#include "core/error.hpp"

namespace robomill {
using DescriptionFunction = const robomill_model_desc* (*)();
extern const DescriptionFunction shipped_models[];  // written by CMake

namespace {
ModelFileCompiler& installed_compiler() {
  static ModelFileCompiler compiler;
  return compiler;
}
}  // namespace

std::vector<std::string> shipped_model_names() {
  std::vector<std::string> names;
  for (int i = 0; shipped_models[i]; ++i) names.emplace_back(shipped_models[i]()->name);
  return names;
}

std::string model_cache_directory() {
  if (const char* dir = std::getenv("ROBOMILL_CACHE"); dir && *dir) return dir;
  if (const char* dir = std::getenv("XDG_CACHE_HOME"); dir && *dir) return std::string(dir) + "/robomill";
  if (const char* home = std::getenv("HOME"); home && *home) return std::string(home) + "/.cache/robomill";
  return (std::filesystem::temp_directory_path() / "robomill-cache").string();
}

void set_model_file_compiler(ModelFileCompiler compiler) { installed_compiler() = std::move(compiler); }

Model load_model_library(const std::string& path) {
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) throw UserError(path + ": cannot load: " + ::dlerror(), 1);
  std::shared_ptr<void> library(handle, [](void* h) { ::dlclose(h); });
  auto entry = reinterpret_cast<robomill_model_entry_fn>(::dlsym(handle, ROBOMILL_MODEL_ENTRY));
  if (!entry) throw UserError(path + ": not a robomill model library", 1);
  try {
    return make_model(*entry(), library);  // refuses another interface version before reading the rest
  } catch (const UserError& e) {
    throw UserError(path + ": " + e.what(), e.exit_code);
  }
}

Model load_model(const std::string& name_or_path, bool verbose) {
  for (int i = 0; shipped_models[i]; ++i)
    if (name_or_path == shipped_models[i]()->name) return make_model(*shipped_models[i]());
  if (name_or_path.find(".toml") == std::string::npos && !std::filesystem::exists(name_or_path)) {
    std::string known;
    for (const auto& n : shipped_model_names()) known += (known.empty() ? "" : ", ") + n;
    throw UserError("unknown model '" + name_or_path + "': not a shipped model (" + known +
                    ") nor a model file");
  }
  if (!installed_compiler())
    throw UserError(name_or_path + ": this program has no model generator linked in; compile the model "
                    "file with `robomill compile` or use a shipped model");
  return load_model_library(installed_compiler()(name_or_path, verbose).library);
}

}  // namespace robomill
