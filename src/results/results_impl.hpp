#pragma once
// The reader's state, shared with the writer's resume (private to src/).
#include <optional>
#include <string>

#include "results/h5.hpp"
#include "results/path_lock.hpp"
#include "results/results_schema.hpp"

namespace vsrobust {

struct detail::ReaderState {
  std::string path;
  schema::Schema schema = schema::build_schema();
  mutable h5::Handle file;
  schema::FileFacts facts;
  std::optional<WriterInfo> writer;  // another process holding the path's lock
  bool writes_this_file = false;     // ... and writing this very file (not its replacement)
  bool own_writer = false;           // this process holds the path's lock

  /// Open (or reopen) the file read-only, without HDF5's file lock: a live writer holds it.
  void open() const;
  /// Run a read; while another process writes the file, a failed read is tried again on a
  /// freshly opened file (the writer may have been half-way through updating metadata).
  template <class F>
  auto retrying(F f) const -> decltype(f());
  /// Copy the trajectories of the committed trials (/trajectories/<k> and <k>_<controller>, k
  /// below rows_committed / controllers) into another open file.
  void copy_trajectories(hid_t destination) const;
};

/// Open and validate a results file against a schema (ResultsReader uses the build's).
std::unique_ptr<detail::ReaderState> open_results(const std::string& path,
                                                  const schema::Schema& schema);

}  // namespace vsrobust
