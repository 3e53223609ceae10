#pragma once
// The results file's layout, declared once and used by the writer and the reader (private to
// src/): the column table of trial.cpp as HDF5 datasets (types, chunking and filters, the
// `units`, `description`, `names` and `codes` attributes), the trajectory datasets, the format
// versions, and the validation every reader runs (results_validate.cpp).
#include <optional>
#include <string>
#include <vector>

#include "results/h5.hpp"
#include "vsrobust/results.hpp"

namespace vsrobust::schema {

constexpr const char* kTrials = "/trials";
constexpr const char* kTrajectories = "/trajectories";

/// A column table and the format version it describes: the build's is trial_columns() at
/// kResultsFormat.version; tests pass others (a column of a later version).
struct Schema {
  const std::vector<Column>* table;
  int version;
};
Schema build_schema();

/// The first format version whose text attributes are fixed-length strings only (h5::Strings).
constexpr int kFixedStringsSince = 6;
/// The string types a file of format `version` may hold.
inline h5::Strings strings_of(int version) {
  return version >= kFixedStringsSince ? h5::Strings::fixed : h5::Strings::fixed_or_variable;
}

/// The version of a `format` attribute ("vsrobust-trials/3" -> 3), 0 if it is not ours.
int parse_format(const std::string& format);

/// Whether a stored HDF5 type holds a column of type t (class, size and sign; either byte order).
bool type_matches(hid_t stored, ColumnType t);
/// "int64", "float64", ... of a stored type, for messages.
std::string type_description(hid_t stored);

/// "/trials/<column>".
std::string column_path(const Column& c);

/// The memory type of a column's values.
hid_t memory_type(ColumnType t);

/// The names of a code column's values, index = code (status, controller), from the enum
/// declarations (names.hpp); none for other columns.
std::optional<std::vector<std::string>> code_names(const Column& c);

/// Create /trials with one empty dataset per column of the build's version (1-D, unlimited,
/// chunks of `chunk` rows; shuffle, gzip, then Fletcher32 over the compressed chunk) and
/// /trajectories. WriteError on failure.
/// /trajectories is an old-style group: its local heap gets room for the names of every group
/// of the sweep (`trajectory_name_bytes` for `trajectory_groups` groups), so that it is never
/// moved to grow (a kill while it moved damaged the group: crash_test.sh).
void create_layout(hid_t file, hsize_t chunk, std::int64_t trajectory_groups = 0,
                   std::int64_t trajectory_name_bytes = 0);

/// File creation for writing a sweep of `chunks` chunks per column and `trajectory_groups`
/// trajectory groups: each column's chunk index, a v1 B-tree, gets a root node that holds every
/// chunk (H5Pset_istore_k), so that it never splits; the default (32: 64 entries) when that is
/// enough, so that small files are laid out as before (docs/results.md, "Crash consistency").
/// The symbol-table node of groups (H5Pset_sym_k) likewise holds every trajectory group, so
/// that /trajectories' one node never splits. The caller has checked chunks <=
/// kMaxBlocksPerColumn.
h5::Handle writer_creation(std::int64_t chunks, std::int64_t trajectory_groups = 0);

/// File access for writing (a small metadata cache, evict-on-close). A reader in the writer's
/// own process opens with it too: HDF5 shares the open file only between matching settings.
h5::Handle writer_access();

/// Open a column for one block's write or read: a chunk cache of two chunks (rows are read
/// and written in order; HDF5's default is 1 MiB per dataset). Invalid if it is missing.
h5::Handle open_column(hid_t file, const Column& c, hsize_t chunk);

/// Write /trajectories/<name>/<dataset> of the given dimensions: one chunk with a Fletcher32
/// checksum (the data are not compressed). WriteError on failure.
void write_trajectory_dataset(hid_t group, const char* name, const std::vector<double>& data,
                              const std::vector<hsize_t>& dims);

/// What validation learned of a file.
struct FileFacts {
  int version = 0;
  std::vector<bool> present;  // per column of the schema's table: the file's version has it
  std::int64_t rows_committed = 0, rows = 0;  // rows = the shortest column
  std::int64_t trials = 0, controllers = 1;
  std::int64_t last_trial = -1;  // the largest trial of the committed rows (-1: none)
  std::uint64_t seed = 0;
  bool complete = false;
  std::string config;
  std::optional<std::string> config_hash;
  std::string provenance;  // the root attribute `provenance` (empty: none)
};

/// Validate an open results file against a schema: every violation as a message naming the
/// file, the attribute or dataset and the row where it applies (empty: the file is sound).
/// Reads the committed rows of the code, flag and trial columns. A file that is not ours at
/// all, or of a later version, is one violation and nothing else is checked.
std::vector<std::string> validate(hid_t file, const std::string& path, const Schema& schema,
                                  FileFacts& facts);

/// Read rows [first, first + count) of a 1-D column as doubles, after checking that every chunk
/// they lie in was written: FileError "<path>: <dataset> rows a..b: ..." otherwise.
void read_column(hid_t dataset, const std::string& path, const std::string& name,
                 std::int64_t first, std::int64_t count, double* out);

}  // namespace vsrobust::schema
