#pragma once
// Tables as data. A summary (or a comparison) is a list of Tables; each output format —
// Markdown, long CSV, wide CSV, LaTeX (booktabs) and JSON — is one printer of that list, so
// the formats print the same numbers and cannot drift apart. A function that computes a
// table fills its cells with typed values (a count, a rate, an interval, ...); how each kind
// is written is decided here, once per format.
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "vsrobust/stats.hpp"

namespace vsrobust {

enum class CellKind {
  none,      // no value: "-" in Markdown and LaTeX, empty in CSV, null in JSON
  count,     // an integer count
  rate,      // a fraction in [0, 1]: a percentage in Markdown and LaTeX, the fraction elsewhere
  interval,  // a pair of fractions [lo, hi] (a confidence interval of a rate)
  number,    // a real number (NaN and infinities allowed)
  range,     // a pair of numbers [lo, hi) (a bin); lo == hi is a single value
  text,      // a string (a name, a label)
  trials,    // a list of trial indices (Markdown shows the first kListedTrials)
};

/// One cell: `kind` says which of the fields holds the value.
struct Cell {
  CellKind kind = CellKind::none;
  double x = std::numeric_limits<double>::quiet_NaN();  // rate, number, lo of interval / range
  double y = std::numeric_limits<double>::quiet_NaN();  // hi of interval / range
  std::int64_t n = 0;                                   // count
  std::string s;                                        // text
  std::vector<std::int64_t> list;                       // trials

  static Cell none() { return {}; }
  static Cell count(std::int64_t n);
  static Cell rate(double fraction);
  /// k / n as a rate, none when n = 0.
  static Cell rate(std::int64_t k, std::int64_t n);
  static Cell interval(const Interval& i);
  static Cell number(double x);
  static Cell range(double lo, double hi);
  static Cell text(std::string s);
  static Cell trials(std::vector<std::int64_t> list);
};

/// A column: `name` is the key of CSV and JSON (snake_case, stable: scripts rely on it);
/// `header` is what Markdown and LaTeX print above it; `unit` as in the results file.
struct TableColumn {
  std::string name, header, unit;
};

/// A paragraph printed after the table (or before it, `before`); `loud` ones are the
/// warnings a reader must not miss (bold, framed by "!!!" in Markdown).
struct Note {
  std::string text;
  bool loud = false;
  bool before = false;
};

struct Table {
  std::string id;     // machine name: the JSON key and the CSV `table` field
  std::string title;  // heading in Markdown, caption in LaTeX
  int level = 3;      // Markdown heading level; 0: no heading (the table follows the previous one)
  int key_columns = 0;  // the first key_columns cells name the row (the CSV `row` field)
  std::vector<TableColumn> columns;
  std::vector<std::vector<Cell>> rows;
  std::vector<Note> notes;
  // A table whose Markdown form is its notes only (they state its few numbers in words:
  // the timeouts still decaying, the Theorem 1 flags); the other formats print its rows.
  bool markdown_notes_only = false;
  // A table of data (a curve, one row per step): CSV and JSON print its rows; Markdown and
  // LaTeX print its notes only, which say where the rows are.
  bool data_only = false;

  /// Append a row (must have one cell per column).
  void add_row(std::vector<Cell> cells);
  /// The cell of a row by column name (throws std::out_of_range if there is none).
  const Cell& at(std::size_t row, const std::string& column) const;
  bool empty() const { return rows.empty() && notes.empty(); }
};

/// Tables under one heading: a controller's summary, or the tables of a whole file.
struct TableSection {
  std::string name;     // "" for a single-controller file; the controller's name otherwise
  std::string heading;  // Markdown level-1 heading ("" for none)
  std::vector<Table> tables;
};

/// A whole report (a summary or a comparison), as every format prints it.
struct TableDocument {
  std::string format;                              // JSON "format", e.g. "vsrobust-summary/2"
  std::string sections_key = "sections";           // JSON key of the sections ("controllers")
  std::string section_column = "section";          // CSV column naming the section ("controller")
  nlohmann::json meta = nlohmann::json::object();  // JSON keys at the top level (trials, ...)
  std::vector<TableSection> sections;              // e.g. one per controller
  std::vector<Table> tables;                       // about the whole file (after the sections)
};

/// Trials listed by number in Markdown before "...".
constexpr std::size_t kListedTrials = 20;

/// The Markdown of a table / a document.
std::string to_markdown(const Table& t);
std::string to_markdown(const TableDocument& d);
/// Long CSV: one line per cell, `SECTION,table,row,column,value` (SECTION: the document's
/// section_column; empty for the whole-file tables; intervals and ranges as two columns
/// NAME_lo, NAME_hi; trials as a space-separated list; the row is its key cells joined by
/// ":", or "all").
std::string to_csv_long(const TableDocument& d);
/// The document with one table (by id) in each section that has it with rows, and the
/// whole-file table of that id. Throws InputError naming the ids present if there is none.
TableDocument only_table(const TableDocument& d, const std::string& table_id);
/// Wide CSV of one table (by id): SECTION, then the table's columns, one line per row of
/// every section that has it (and of the whole-file table of that id). Throws InputError
/// naming the ids present if there is none.
std::string to_csv_wide(const TableDocument& d, const std::string& table_id);
/// LaTeX: every table as a booktabs tabular in a table float (needs \usepackage{booktabs}).
std::string to_latex(const TableDocument& d);
/// JSON: {"format", meta..., SECTIONS: {name: {id: table}}, "tables": {id: table}}, a
/// table as {"title", "columns": [{"name", "header", "unit"}], "rows": [{name: value}], "notes"}.
nlohmann::json to_json(const Table& t);
nlohmann::json to_json(const TableDocument& d);

/// A number as Markdown prints it (%.4g, "nan", "inf").
std::string format_number(double x, int precision = 4);
/// Two numbers with as many significant digits as it takes to show that they differ (at least
/// `precision`, at most 17: enough for any two doubles); equal ones with `precision`.
/// -0.028095 and -0.028095 + 1e-17 are "-0.028095" and "-0.02809500000000001".
std::pair<std::string, std::string> format_apart(double a, double b, int precision = 6);
/// A fraction as a percentage with two decimals ("60.00%").
std::string format_percent(double fraction);

}  // namespace vsrobust
