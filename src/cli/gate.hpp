#pragma once
// The CI gate on the command line (`run` and `summarize`): --expect and the experiment's
// "expect" list, the verdict table, --junit, exit status 3 when an expectation is unmet.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vsrobust/expect.hpp"
#include "vsrobust/results.hpp"

namespace vsrobust::cli {

struct GateArgs {
  std::vector<std::string> expect;  // --expect 'EXPR' (repeatable)
  std::string junit;                // --junit FILE
};
void add_gate_options(CLI::App* c, GateArgs& a);

/// The experiment JSON as experiment_json() builds it, with its "expect" list taken out and
/// parsed (the loader never sees it, so it is not in the config nor its hash).
struct ExperimentInput {
  nlohmann::json experiment;
  std::vector<Expectation> expect;
};
ExperimentInput experiment_input(const std::string& file, const std::string& preset,
                                 const std::vector<std::string>& sets);

/// The gate's expectations: `from_file` then the parsed --expect ones. Checks --junit's
/// directory, and that it is a regular file or absent and none of `files` (the command's
/// inputs and outputs, check_output). Throws ConfigError (exit 2) before any work.
std::vector<Expectation> gate_expectations(
    const GateArgs& a, std::vector<Expectation> from_file,
    const std::vector<std::pair<std::string, std::string>>& files = {});

/// Whether a gate was asked for (an expectation or --junit).
inline bool gate_active(const GateArgs& a, const std::vector<Expectation>& e) {
  return !e.empty() || !a.junit.empty();
}

/// Write the verdict as JUnit XML to --junit, if asked.
void write_junit(const GateArgs& a, const GateResult& g, const std::string& suite);

}  // namespace vsrobust::cli
