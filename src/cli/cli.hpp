#pragma once
// The command line (CLI11): one function per subcommand registers its options and returns
// what to run once the command line is parsed. Exit codes: 0 ok, 1 internal or write error,
// 2 bad input, 3 unmet expectation (the CI gate, or compare --fail-on-regression), 130 interrupted.
#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vsrobust/mpi_sweep.hpp"

namespace vsrobust::cli {

constexpr int kExitOk = 0;
constexpr int kExitWriteError = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitUnmet =
    3;  // an expectation of the CI gate not met (130, 2 and 1 take precedence)
constexpr int kExitInterrupted = 130;

/// A registered subcommand: its CLI11 app and what it runs (returns the exit code).
struct Subcommand {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Subcommand add_run(CLI::App& app, const MpiSession& mpi);
Subcommand add_summarize(CLI::App& app);
Subcommand add_simulate(CLI::App& app);
Subcommand add_conditions(CLI::App& app);
Subcommand add_sensitivity(CLI::App& app);
Subcommand add_paper(CLI::App& app);
Subcommand add_validate(CLI::App& app);
Subcommand add_compare(CLI::App& app);
Subcommand add_export(CLI::App& app);
Subcommand add_schema(CLI::App& app);
Subcommand add_columns(CLI::App& app);
Subcommand add_check(CLI::App& app);
Subcommand add_worst(CLI::App& app);

// Shared by the subcommands.

/// --format must be one of `allowed`.
void check_format(const std::string& format, const std::vector<std::string>& allowed);
/// An output file of a command (`label` e.g. "-o", "--junit"): absent or a regular file, and
/// none of `inputs` (label and path; the command's inputs and its other outputs), compared as
/// files (docs/cli.md, "Paths"). ConfigError / FileError (exit 2) before any work.
void check_output(const std::string& label, const std::string& path,
                  const std::vector<std::pair<std::string, std::string>>& inputs = {});
/// The experiment JSON from a file, a preset or the built-in default sweep, with --set
/// applied (a preset with a file: the file's keys merged over the preset's, RFC 7386).
nlohmann::json experiment_json(const std::string& file, const std::string& preset,
                               const std::vector<std::string>& sets);

}  // namespace vsrobust::cli
