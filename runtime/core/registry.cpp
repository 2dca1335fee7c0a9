#include "core/registry.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "core/error.hpp"
#include "generate.hpp"
#include "sha256.hpp"

namespace robomill {
using DescriptionFunction = const robomill_model_desc* (*)();
extern const DescriptionFunction shipped_models[];  // written by CMake
extern const char* const model_abi_header_text;     // written by CMake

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

CompiledModel compile_model_file(const std::string& model_file, bool verbose) {
  namespace fs = std::filesystem;
  if (!fs::exists(model_file)) throw UserError(model_file + ": no such model file");
  const auto spec = gen::read_model_file(model_file);
  const std::string hash = gen::sha256_hex(spec.source);
  const fs::path dir = fs::path(model_cache_directory()) / (spec.name + "-" + hash.substr(0, 16));
  CompiledModel result;
  result.library = (dir / (spec.name + ".so")).string();
  if (fs::exists(result.library)) {
    result.cached = true;
    return result;
  }
  auto t0 = std::chrono::steady_clock::now();
  const auto generated = gen::generate_model(model_file);
  auto t1 = std::chrono::steady_clock::now();
  result.generate_seconds = std::chrono::duration<double>(t1 - t0).count();
  fs::create_directories(dir / "include" / "robomill");
  gen::write_file_atomically((dir / "include" / "robomill" / "model_abi.h").string(), model_abi_header_text);
  const fs::path source = dir / (spec.name + ".cpp");
  gen::write_file_atomically(source.string(), generated.code);
  const std::string tmp = result.library + ".tmp" + std::to_string(::getpid());
  const char* cxx = std::getenv("CXX");
  const std::string command = std::string(cxx && *cxx ? cxx : ROBOMILL_CXX_COMPILER) +
                              " -std=c++17 -O2 -fPIC -shared -DROBOMILL_LOADABLE_MODEL -I\"" +
                              (dir / "include").string() + "\" \"" + source.string() + "\" -o \"" + tmp +
                              "\" 2>\"" + (dir / "compile.log").string() + "\"";
  if (verbose) std::cerr << "compiling " << spec.name << ": " << command << "\n";
  if (std::system(command.c_str()) != 0) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw UserError(model_file + ": the generated code did not compile; see " + (dir / "compile.log").string(), 1);
  }
  fs::rename(tmp, result.library);
  result.compile_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  return result;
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
  const CompiledModel compiled = compile_model_file(name_or_path, verbose);
  void* handle = ::dlopen(compiled.library.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) throw UserError(compiled.library + ": cannot load: " + ::dlerror(), 1);
  std::shared_ptr<void> library(handle, [](void* h) { ::dlclose(h); });
  auto entry = reinterpret_cast<robomill_model_entry_fn>(::dlsym(handle, ROBOMILL_MODEL_ENTRY));
  if (!entry) throw UserError(compiled.library + ": not a robomill model library", 1);
  return make_model(*entry(), library);
}

}  // namespace robomill
