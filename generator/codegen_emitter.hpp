#pragma once
// The code generator's emitter, internal to robomill-gen (not installed): expressions printed as
// C++ (Printer) and straight-line generated functions written from graph nodes, cut into parts when
// long (FunctionWriter); codegen.cpp assembles them into the generated translation units.
#include <cstddef>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "codegen.hpp"
#include "graph.hpp"

namespace robomill::gen::detail {
using GiNaC::ex;
using GiNaC::ex_to;
using GiNaC::is_a;

std::string string_literal_text(const std::string& text);  // inside a C++ string literal
std::string comment_text(const std::string& text);         // inside a // comment
const std::set<std::string>& reserved_names();             // names a generated temporary may not take
std::string number(const GiNaC::numeric& x);               // 17 significant digits
// The inline sin_of and cos_of that the generated code calls, in every translation unit.
extern const char* const trig_functions_text;

class Printer {
 public:
  Printer(const Graph& g, OperationCount& ops) : g_(g), ops_(ops) {}

  std::string name(const ex& s) const;
  std::string print(const ex& e, int context = 0);

 private:
  std::string print_mul(const ex& e, int context);
  std::string print_power(const ex& e, int context);
  std::string print_function(const ex& e);

  const Graph& g_;
  OperationCount& ops_;
};

struct Target {
  std::string array;  // where it goes, e.g. "M"
  int index;
  ex value;
};

// What one generated function becomes: the function itself and, when it is long, the parts it
// calls (each a function of its own, to be spread over translation units).
struct WrittenFunction {
  std::string text;                // the function (and nothing else)
  std::vector<std::string> parts;  // definitions of its parts, in call order
  std::vector<std::string> part_declarations;
  OperationCount primal_ops;    // split_primal: the operations of the parts a primal_ready call skips
  OperationCount optional_ops;  // the operations of the optional targets (see write)
};

// A long function is cut into parts of about this many temporaries: GCC's register
// allocator is superlinear in the length of straight-line code (3.5 min and 3 GB for 60,000
// temporaries in one function at -O2), while parts of this size compile at -O2 in well under a
// second each. Values crossing a part boundary go through a per-thread workspace.
constexpr size_t part_temporaries = 400;
// Up to this many temporaries a function is written whole: cutting it costs a workspace round trip
// for every value crossing a part (on the iiwa's M and f, about 800 temporaries, two parts), while
// GCC still compiles it at -O2 in about a second.
constexpr size_t whole_function_temporaries = 1200;
// Above this many stores (and workspace reads) the results are stored by functions of this size.
constexpr size_t store_chunk = 2000;

// One generated function: aliases for the variables and constants it reads, then the nodes it
// needs in graph order, then the assignments of its outputs.
class FunctionWriter {
 public:
  FunctionWriter(const Graph& g, const std::vector<int>& constant_slot) : g_(g), slot_(constant_slot) {}

  WrittenFunction write(const std::string& signature, const std::vector<Target>& targets,
                        const std::vector<std::pair<std::string, int>>& zero_fill, OperationCount& ops,
                        long& temporaries, bool split_primal = false, const std::vector<std::string>& optional = {});

 private:
  static std::string kind_array(VariableKind kind);
  bool write_variable_aliases(std::ostringstream& out, const Printer& printer, const std::set<int>& variables,
                              const std::string& prefix, const std::string& indent = "  ") const;
  void write_targets(std::ostringstream& out, Printer& printer, const std::vector<Target>& targets,
                     const std::vector<std::pair<std::string, int>>& zero_fill,
                     const std::string& indent = "  ") const;
  static bool is_optional(const std::string& array, const std::vector<std::string>& optional);
  using ZeroFill = std::vector<std::pair<std::string, int>>;
  static std::pair<ZeroFill, ZeroFill> split_fill(const ZeroFill& zero_fill, const std::vector<std::string>& optional);
  static std::string optional_guard(const std::vector<std::string>& optional, bool split_primal);
  void reads(const ex& e, std::set<int>& variables, std::set<int>& constants, std::set<int>& nodes) const;
  void write_reads(std::ostringstream& out, const Printer& printer, const std::set<int>& variables,
                   const std::set<int>& constants, const std::set<int>& nodes, const std::vector<int>& slot,
                   const std::string& constants_array, const std::string& indent = "  ") const;
  WrittenFunction write_in_parts(const std::string& signature, const std::vector<Target>& targets,
                                 const std::vector<std::pair<std::string, int>>& zero_fill, OperationCount& ops,
                                 long& temporaries, std::vector<int> order, const std::vector<int>& optional_order,
                                 bool split_primal, const std::vector<std::string>& optional);
  static std::string argument_or_null(const std::string& signature, const std::string& arg);

  const Graph& g_;
  const std::vector<int>& slot_;
};

}  // namespace robomill::gen::detail
