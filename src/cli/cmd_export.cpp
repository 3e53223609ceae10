// vsrobust export: a results file's per-trial table as CSV.
#include <fstream>
#include <iostream>
#include <memory>

#include "cli.hpp"
#include "vsrobust/export.hpp"

namespace vsrobust::cli {

namespace {
struct ExportArgs {
  std::string file, output, format = "csv";
};

int export_cmd(const ExportArgs& a) {
  check_format(a.format, {"csv"});
  check_output("-o", a.output, {{"the results file", a.file}});
  const ResultsReader r(a.file);
  if (a.output.empty() || a.output == "-") {
    write_trials_csv(r, std::cout);
    std::cout.flush();
    if (!std::cout) throw WriteError("writing the CSV to standard output failed");
    return kExitOk;
  }
  std::ofstream f(a.output);
  if (!f) throw ConfigError("-o " + a.output + ": cannot create the file");
  write_trials_csv(r, f);
  f.close();
  if (!f) throw WriteError(a.output + ": writing the CSV failed");
  return kExitOk;
}
}  // namespace

Subcommand add_export(CLI::App& app) {
  auto a = std::make_shared<ExportArgs>();
  CLI::App* c = app.add_subcommand("export", "the per-trial table of a results file as CSV");
  c->add_option("results", a->file, "results file (HDF5)")->required();
  c->add_option("--format", a->format,
                "csv (one line per trial and controller; statuses and controllers by name)");
  c->add_option("-o,--output", a->output, "write to this file (default: standard output)");
  return {c, [a] { return export_cmd(*a); }};
}

}  // namespace vsrobust::cli
