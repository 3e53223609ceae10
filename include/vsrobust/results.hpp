#pragma once
// The results file of SPEC §5 (HDF5): root attributes, /trials/<column> (1-D, chunked,
// compressed, units as attributes) and /trajectories/<trial>/.
//
// Crash safety: rows are appended in blocks of exactly one chunk (chunk size = block size,
// blocks aligned to chunk boundaries), so a committed chunk is written once and never
// rewritten: a compressed chunk that is rewritten moves on disk, and a writer killed while
// moving it would take committed rows with it. After each block the file is flushed, then the
// root attribute rows_committed is written and flushed, so a reader (or --resume) trusts
// exactly the rows below rows_committed. --resume never writes into a killed file: it copies
// the committed rows into a fresh file that replaces it.
#include <hdf5.h>

#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "vsrobust/simulator.hpp"

namespace vsrobust {

constexpr const char* kResultsFormat = "vsrobust-trials/1";

/// Writing the results file failed (a full disk, an I/O error): the rows committed before are
/// intact. main reports it with exit code 1.
class ResultsWriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One row of /trials.
struct TrialRow {
  std::int64_t trial = 0;
  int controller = 0;  // ControllerKind
  int status = 0;
  bool converged = false;
  double t_conv = 0, final_qv_norm = 0, final_e_norm = 0, max_qv_after_conv = 0;
  int sign_flips = 0;
  double max_V_increase = 0, decay_rate = 0, max_pixel_error = 0, t_end = 0;
  double k_omega = 0, k_v1 = 0, k_v2 = 0;
  double at11 = 0, at12 = 0, at13 = 0, at22 = 0, at23 = 0;
  double alpha_scale = 0, beta_scale = 0, phi_offset_deg = 0, u0_offset_px = 0, v0_offset_px = 0;
  double lambda0 = 0, lambda1 = 0, eig_min_AtA = 0, eig_max_AtA = 0;
  double kv1_bound = 0, kv2_bound = 0, kv1_bound_true = 0, kv2_bound_true = 0;
  bool cond_47 = false, cond_49 = false, cond_49_true = false, bounds_hold = false;
  double init_angle_deg = 0, init_translation_m = 0;
  int init_redraws = 0;
  double z1_star = 0, m1_star_norm = 0;
  // Theorem 1 is for continuous time; under a zero-order hold the translation loop's step
  // factor is dt (K_v1 + K_v2) sigma_max(A~) / z1*, and the sampled loop is unstable well
  // before that reaches 2 whatever (47)-(49) say.
  double dt_gain = 0;
  // Boundary search (NaN / 0 otherwise): the largest calibration error s at which the loop
  // converged, and at which (47)-(49) held with the bounds and with the true values.
  double edge_empirical = std::numeric_limits<double>::quiet_NaN();
  double edge_guaranteed = std::numeric_limits<double>::quiet_NaN();
  double edge_guaranteed_true = std::numeric_limits<double>::quiet_NaN();
  bool edge_censored = false;  // converged up to max_error: the edge lies beyond it
  int edge_runs = 0;           // closed loops the bisection used
  // Real-loop effects of the trial.
  double frame_rate_hz = 0;
  int latency_frames = 0;
  bool pixel_quantization = false;
  double v_max = 0, omega_max = 0, extrinsic_rotation_deg = 0, extrinsic_lever_arm_m = 0;
};

enum class ColumnType { i64, i32, u8, f64 };
struct Column {
  const char* name;
  const char* unit;
  ColumnType type;
  const char* description;
};
/// Every column of /trials, in file order.
const std::vector<Column>& trial_columns();
/// A row's value of a column as a double (for summaries, comparisons and MPI messages:
/// every column's values are exactly representable as doubles).
double column_value(const TrialRow& r, std::size_t column_index);
void set_column_value(TrialRow& r, std::size_t column_index, double value);

/// Writes a results file; owns the HDF5 handle.
class ResultsWriter {
 public:
  /// Create `path` (fails with ConfigError if it exists and !force, or cannot be created).
  static ResultsWriter create(const std::string& path, const std::string& config_json,
                              std::uint64_t seed, std::int64_t trials, bool force,
                              std::int64_t block_rows = 1024);
  /// Continue a file for --resume (checks format and config hash): its committed rows and
  /// trajectories are copied into a fresh file that atomically replaces it; rows beyond
  /// rows_committed are dropped.
  static ResultsWriter resume(const std::string& path, const std::string& config_json,
                              std::int64_t block_rows = 1024);
  ResultsWriter(ResultsWriter&&) noexcept;
  ResultsWriter& operator=(ResultsWriter&&) = delete;
  ResultsWriter(const ResultsWriter&) = delete;
  ~ResultsWriter();

  std::int64_t rows_committed() const { return committed_; }
  /// Append rows (trial order) and commit them: flush, then rows_committed, flush. For crash
  /// safety each call should end on a chunk boundary (a multiple of block_rows) or the end.
  void append(const std::vector<TrialRow>& rows);
  void write_trajectory(const std::string& name, const Trajectory& tr, const PixelSet& p_star);
  void set_complete();
  /// A root attribute holding text (e.g. sampled_parameters, a JSON list).
  void set_text_attribute(const std::string& name, const std::string& value);

 private:
  ResultsWriter() = default;
  void open_datasets();
  hid_t open_column(const Column& c) const;
  hid_t file_ = -1;
  std::int64_t committed_ = 0;
  hsize_t chunk_ = 1024;
  std::string path_;
};

/// Read access to a results file.
class ResultsReader {
 public:
  explicit ResultsReader(const std::string& path);  // ConfigError on a foreign/truncated file
  ~ResultsReader();
  ResultsReader(const ResultsReader&) = delete;
  ResultsReader& operator=(const ResultsReader&) = delete;
  std::int64_t rows() const { return rows_; }  // committed rows
  std::int64_t trials() const { return trials_; }
  bool complete() const { return complete_; }
  const std::string& config() const { return config_; }
  std::uint64_t seed() const { return seed_; }
  bool has_column(const std::string& name) const;
  std::vector<double> column(const std::string& name) const;  // first rows() values
  std::vector<double> column(const std::string& name, std::int64_t first, std::int64_t count) const;
  std::vector<TrialRow> read_rows(std::int64_t first, std::int64_t count) const;
  bool config_hash(std::string& out) const {
    out = hash_;
    return has_hash_;
  }
  /// Copy /trajectories/<k> for k < below into another open file.
  void copy_trajectories(hid_t destination, std::int64_t below) const;

 private:
  hid_t file_ = -1;
  std::string hash_;
  bool has_hash_ = false;
  std::int64_t rows_ = 0, trials_ = 0;
  bool complete_ = false;
  std::string config_;
  std::uint64_t seed_ = 0;
  std::string path_;
};

/// FNV-1a 64 of a string, as 16 hex digits (the config hash of --resume).
std::string config_hash(const std::string& config_json);

}  // namespace vsrobust
