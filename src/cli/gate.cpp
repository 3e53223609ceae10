#include "gate.hpp"

#include <filesystem>
#include <fstream>

#include "cli.hpp"
#include "vsrobust/error.hpp"

namespace vsrobust::cli {

void add_gate_options(CLI::App* c, GateArgs& a) {
  c->add_option("--expect", a.expect,
                "expectation METRIC OP NUMBER, e.g. 'rate >= 0.9' (repeatable; with the "
                "experiment's \"expect\" "
                "list); unmet: exit 3");
  c->add_option("--junit", a.junit, "write the expectations as JUnit XML to this file");
}

std::vector<Expectation> gate_expectations(
    const GateArgs& a, std::vector<Expectation> from_file,
    const std::vector<std::pair<std::string, std::string>>& files) {
  for (const std::string& x : a.expect) from_file.push_back(parse_expectation(x, "--expect"));
  if (!a.junit.empty()) {
    check_output("--junit", a.junit, files);
    const std::filesystem::path dir = std::filesystem::absolute(a.junit).parent_path();
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec))
      throw ConfigError("--junit " + a.junit + ": the directory " + dir.string() +
                        " does not exist");
  }
  return from_file;
}

void write_junit(const GateArgs& a, const GateResult& g, const std::string& suite) {
  if (a.junit.empty()) return;
  std::ofstream f(a.junit);
  f << junit_xml(g, suite);
  f.close();
  if (!f) throw WriteError(a.junit + ": cannot write the JUnit file");
}

}  // namespace vsrobust::cli
