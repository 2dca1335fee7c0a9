// robomill-gen MODEL.toml --out DIR: the generator as the build runs it.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>

#include "core/error.hpp"
#include "generate.hpp"

int main(int argc, char** argv) {
  std::string model, out = ".";
  bool quiet = false;
  int units = 1;
  auto formulation = robomill::gen::Formulation::recursive;
  auto jacobians = robomill::gen::JacobianMethod::by_size;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (a == "--units" && i + 1 < argc) {
      units = std::atoi(argv[++i]);
      if (units < 1) {
        std::cerr << "robomill-gen: --units takes a positive number\n";
        return 2;
      }
    } else if (a == "--formulation" && i + 1 < argc) {
      const std::string f = argv[++i];
      if (f == "recursive") {
        formulation = robomill::gen::Formulation::recursive;
      } else if (f == "body-partials") {
        formulation = robomill::gen::Formulation::body_partials;
      } else {
        std::cerr << "robomill-gen: --formulation is recursive or body-partials, not '" << f << "'\n";
        return 2;
      }
    } else if (a == "--jacobians" && i + 1 < argc) {
      const std::string j = argv[++i];
      using robomill::gen::JacobianMethod;
      bool known = false;
      for (JacobianMethod m : {JacobianMethod::by_size, JacobianMethod::symbolic, JacobianMethod::tangent,
                               JacobianMethod::differences})
        if (j == robomill::gen::jacobian_method_name(m)) jacobians = m, known = true;
      if (!known) {
        std::cerr << "robomill-gen: --jacobians is by-size, symbolic, tangent or differences, not '" << j << "'\n";
        return 2;
      }
    } else if (a == "--quiet") {
      quiet = true;
    } else if (a == "--help" || a == "-h") {
      std::cout << "usage: robomill-gen MODEL.toml [--out DIR] [--units N] [--formulation recursive|body-partials]\n"
                   "                    [--jacobians by-size|symbolic|tangent|differences] [--quiet]\n"
                   "Generates DIR/NAME.cpp, the equations of motion of the model; with --units N the parts of\n"
                   "long functions are spread over N translation units NAME.cpp, NAME_2.cpp, ... NAME_N.cpp. body-partials is the\n"
                   "reference formulation (every body's partial velocities), recursive the default. --jacobians:\n"
                   "symbolic up to 8 coordinates, tangent code up to 100, central differences of M + f above\n"
                   "(by-size, the default), or one of them for any size.\n";
      return 0;
    } else if (model.empty()) {
      model = a;
    } else {
      std::cerr << "robomill-gen: unexpected argument '" << a << "'\n";
      return 2;
    }
  }
  if (model.empty()) {
    std::cerr << "usage: robomill-gen MODEL.toml [--out DIR] [--units N] [--quiet]\n";
    return 2;
  }
  try {
    auto r = robomill::gen::generate_model(model, units, formulation, jacobians);
    const auto names = robomill::gen::source_file_names(r);
    for (size_t k = 0; k < names.size(); ++k)
      robomill::write_file_atomically(out + "/" + names[k], k == 0 ? r.code : r.parts[k - 1]);
    if (!quiet)
      std::printf("%s: %d degrees of freedom, %ld operations for M and f, %ld for the Jacobians, %.3f s\n",
                  r.name.c_str(), r.dof, r.stats.dynamics.total(), r.stats.jacobians.total(), r.seconds);
  } catch (const robomill::UserError& e) {
    std::cerr << e.what() << "\n";
    return e.exit_code;
  } catch (const std::exception& e) {
    std::cerr << model << ": generation failed: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
