#pragma once
// The results file (HDF5; docs/results.md): root attributes, /trials/<column> (1-D, chunked,
// compressed, units as attributes) and /trajectories/<trial>/. HDF5 stays behind this header
// (src/results/h5.hpp, src/results/results_*.cpp): its users need no HDF5 headers.
//
// Crash safety: rows are appended in blocks of exactly one chunk (chunk size = block size,
// blocks aligned to chunk boundaries), so a committed chunk is written once and never
// rewritten: a compressed chunk that is rewritten moves on disk, and a writer killed while
// moving it would take committed rows with it. After each block the file is flushed, then the
// root attribute rows_committed is written and flushed, so a reader (or --resume) trusts
// exactly the rows below rows_committed. --resume never writes into a killed file: it copies
// the committed rows into a fresh file that atomically replaces it.
// The index structures that committed rows depend on never restructure after the first commit:
// each column's chunk index (a v1 B-tree) is created with a root node large enough for every
// chunk of the sweep (ResultsExtent), so adding a chunk rewrites that node in place with the
// committed entries unchanged instead of splitting it; the /trajectories group is sized the
// same way for its trajectory groups. docs/results.md ("Crash consistency") has the argument and
// tests/crash_test.sh the proof (a writer killed at every phase of its I/O across the window
// where the old layout split its index).
//
// One writer per path: a writer holds a lock on the path (OUT.h5.lock beside it) from before
// it touches anything until it is gone; a second writer is refused ("OUT.h5 is being written
// by another process (pid N)") and changes nothing. A new file is written under a temporary
// name in the same directory (OUT.h5.tmp) and renamed into place once its first block is
// committed, so a file it replaces survives until the replacement holds rows.
//
// Reading: every reader validates the file when it opens it (ResultsReader), refusing a
// damaged, foreign or tampered file with a FileError naming the file, the dataset and the row
// of each violation. A file that a live writer is still writing can be read: readers do not
// take HDF5's file lock, trust rows_committed, and say in_progress(). docs/results.md is the
// user's description.
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vsrobust/error.hpp"
#include "vsrobust/trial.hpp"

namespace vsrobust {

namespace detail {
struct WriterState;  // src/results/results_writer.cpp
struct ReaderState;  // src/results/results_impl.hpp
}  // namespace detail

/// The results format: the root attribute `format` is "<name>/<version>". A file of version v
/// has the columns with since <= v (trial.cpp); files of older versions stay readable (the
/// columns they predate are absent). Adding a column: bump the version here and give the
/// column since = the new version in src/experiment/trial.cpp (and a line in CHANGELOG.md).
struct ResultsFormat {
  const char* name;
  int version;
};
constexpr ResultsFormat kResultsFormat{"vsrobust-trials", 8};

/// "vsrobust-trials/<version>".
std::string format_string(int version = kResultsFormat.version);

/// What a sweep will write, known when its file is created: the file's index structures are
/// sized once for all of it (docs/results.md, "Crash consistency"). A writer that is given less
/// still writes everything, without that guarantee for what lies beyond.
struct ResultsExtent {
  std::int64_t rows = 0;                   // trials x controllers (0: the trials given to create)
  std::int64_t trajectory_groups = 0;      // /trajectories/<k>[_<controller>] groups
  std::int64_t trajectory_name_bytes = 0;  // the lengths of their names, summed
};

/// The most chunks (committed blocks) of one column that a results file indexes without ever
/// restructuring its index: HDF5's v1 B-tree node holds at most 2 x 32 767 entries.
constexpr std::int64_t kMaxBlocksPerColumn = 65534;

/// Writes a results file.
class ResultsWriter {
 public:
  /// Create `path` (FileExistsError if it exists and !force; FileError if another process is
  /// writing it or it cannot be created, or if `extent` needs more than kMaxBlocksPerColumn
  /// blocks of `block_rows`).
  /// `provenance` (written as the root attribute of that name when not empty) enters
  /// config_hash beside the config.
  static ResultsWriter create(const std::string& path, const std::string& config_json,
                              std::uint64_t seed, std::int64_t trials, bool force,
                              std::int64_t block_rows = 1024, const std::string& provenance = {},
                              const ResultsExtent& extent = {});
  /// Continue a file (validated as every reader does, of this build's format version, made
  /// from the same config): its committed rows and trajectories are copied into a fresh file
  /// that atomically replaces it; rows beyond rows_committed are dropped.
  static ResultsWriter resume(const std::string& path, const std::string& config_json,
                              std::int64_t block_rows = 1024, const std::string& provenance = {},
                              const ResultsExtent& extent = {});
  ResultsWriter(ResultsWriter&&) noexcept;
  ResultsWriter& operator=(ResultsWriter&&) = delete;
  ResultsWriter(const ResultsWriter&) = delete;
  ~ResultsWriter();

  std::int64_t rows_committed() const;
  /// Append rows (trial order) and commit them: flush, then rows_committed, flush (the first
  /// time, then the rename into place). For crash
  /// safety each call should end on a chunk boundary (a multiple of block_rows) or the end.
  /// WriteError on failure.
  void append(const std::vector<TrialRow>& rows);
  void write_trajectory(const std::string& name, const Trajectory& tr, const PixelSet& p_star);
  void set_complete();
  /// A root attribute holding text (e.g. sampled_parameters, a JSON list).
  void set_text_attribute(const std::string& name, const std::string& value);

 private:
  explicit ResultsWriter(std::unique_ptr<detail::WriterState> state);
  std::unique_ptr<detail::WriterState> impl_;
};

/// What reading every chunk of a file found (ResultsReader::verify).
struct VerifyReport {
  std::int64_t columns = 0, chunks = 0;  // /trials: columns and chunks of the committed rows read
  std::int64_t trajectories = 0, trajectory_datasets = 0;
  std::int64_t uncommitted_rows = 0;  // in the longest column beyond rows_committed (not read)
};

/// One dataset of a recorded trajectory (/trajectories/<name>/<dataset>): its values in row-major
/// order and its shape (t: n; q: n x 4; pixels: n x N x 2; p_star: N x 2; ...).
struct TrajectoryDataset {
  std::string name;
  std::vector<std::int64_t> shape;
  std::vector<double> values;
};

/// Read access to a results file, validated when opened.
class ResultsReader {
 public:
  /// Opens and validates `path`: the format (this build reads versions 1 to its own), every
  /// column of the file's version with its type and at least rows_committed rows,
  /// 0 <= rows_committed <= rows, the code columns within their `names`, the flags 0 or 1,
  /// `config` a loadable experiment consistent with `seed`, `trials` and `config_hash`.
  /// FileError listing each violation (file, dataset, row) if any fails.
  explicit ResultsReader(const std::string& path);
  ~ResultsReader();
  ResultsReader(const ResultsReader&) = delete;
  ResultsReader& operator=(const ResultsReader&) = delete;

  const std::string& path() const;
  int format_version() const;
  std::int64_t rows() const;  // committed rows
  std::int64_t trials() const;
  std::int64_t controllers() const;  // of the experiment: rows = trials x controllers
  bool complete() const;
  const std::string& config() const;
  std::uint64_t seed() const;
  std::optional<std::string> config_hash() const;
  /// The root attribute `provenance` (empty when the file has none).
  const std::string& provenance() const;
  /// The pid of a live writer of this file (a sweep still running), if any.
  std::optional<long> writer_pid() const;
  /// The pid of a live writer of this path that is writing a replacement (not yet renamed
  /// into place) of this file, if any.
  std::optional<long> replacement_pid() const;
  /// A live writer is still adding rows to this file.
  bool in_progress() const;
  /// Whether the file has the column: one of this build's that the file's version has.
  bool has_column(const std::string& name) const;
  std::vector<double> column(const std::string& name) const;  // first rows() values
  std::vector<double> column(const std::string& name, std::int64_t first, std::int64_t count) const;
  /// Rows [first, first + count) of the committed rows; columns the file lacks keep TrialRow's
  /// defaults.
  std::vector<TrialRow> read_rows(std::int64_t first, std::int64_t count) const;
  /// Read every chunk of the committed rows of every column and every trajectory dataset
  /// (each read checks the Fletcher32 and gzip checksums): FileError naming the first that fails.
  VerifyReport verify() const;
  /// A text root attribute (e.g. sampled_parameters), if the file has it.
  std::optional<std::string> text_attribute(const std::string& name) const;
  /// The recorded trajectories' group names ("<trial>" for the first controller,
  /// "<trial>_<controller>" for the others), in the file's order; empty when none is recorded.
  std::vector<std::string> trajectory_names() const;
  /// Every dataset of /trajectories/<name>, each read with its checksum checked (FileError
  /// naming the file and the dataset if it fails, or if there is no such trajectory).
  std::vector<TrajectoryDataset> trajectory(const std::string& name) const;

 private:
  friend class ResultsWriter;  // its resume copies trajectories from the open file
  std::unique_ptr<detail::ReaderState> impl_;
};

/// Whether `path` begins with the HDF5 signature (a results file, not an experiment's JSON);
/// false when it cannot be read.
bool is_results_file(const std::string& path);

/// The experiment JSON of a file: an experiment file as read_json_file reads it, or the
/// experiment a results file stores (its config).
nlohmann::json experiment_file_json(const std::string& path);

/// Why this build cannot resume the file (besides a different experiment, which resume checks
/// against the config it is given, and a live writer, which the lock refuses), or nothing.
std::optional<std::string> resume_refusal(const ResultsReader& r);

/// The config hash of --resume: FNV-1a 64, as 16 hex digits, of the config, followed (when
/// not empty) by a newline and the provenance (sweep_provenance(): the sampling scheme and
/// the control laws' versions), so that --resume never mixes rows of two sampling schemes or
/// two versions of a law under one unchanged experiment file.
std::string config_hash(const std::string& config_json, const std::string& provenance = {});

}  // namespace vsrobust
