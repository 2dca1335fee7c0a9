// libFuzzer target over robomill's input readers (tools/ci-fuzz.sh): the first byte of an input
// picks the reader, the rest is the file's text. Model files are read and, when small, their
// equations built (symbols, frames, parameter checks); simulation, robot-machining and milling
// case files are read as `simulate`, `mill` and `lobes` read them. A UserError is the expected
// answer to a bad file; anything else (a crash, another exception, a leak, a hang) is a finding.
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>
#include <unistd.h>

#include "core/error.hpp"
#include "machining/robot_machining.hpp"
#include "mechanics.hpp"
#include "milling/case_file.hpp"
#include "model_file.hpp"
#include "simulate/case_file.hpp"

namespace {
// The case readers take a path: the text goes through one file per process.
std::string write_input(const std::string& text) {
  static const std::string path = "/tmp/robomill-fuzz-" + std::to_string(::getpid()) + ".toml";
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
  return path;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (data[0] % 3) {
      case 0: {
        const robomill::gen::ModelSpec spec = robomill::gen::parse_model_text(text, "fuzz.toml");
        // building is symbolic work that grows with the chain: small models only, so that one
        // input stays well under a second
        if (spec.coordinates.size() <= 4 && spec.beams.empty() && text.size() < 4000) {
          robomill::gen::Equations eq;
          robomill::gen::build_equations(spec, eq);
        }
        break;
      }
      case 1: {
        const std::string path = write_input(text);
        robomill::CaseSpec c = robomill::read_case_file(path);
        const robomill::machining::MachiningSpec m = robomill::machining::read_machining(path);
        robomill::machining::apply_to_case(m, c);
        break;
      }
      case 2: {
        const robomill::milling::MillingCase c = robomill::milling::read_milling_case(write_input(text));
        (void)c;
        break;
      }
    }
  } catch (const robomill::UserError&) {
    // the expected answer to a bad file
  }
  return 0;
}
