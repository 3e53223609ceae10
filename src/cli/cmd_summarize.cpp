// vsrobust summarize: the summary tables of a results file.
#include <iostream>
#include <memory>

#include "cli.hpp"
#include "gate.hpp"
#include "vsrobust/summary.hpp"

namespace vsrobust::cli {

namespace {
struct SummarizeArgs {
  std::string file, format = "md", table;
  SummaryOptions options;
  bool bins_given = false;  // --bins on the command line
  GateArgs gate;
};

std::string suite_name(const ResultsReader& r, const std::string& file) {
  try {
    const nlohmann::json config = nlohmann::json::parse(r.config());
    if (config.contains("name") && config["name"].is_string())
      return config["name"].get<std::string>();
  } catch (const nlohmann::json::exception&) {
  }
  return file;
}

int run(const SummarizeArgs& a) {
  check_format(a.format, {"md", "csv", "csv-wide", "latex", "json"});
  if (a.options.by.empty() && (a.bins_given || a.options.equal_width))
    throw ConfigError(
        std::string(a.bins_given ? "--bins " + std::to_string(a.options.bins) : "--equal-width") +
        ": bins are of the --by column's rates; give --by COLUMN with it");
  const ResultsReader r(a.file);
  if (!a.options.by.empty() && !r.has_column(a.options.by) && column_index(a.options.by) >= 0)
    throw ConfigError(
        "--by " + a.options.by + ": " + a.file + " is " + format_string(r.format_version()) +
        ", older than the column (format version " +
        std::to_string(
            trial_columns()[static_cast<std::size_t>(column_index(a.options.by))].since) +
        ")");
  if (!a.options.by.empty() && !r.has_column(a.options.by)) {
    std::string list;
    for (const Column& c : trial_columns())
      if (r.has_column(c.name)) list += std::string(list.empty() ? "" : ", ") + c.name;
    throw ConfigError("--by " + a.options.by + ": no such column in " + a.file + "; columns are " +
                      list);
  }
  const std::vector<Expectation> expect =
      gate_expectations(a.gate, {}, {{"the results file", a.file}});
  SummaryVerdict v = summarize_and_gate(r, a.options, expect, gate_active(a.gate, expect));
  if (v.gate) write_junit(a.gate, *v.gate, suite_name(r, a.file));
  TableDocument doc = std::move(v.doc);
  // --table: that table alone and the gate's verdict (csv-wide prints one table in any case: below)
  if (!a.table.empty() && a.format != "csv-wide") {
    std::vector<Table> verdict;
    if (v.gate) verdict.push_back(doc.tables.back()), doc.tables.pop_back();
    doc = only_table(doc, a.table);
    for (Table& t : verdict) doc.tables.push_back(std::move(t));
  }
  if (a.format == "json")
    std::cout << to_json(doc).dump(2) << "\n";
  else if (a.format == "csv")
    std::cout << to_csv_long(doc);
  else if (a.format == "csv-wide")
    std::cout << to_csv_wide(
        doc, !a.table.empty() ? a.table : (a.options.by.empty() ? "overall" : "by"));
  else if (a.format == "latex")
    std::cout << to_latex(doc);
  else
    std::cout << to_markdown(doc);
  return v.passed() ? kExitOk : kExitUnmet;
}
}  // namespace

Subcommand add_summarize(CLI::App& app) {
  auto a = std::make_shared<SummarizeArgs>();
  CLI::App* c = app.add_subcommand("summarize", "summary tables of a results file");
  c->add_option("results", a->file, "results file (HDF5)")->required();
  c->add_option("--by", a->options.by, "bin the rates by this column");
  CLI::Option* bins = c->add_option("--bins", a->options.bins, "number of bins of --by")
                          ->check(CLI::Range(1, 10000));
  c->add_flag("--equal-width", a->options.equal_width,
              "equal-width bins of --by (default: quantile bins)");
  c->add_option("--format", a->format,
                "md, csv (long: one line per cell), csv-wide (one line per row of one table), "
                "latex (booktabs) or json");
  c->add_option("--table", a->table,
                "print this table alone, in every format (csv-wide's default: by with --by, "
                "else overall)");
  add_gate_options(c, a->gate);
  return {c, [a, bins] {
            a->bins_given = bins->count() > 0;
            return run(*a);
          }};
}

}  // namespace vsrobust::cli
