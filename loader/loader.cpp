#include "loader.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "core/files.hpp"
#include "core/run_program.hpp"
#include "generate.hpp"
#include "core/sha256.hpp"

namespace robomill {
extern const char* const model_abi_header_text;  // written by CMake

namespace {
// The instruction set flag of the build (ROBOMILL_NATIVE_MODELS: "-march=native", else "") and,
// with it, what the cache key holds of this machine: a library built for one CPU's instructions
// is never loaded on another sharing the cache (a home directory on several machines).
std::string architecture_key() {
  const std::string flag = ROBOMILL_MODEL_ARCH_FLAG;
  if (flag.empty()) return "";
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line, model, flags;
  while ((model.empty() || flags.empty()) && std::getline(cpuinfo, line)) {
    if (model.empty() && line.rfind("model name", 0) == 0) model = line;
    if (flags.empty() && line.rfind("flags", 0) == 0) flags = line;
  }
  return "-native" + sha256_hex(model + "\n" + flags).substr(0, 8);
}
}  // namespace

CompiledModel compile_model_file(const std::string& model_file, bool verbose, const CompileOptions& options) {
  namespace fs = std::filesystem;
  if (!fs::exists(model_file)) throw UserError(model_file + ": no such model file");
  const auto spec = gen::read_model_file(model_file);
  const std::string hash = sha256_hex(spec.source);
  const std::string variant = std::string(options.formulation == gen::Formulation::body_partials ? "-body-partials" : "") +
                              (options.optimize ? architecture_key() : "-O0") +
                              (options.jacobians == gen::JacobianMethod::by_size
                                   ? std::string()
                                   : std::string("-") + gen::jacobian_method_name(options.jacobians) + "-jacobians");
  // The interface is part of the key, by its version and the hash of its header's text: a library
  // built against another interface (another build's edit of the same version) is never picked up.
  // So is the generator, by the hash of its sources: one that writes other equations (a fix, a new
  // formulation) regenerates rather than loading what an older one wrote.
  const std::string abi_hash = sha256_hex(model_abi_header_text).substr(0, 8);
  const fs::path dir = fs::path(model_cache_directory()) /
                       (spec.name + "-" + hash.substr(0, 16) + "-abi" + std::to_string(ROBOMILL_ABI_VERSION) + "-" +
                        abi_hash + "-gen" + ROBOMILL_GENERATOR_HASH + variant);
  CompiledModel result;
  result.library = (dir / (spec.name + ".so")).string();
  if (fs::exists(result.library)) {
    result.cached = true;
    return result;
  }
  auto t0 = std::chrono::steady_clock::now();
  // As many translation units as cores: the parts of long functions compile in parallel.
  const int units = static_cast<int>(std::max(1u, std::min(8u, std::thread::hardware_concurrency())));
  const auto generated = gen::generate_model(model_file, units, options.formulation, options.jacobians);
  auto t1 = std::chrono::steady_clock::now();
  result.generate_seconds = std::chrono::duration<double>(t1 - t0).count();
  fs::create_directories(dir / "include" / "robomill");
  write_file_atomically((dir / "include" / "robomill" / "model_abi.h").string(), model_abi_header_text);
  const std::string tmp = result.library + ".tmp" + std::to_string(::getpid());
  const char* cxx = std::getenv("CXX");
  // CXX may name a launcher and a compiler ("ccache g++"): words, never shell syntax.
  const std::vector<std::string> compiler = split_words(cxx && *cxx ? cxx : ROBOMILL_CXX_COMPILER);
  if (compiler.empty()) throw UserError("CXX names no compiler");
  const std::string log = (dir / "compile.log").string();
  // Each translation unit to an object in parallel, then one link; argument vectors, no shell, so
  // that no path (the cache directory, ROBOMILL_CACHE) is read as shell syntax.
  const auto names = gen::source_file_names(generated);
  std::vector<std::vector<std::string>> commands;
  std::vector<std::string> objects;
  for (size_t k = 0; k < names.size(); ++k) {
    const fs::path source = dir / names[k];
    write_file_atomically(source.string(), k == 0 ? generated.code : generated.parts[k - 1]);
    objects.push_back(source.string() + ".o" + std::to_string(::getpid()));
    std::vector<std::string> c = compiler;
    if (options.optimize && *ROBOMILL_MODEL_ARCH_FLAG) c.push_back(ROBOMILL_MODEL_ARCH_FLAG);
    for (const std::string& a : {std::string("-std=c++17"), std::string(options.optimize ? "-O2" : "-O0"),
                                 std::string("-fPIC"), std::string("-c"), std::string("-DROBOMILL_LOADABLE_MODEL"),
                                 "-I" + (dir / "include").string(), source.string(), std::string("-o"), objects.back()})
      c.push_back(a);
    commands.push_back(c);
  }
  std::vector<std::string> link = compiler;
  link.insert(link.end(), {"-shared", "-o", tmp});
  link.insert(link.end(), objects.begin(), objects.end());
  auto text = [](const std::vector<std::string>& argv) {
    std::string s;
    for (const auto& a : argv) s += (s.empty() ? "" : " ") + a;
    return s;
  };
  if (verbose)
    for (const auto& c : commands) std::cerr << "compiling " << spec.name << ": " << text(c) << "\n";
  std::vector<int> status(commands.size(), 0);
  {
    std::atomic<size_t> next{0};
    std::vector<std::thread> workers;
    const size_t jobs = std::min<size_t>(commands.size(), std::max(1u, std::thread::hardware_concurrency()));
    for (size_t w = 0; w < jobs; ++w)
      workers.emplace_back([&] {
        for (size_t k; (k = next++) < commands.size();)
          status[k] = run_program(commands[k], log + "." + std::to_string(k));
      });
    for (auto& w : workers) w.join();
  }
  bool ok = true;
  for (int st : status) ok = ok && st == 0;
  ok = ok && run_program(link, log + ".link") == 0;
  {  // one log for the user
    std::ofstream all(log, std::ios::binary);
    for (size_t k = 0; k <= commands.size(); ++k) {
      const std::string part = k < commands.size() ? log + "." + std::to_string(k) : log + ".link";
      all << std::ifstream(part, std::ios::binary).rdbuf();
      std::error_code ec;
      fs::remove(part, ec);
    }
  }
  for (const auto& o : objects) {
    std::error_code ec;
    fs::remove(o, ec);
  }
  if (!ok) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw UserError(model_file + ": the generated code did not compile; see " + log, 1);
  }
  fs::rename(tmp, result.library);
  result.compile_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  return result;
}

void install_model_file_loader() {
  set_model_file_compiler([](const std::string& file, bool verbose) { return compile_model_file(file, verbose); });
}

}  // namespace robomill
