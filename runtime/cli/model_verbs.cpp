// Verbs about models: generate, compile, models, inspect.
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "cli/options.hpp"
#include "cli/verbs.hpp"
#include "core/error.hpp"
#include "core/parameter_checks.hpp"
#include "core/registry.hpp"
#include "core/files.hpp"
#include "generate.hpp"
#include "loader.hpp"
#include "urdf_import.hpp"

namespace robomill::cli {

namespace {
nlohmann::json matrix_json(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (int j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}
nlohmann::json vector_json(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}
}  // namespace

void add_model_verbs(CLI::App& app) {
  {
    auto* cmd = app.add_subcommand("generate", "Generate the C++ equations of motion of a model file");
    auto file = std::make_shared<std::string>();
    auto out = std::make_shared<std::string>(".");
    cmd->add_option("model", *file, "model file (TOML)")->required();
    cmd->add_option("--out", *out, "directory for NAME.cpp (default: current directory)");
    cmd->callback([file, out] {
      if (out->empty()) throw UserError("--out: the output directory's name is empty");
      auto r = gen::generate_model(*file);
      write_file_atomically(*out + "/" + r.name + ".cpp", r.code);
      std::printf("model %s: %d degrees of freedom\n", r.name.c_str(), r.dof);
      std::printf("operations: M and f %ld, Jacobians %ld, energy %ld, outputs %ld\n", r.stats.dynamics.total(),
                  r.stats.jacobians.total(), r.stats.energy.total(), r.stats.outputs.total());
      if (r.stats.residual.total() > 0)
        std::printf("operations: M qdd and f without M (a kept Newton matrix's residual) %ld\n", r.stats.residual.total());
      std::printf("generated %s/%s.cpp in %.3f s\n", out->c_str(), r.name.c_str(), r.seconds);
    });
  }
  {
    auto* cmd = app.add_subcommand("compile", "Generate and compile a model file into a loadable library (cached by hash)");
    auto file = std::make_shared<std::string>();
    cmd->add_option("model", *file, "model file (TOML)")->required();
    cmd->callback([file] {
      auto r = compile_model_file(*file, false);
      if (r.cached)
        std::printf("%s (already compiled, cached)\n", r.library.c_str());
      else
        std::printf("%s (generated in %.3f s, compiled in %.2f s)\n", r.library.c_str(), r.generate_seconds,
                    r.compile_seconds);
    });
  }
  {
    auto* cmd = app.add_subcommand("models", "List the models compiled into robomill");
    cmd->callback([] {
      for (const auto& name : shipped_model_names()) {
        Model m = load_model(name);
        std::printf("%-20s %3d coordinates, %d inputs, %d outputs\n", name.c_str(), m.nq, m.nu, m.nout);
      }
    });
  }
  {
    auto* cmd = app.add_subcommand("inspect", "Evaluate a model at a state and print JSON (M, f, energies, outputs)");
    auto opt = std::make_shared<StateOptions>();
    cmd->add_option("model", opt->model, "shipped model name or model file")->required();
    add_state_options(cmd, *opt);
    cmd->callback([opt] {
      Model model = load_model(opt->model);
      State s = resolve_state(model, *opt);
      Data data(model);
      compute_dynamics(model, data, s.t, s.q, s.qd, s.u);
      compute_energy(model, data, s.t, s.q, s.qd);
      compute_outputs(model, data, s.t, s.q, s.qd);
      nlohmann::json j;
      j["model"] = model.name;
      j["time"] = s.t;
      nlohmann::json coords = nlohmann::json::object();
      for (int i = 0; i < model.nq; ++i) coords[model.coordinate_names[i]] = {{"q", s.q[i]}, {"qd", s.qd[i]}};
      j["coordinates"] = coords;
      j["coordinate_order"] = model.coordinate_names;
      j["mass_matrix"] = matrix_json(data.mass_matrix);
      j["forces"] = vector_json(data.forces);
      j["kinetic_energy"] = data.kinetic_energy;
      j["potential_energy"] = data.potential_energy;
      nlohmann::json outs = nlohmann::json::object();
      for (int k = 0; k < model.nout; ++k) {
        outs[model.output_names[k]] = {
            {"position", vector_json(data.output_position.col(k))},
            {"rotation", matrix_json(data.output_rotation.block(0, 3 * k, 3, 3))},
            {"velocity", vector_json(data.output_velocity.col(k))},
            {"angular_velocity", vector_json(data.output_angular_velocity.col(k))},
            {"jacobian", matrix_json(data.output_jacobian.block(0, model.nq * k, 6, model.nq))}};
      }
      j["outputs"] = outs;
      std::cout << j.dump(2) << "\n";
    });
  }
  {
    auto* cmd = app.add_subcommand("import-urdf", "Write a model file (Eq.-6 transform chains) from a URDF robot");
    auto file = std::make_shared<std::string>();
    auto opt = std::make_shared<gen::UrdfImportOptions>();
    auto out = std::make_shared<std::string>();
    cmd->add_option("urdf", *file, "URDF file")->required();
    cmd->add_option("--tool", opt->tool_link, "the link that carries the tool point (frame 'tcp')")->required();
    cmd->add_option("--name", opt->name, "the model's name (default: the URDF robot's name)");
    cmd->add_option("--out", *out, "model file to write (default: standard output)");
    auto armature = std::make_shared<std::vector<std::string>>();
    cmd->add_option("--armature", *armature,
                    "JOINT=VALUE: rotor inertia reflected to a joint (kg m^2; kg for a prismatic joint), added to M's "
                    "diagonal entry of its coordinate; repeatable (default: none, URDF has no armature)");
    cmd->callback([cmd, file, opt, out, armature] {
      // given but empty: a slip (the defaults are "not given")
      if (cmd->count("--out") && out->empty()) throw UserError("--out: the model file's name is empty");
      if (cmd->count("--name") && opt->name.empty()) throw UserError("--name: the model's name is empty");
      for (const std::string& a : *armature) {
        const size_t eq = a.find('=');
        if (eq == std::string::npos || eq == 0)
          throw UserError("--armature " + a + ": give JOINT=VALUE (kg m^2, kg for a prismatic joint)");
        const std::string joint = a.substr(0, eq), text = a.substr(eq + 1);
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !std::isfinite(v) || v < 0 || v > max_parameter_magnitude)
          throw UserError("--armature " + a + ": the value must be a finite number >= 0 (kg m^2, kg for a prismatic joint)");
        if (!opt->armature.emplace(joint, v).second) throw UserError("--armature " + a + ": joint '" + joint + "' is given twice");
      }
      const gen::UrdfImport r = gen::import_urdf_checked(*file, *opt);
      for (const auto& w : r.warnings) std::fprintf(stderr, "%s: warning: %s\n", file->c_str(), w.c_str());
      if (out->empty()) {
        std::cout << r.toml;
      } else {
        write_file_atomically(*out, r.toml);
        std::printf("model %s: %d coordinates, %d bodies, written to %s\n", r.name.c_str(), r.coordinates, r.bodies,
                    out->c_str());
      }
    });
  }
}

}  // namespace robomill::cli
