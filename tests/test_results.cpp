// The results file: rows round-trip, rows_committed, resume, refusals, validation on read
// (each violation its own damaged file), format versions, the lock on the path, the
// temporary file that replaces an existing one only once it holds rows.
#include <catch2/catch.hpp>
#include <unistd.h>

#include <csignal>
#include <cstring>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>

#include "results/h5.hpp"
#include "results/path_lock.hpp"
#include "results/results_contained.hpp"
#include "results/results_hash.hpp"
#include "results/results_impl.hpp"
#include "test_util.hpp"
#include "vsrobust/experiment.hpp"
#include "vsrobust/results.hpp"
#include "vsrobust/sampling.hpp"
#include "vsrobust/sweep.hpp"

using namespace vsrobust;
using Catch::Contains;
using vsrobust::test::TempFile;
namespace fs = std::filesystem;

namespace {
using vsrobust::test::temp_path;
TrialRow row(std::int64_t k) {
  TrialRow r;
  r.trial = k;
  r.run.status = static_cast<Status>(k % 7);
  r.run.converged = k % 7 == 0;
  r.run.t_conv = r.run.converged ? 0.5 * k : std::nan("");
  r.in.gains.k_v1 = 1.0 + k;
  r.cond.report.cond_49 = k % 3 == 0;
  r.run.sign_flips = static_cast<int>(k);
  r.cond.report.lambda0 = 0.25;
  return r;
}

// The filled-in config of an experiment of `trials` trials (what a sweep records).
std::string config(std::int64_t trials, std::uint64_t seed = 7) {
  return to_json(load_experiment(nlohmann::json{{"trials", trials}, {"seed", seed}})).dump();
}

// A file of 10 trials, `rows` of them committed in blocks of 4.
void write_file(const std::string& path, std::int64_t rows, bool complete = false) {
  ResultsWriter w = ResultsWriter::create(path, config(10), 7, 10, true, 4);
  for (std::int64_t first = 0; first < rows; first += 4) {
    std::vector<TrialRow> block;
    for (std::int64_t k = first; k < std::min(first + 4, rows); ++k) block.push_back(row(k));
    w.append(block);
  }
  if (complete) w.set_complete();
}

// Change a file with the HDF5 C API (the damage a test needs).
void tamper(const std::string& path, const std::function<void(hid_t)>& change) {
  const h5::QuietErrors quiet;
  const h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
  REQUIRE(f.valid());
  change(f.get());
}

// Make a file of format `version` of a current one, as far as its columns go: the columns
// introduced after `version` (Column::since) are deleted from /trials and from /trials_hash (its
// `columns` and one hash entry each), the kept entries as they were.
void drop_columns_after(hid_t file, int version) {
  const h5::Handle t(H5Dopen2(file, results_hash::kDataset, H5P_DEFAULT));
  REQUIRE(t.valid());
  const auto rows = *h5::read_integer(t.get(), "rows");
  const auto names = *h5::read_text_list(t.get(), "columns", h5::Strings::fixed);
  const h5::Handle space(H5Dget_space(t.get()));
  hsize_t dims[2] = {0, 0};
  REQUIRE(H5Sget_simple_extent_dims(space.get(), dims, nullptr) == 2);
  std::vector<std::uint64_t> all(dims[0] * dims[1]);
  REQUIRE(H5Dread(t.get(), H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, all.data()) >= 0);
  std::vector<std::string> kept;
  std::vector<std::size_t> keep = {0};  // entry 0: the block's end
  for (std::size_t i = 0; i < names.size(); ++i) {
    const int c = column_index(names[i]);
    REQUIRE(c >= 0);
    if (trial_columns()[static_cast<std::size_t>(c)].since <= version) {
      kept.push_back(names[i]);
      keep.push_back(1 + i);
    } else {
      REQUIRE(H5Ldelete(file, ("/trials/" + names[i]).c_str(), H5P_DEFAULT) >= 0);
    }
  }
  std::vector<std::uint64_t> out;
  for (hsize_t k = 0; k < dims[0]; ++k)
    for (const std::size_t j : keep) out.push_back(all[k * dims[1] + j]);
  REQUIRE(H5Ldelete(file, results_hash::kDataset, H5P_DEFAULT) >= 0);
  const hsize_t nd[2] = {dims[0], keep.size()}, maxd[2] = {H5S_UNLIMITED, keep.size()},
                chunk[2] = {1, keep.size()};
  const h5::Handle s2(H5Screate_simple(2, nd, maxd));
  const h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
  REQUIRE(H5Pset_chunk(dcpl.get(), 2, chunk) >= 0);
  REQUIRE(H5Pset_fletcher32(dcpl.get()) >= 0);
  const h5::Handle d(H5Dcreate2(file, results_hash::kDataset, H5T_STD_U64LE, s2.get(), H5P_DEFAULT,
                                dcpl.get(), H5P_DEFAULT));
  REQUIRE(d.valid());
  REQUIRE(H5Dwrite(d.get(), H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) >= 0);
  h5::write_scalar<std::int64_t>(d.get(), "rows", rows);
  h5::write_text_list(d.get(), "columns", kept);
}

// Recompute the block hashes of a column in /trials_hash (results_hash.hpp): values written
// behind the hashes' back then reach the value checks, as a writer's bug would.
void rehash(hid_t file, const char* dataset) {
  const h5::Handle d(H5Dopen2(file, dataset, H5P_DEFAULT));
  const h5::Handle space(H5Dget_space(d.get()));
  std::vector<double> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get())));
  REQUIRE(H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) >= 0);
  const h5::Handle t(H5Dopen2(file, results_hash::kDataset, H5P_DEFAULT));
  const auto rows = static_cast<std::size_t>(*h5::read_integer(t.get(), "rows"));
  const auto names = *h5::read_text_list(t.get(), "columns", h5::Strings::fixed);
  const std::string column = std::string(dataset).substr(std::string(dataset).rfind('/') + 1);
  const auto at =
      static_cast<hsize_t>(1 + (std::find(names.begin(), names.end(), column) - names.begin()));
  const h5::Handle tspace(H5Dget_space(t.get()));
  for (std::size_t k = 0; k * rows < v.size(); ++k) {
    const std::uint64_t h = results_hash::hash_values(results_hash::kSeed, v.data() + k * rows,
                                                      std::min(rows, v.size() - k * rows));
    const hsize_t start[2] = {k, at}, count[2] = {1, 1};
    H5Sselect_hyperslab(tspace.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
    const h5::Handle one(H5Screate_simple(2, count, nullptr));
    REQUIRE(H5Dwrite(t.get(), H5T_NATIVE_UINT64, one.get(), tspace.get(), H5P_DEFAULT, &h) >= 0);
  }
}

// Write values into a column; with `hashed`, its block hashes follow (see rehash).
template <class T>
void write_values(hid_t file, const char* dataset, std::int64_t first, const std::vector<T>& values,
                  bool hashed = true) {
  {
    const h5::Handle d(H5Dopen2(file, dataset, H5P_DEFAULT));
    const h5::Handle fspace(H5Dget_space(d.get()));
    const hsize_t start = static_cast<hsize_t>(first), n = values.size();
    H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, &start, nullptr, &n, nullptr);
    const h5::Handle mspace(H5Screate_simple(1, &n, nullptr));
    REQUIRE(H5Dwrite(d.get(), h5::native_type<T>(), mspace.get(), fspace.get(), H5P_DEFAULT,
                     values.data()) >= 0);
  }
  if (hashed) rehash(file, dataset);
}

void replace_dataset(hid_t file, const char* name, hid_t type, hsize_t n) {
  REQUIRE(H5Ldelete(file, name, H5P_DEFAULT) >= 0);
  const h5::Handle space(H5Screate_simple(1, &n, nullptr));
  const h5::Handle d(
      H5Dcreate2(file, name, type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  REQUIRE(d.valid());
}

// The string attributes of an object, by name.
std::vector<std::string> string_attributes(hid_t obj) {
  std::vector<std::string> names;
  hsize_t at = 0;
  H5Aiterate2(
      obj, H5_INDEX_NAME, H5_ITER_INC, &at,
      [](hid_t o, const char* name, const H5A_info_t*, void* out) -> herr_t {
        const h5::Handle a(H5Aopen(o, name, H5P_DEFAULT));
        const h5::Handle type(H5Aget_type(a.get()));
        if (H5Tget_class(type.get()) == H5T_STRING)
          static_cast<std::vector<std::string>*>(out)->emplace_back(name);
        return 0;
      },
      &names);
  return names;
}

// Rewrite a fixed-length string attribute (scalar or 1-D) as variable-length strings, as
// formats 1 to 5 stored them.
void make_variable(hid_t obj, const char* name) {
  const h5::Handle a(H5Aopen(obj, name, H5P_DEFAULT));
  const h5::Handle space(H5Aget_space(a.get()));
  const bool scalar = H5Sget_simple_extent_type(space.get()) == H5S_SCALAR;
  std::vector<std::string> values;
  if (scalar)
    values = {*h5::read_text(obj, name, h5::Strings::fixed)};
  else
    values = *h5::read_text_list(obj, name, h5::Strings::fixed);
  const h5::Handle copy(H5Scopy(space.get()));
  REQUIRE(H5Adelete(obj, name) >= 0);
  const h5::Handle type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  const h5::Handle b(H5Acreate2(obj, name, type.get(), copy.get(), H5P_DEFAULT, H5P_DEFAULT));
  std::vector<const char*> p;
  for (const auto& v : values) p.push_back(v.c_str());
  REQUIRE(H5Awrite(b.get(), type.get(), p.data()) >= 0);
}

// The objects of a results file that carry text attributes.
std::vector<std::string> objects_with_text() {
  std::vector<std::string> objects = {"/", results_hash::kDataset};
  for (const Column& c : trial_columns()) objects.push_back(schema::column_path(c));
  return objects;
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
}  // namespace

TEST_CASE("results: rows written in blocks read back exactly, rows_committed, complete",
          "[results]") {
  const TempFile path("rows.h5");
  {
    ResultsWriter w = ResultsWriter::create(path, config(10), 7, 10, false);
    w.append({row(0), row(1), row(2), row(3)});
    w.append({row(4), row(5)});
    CHECK(w.rows_committed() == 6);
  }
  {
    const ResultsReader r(path);
    CHECK(r.rows() == 6);
    CHECK(r.trials() == 10);
    CHECK_FALSE(r.complete());
    CHECK_FALSE(r.in_progress());
    CHECK(r.seed() == 7);
    CHECK(r.config() == config(10));
    CHECK(r.format_version() == kResultsFormat.version);
    const auto rows = r.read_rows(0, 6);
    for (int k = 0; k < 6; ++k) {
      const TrialRow e = row(k);
      for (std::size_t c = 0; c < trial_columns().size(); ++c) {
        const double a = column_value(rows[k], c), b = column_value(e, c);
        INFO("column " << trial_columns()[c].name << " row " << k);
        CHECK(((std::isnan(a) && std::isnan(b)) || a == b));
      }
    }
  }
  {
    ResultsWriter w = ResultsWriter::resume(path, config(10));
    CHECK(w.rows_committed() == 6);
    w.append({row(6), row(7), row(8), row(9)});
    w.set_complete();
  }
  const ResultsReader r(path);
  CHECK(r.rows() == 10);
  CHECK(r.complete());
  CHECK(r.column("k_v1")[9] == 10.0);
  const VerifyReport v = r.verify();
  CHECK(v.columns == static_cast<std::int64_t>(trial_columns().size()));
  CHECK(v.chunks == v.columns * 1);  // 10 rows in chunks of 1024
  CHECK(v.uncommitted_rows == 0);
  CHECK_FALSE(fs::exists(path.path() + ".lock"));
  CHECK_FALSE(fs::exists(path.path() + ".tmp"));
}

// Issue 28, 6: a results file whose `config` is nested 29 000 levels deep (58 000 bytes, within
// an attribute's 59 999) crashed the reader's JSON parser; it is refused by the nesting limit
// of every JSON text (docs/cli.md), before anything is parsed that deep.
TEST_CASE("results: a stored config nested deeper than the JSON limit is refused, not parsed",
          "[results]") {
  const TempFile path("deep_config.h5");
  write_file(path, 4, true);
  const std::size_t n = 29000;
  tamper(path,
         [&](hid_t f) { h5::write_text(f, "config", std::string(n, '[') + std::string(n, ']')); });
  CHECK_THROWS_WITH(ResultsReader(path),
                    Contains(path.path() + ": attribute config: not JSON (config: /0/0/") &&
                        Contains(": nested deeper than the 64 levels"));
}

// docs/results.md, "Crash consistency": a resume copies whole blocks and carries the committed
// rows of a partial last block (a sweep stopped inside a block) to its first block, which it
// writes whole, once; its file takes the old one's place only then. Before, it put a copy
// with the partial chunk in place and rewrote that chunk, committed rows in it, to fill it up.
TEST_CASE(
    "results: a resume after a partial block writes that block once, whole, and replaces "
    "the old file only then",
    "[results][resume]") {
  const TempFile path("partial.h5");
  write_file(path, 6);  // blocks of 4: rows 4 and 5 are a partial block
  const std::string before = bytes_of(path);
  {
    ResultsWriter w = ResultsWriter::resume(path, config(10), 4);
    CHECK(w.rows_committed() == 6);
    CHECK(bytes_of(path) == before);  // rows 4 and 5 are not written yet: the old file stays
  }
  CHECK(bytes_of(path) == before);  // a resume that added nothing changed nothing
  CHECK_FALSE(fs::exists(path.path() + ".tmp"));
  {
    ResultsWriter w = ResultsWriter::resume(path, config(10), 4);
    w.append({row(6), row(7)});  // rows 4..7: the block whole
    CHECK(bytes_of(path) != before);
    CHECK(ResultsReader(path).rows() == 8);
    w.append({row(8), row(9)});
    w.set_complete();
  }
  const ResultsReader r(path);
  CHECK(r.complete());
  const std::vector<double> k_v1 = r.column("k_v1"), trial = r.column("trial");
  REQUIRE(k_v1.size() == 10);
  for (std::size_t k = 0; k < 10; ++k) {
    CHECK(k_v1[k] == row(static_cast<std::int64_t>(k)).in.gains.k_v1);
    CHECK(trial[k] == static_cast<double>(k));
  }
  // Every chunk read, its checksum and block hash checked: 3 chunks of 4, 4 and 2 rows.
  CHECK(r.verify().chunks == 3 * static_cast<std::int64_t>(trial_columns().size()));
}

TEST_CASE(
    "results: a resume of a file whose rows are all committed, the last block partial, "
    "writes that block when it completes the file",
    "[results][resume]") {
  const TempFile path("partial_end.h5");
  write_file(path, 10);  // not complete; rows 8 and 9 are the last, partial, block
  {
    ResultsWriter w = ResultsWriter::resume(path, config(10), 4);
    CHECK(w.rows_committed() == 10);
    w.set_complete();
  }
  const ResultsReader r(path);
  CHECK(r.complete());
  CHECK(r.rows() == 10);
  CHECK(r.column("k_v1")[9] == row(9).in.gains.k_v1);
  CHECK_FALSE(fs::exists(path.path() + ".tmp"));
}

TEST_CASE(
    "results: config_hash covers the sampling scheme and the control laws' versions (resume key)",
    "[results][resume]") {
  const TempFile path("provenance.h5");
  const Experiment e = load_experiment(nlohmann::json::parse(config(2)));
  const std::string p = sweep_provenance(e);
  CHECK(p == "{\"control_laws\":[\"quaternion@1\"],\"sampling_scheme\":" +
                 std::to_string(kSamplingScheme) + "}");
  { ResultsWriter::create(path, config(2), 7, 2, false, 1024, p).append({row(0)}); }
  {
    const ResultsReader r(path);  // validated: config_hash is the hash of config and provenance
    CHECK(r.provenance() == p);
    CHECK(*r.config_hash() == config_hash(config(2), p));
    CHECK(*r.config_hash() != config_hash(config(2)));
  }
  // The same experiment file under another sampling scheme (or law version) is not resumed.
  const std::string other = "{\"control_laws\":[\"quaternion@1\"],\"sampling_scheme\":" +
                            std::to_string(kSamplingScheme + 1) + "}";
  CHECK_THROWS_WITH(ResultsWriter::resume(path, config(2), 1024, other),
                    Contains("made from the same experiment but with provenance") &&
                        Contains("a different sampling scheme or control-law version"));
  CHECK_NOTHROW(ResultsWriter::resume(path, config(2), 1024, p));
}

TEST_CASE(
    "results: refuses to overwrite without force, to resume another experiment, foreign files",
    "[results][errors]") {
  const TempFile path("refuse.h5"), text("not.h5"), cut("cut.h5");
  { ResultsWriter::create(path, config(1), 7, 1, false).append({row(0)}); }
  CHECK_THROWS_WITH(ResultsWriter::create(path, config(1), 7, 1, false),
                    Contains("the results file exists"));
  CHECK_NOTHROW(ResultsWriter::create(path, config(1), 7, 1, true).append({row(0)}));
  CHECK_THROWS_WITH(ResultsWriter::resume(path, config(1, 8)),
                    Contains("made from a different experiment"));
  std::ofstream(text.path()) << "not hdf5";
  CHECK_THROWS_WITH(ResultsReader(text), Contains("not an HDF5 file"));
  CHECK_THROWS_WITH(ResultsWriter::resume(text, "{}"), Contains("not an HDF5 file"));
  CHECK_THROWS_WITH(ResultsReader(temp_path("missing.h5")), Contains("no such file"));
  CHECK_THROWS_WITH(ResultsWriter::create("/nonexistent-dir/x.h5", "{}", 1, 1, false),
                    Contains("cannot create"));
  // A truncated file: the first 2 kB of a real one.
  {
    const std::string all = bytes_of(path);
    std::ofstream(cut.path(), std::ios::binary).write(all.data(), 2048);
  }
  CHECK_THROWS_AS(ResultsReader(cut), FileError);
}

TEST_CASE("results: columns carry units and the status names for readers without our code",
          "[results]") {
  const auto& cols = trial_columns();
  CHECK(cols.front().name == std::string("trial"));
  bool has_status = false;
  for (const auto& c : cols) {
    CHECK(std::string(c.unit).size() > 0);
    CHECK(c.since >= 1);
    CHECK(c.since <= kResultsFormat.version);
    has_status = has_status || std::string(c.name) == "status";
  }
  CHECK(has_status);
  CHECK(std::string(name_of(Status::degenerate)) == "degenerate");
  CHECK(format_string() == "vsrobust-trials/" + std::to_string(kResultsFormat.version));
  CHECK(schema::parse_format("vsrobust-trials/12") == 12);
  CHECK(schema::parse_format("vsrobust-trials/") == 0);
  CHECK(schema::parse_format("vsrobust-trials/1x") == 0);
  CHECK(schema::parse_format("other/1") == 0);
}

TEST_CASE("results: a failure leaves no HDF5 object open and HDF5's error printing as it was",
          "[results][errors]") {
  const TempFile good("good.h5"), cut("cut2.h5"), text("text2.h5");
  write_file(good, 4);
  std::ofstream(text.path()) << "not hdf5";
  {
    const std::string all = bytes_of(good);
    std::ofstream(cut.path(), std::ios::binary).write(all.data(), 3000);
  }
  H5E_auto2_t before = nullptr;
  void* before_data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &before, &before_data);
  CHECK(before != nullptr);  // HDF5's default: print the stack
  CHECK_THROWS_AS(ResultsReader(text), FileError);
  CHECK_THROWS_AS(ResultsReader(cut), FileError);
  CHECK_THROWS_AS(ResultsWriter::resume(good, config(10, 8)), FileError);
  CHECK_THROWS_AS(ResultsReader(good).column("no_such_column"), FileError);
  tamper(good, [](hid_t f) { h5::write_scalar<std::int64_t>(f, "rows_committed", 99); });
  CHECK_THROWS_AS(ResultsReader(good), FileError);
  CHECK_THROWS_AS(ResultsWriter::resume(good, config(10)), FileError);
  CHECK(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL) ==
        0);  // no file, dataset, group, type or attribute left open
  H5E_auto2_t after = nullptr;
  void* after_data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &after, &after_data);
  CHECK(after == before);
  CHECK(after_data == before_data);
}

// Each violation, made by hand in an otherwise sound file of 10 trials with 8 committed: the
// reader refuses it naming the file, the dataset and the row; resume refuses it too and leaves
// the file as it was.
TEST_CASE("results: every reader refuses a damaged or tampered file, naming what and where",
          "[results][errors]") {
  struct Damage {
    const char* what;
    std::function<void(hid_t)> change;
    std::string message;
  };
  const std::vector<Damage> damages = {
      {"rows_committed beyond the rows",
       [](hid_t f) { h5::write_scalar<std::int64_t>(f, "rows_committed", 9); },
       "attribute rows_committed: = 9: more than the 8 rows the columns hold"},
      {"rows_committed negative",
       [](hid_t f) { h5::write_scalar<std::int64_t>(f, "rows_committed", -1); },
       "attribute rows_committed: = -1: must be >= 0"},
      {"a status code outside names",
       [](hid_t f) { write_values<std::int32_t>(f, "/trials/status", 5, {9}); },
       "/trials/status row 5: code 9 is not one of the " + std::to_string(enum_count<Status>()) +
           " in its attribute names"},
      {"a controller code outside names",
       [](hid_t f) {
         const auto n = static_cast<std::int32_t>(enum_names<ControllerKind>().size());
         write_values<std::int32_t>(f, "/trials/controller", 2, {n, n + 1});
       },
       "/trials/controller row 2: code " + std::to_string(enum_names<ControllerKind>().size()) +
           " is not one of the " + std::to_string(enum_names<ControllerKind>().size()) +
           " in its attribute names (and 1 more rows)"},
      {"converged neither 0 nor 1",
       [](hid_t f) { write_values<std::uint8_t>(f, "/trials/converged", 7, {2}); },
       "/trials/converged row 7: 2, must be 0 or 1"},
      {"converged against status",
       [](hid_t f) { write_values<std::uint8_t>(f, "/trials/converged", 1, {1}); },
       "/trials/converged row 1: 1 where /trials/status is 1"},
      {"a flag neither 0 nor 1",
       [](hid_t f) { write_values<std::uint8_t>(f, "/trials/cond_49", 3, {7}); },
       "/trials/cond_49 row 3: 7, must be 0 or 1"},
      {"a trial index outside the experiment",
       [](hid_t f) { write_values<std::int64_t>(f, "/trials/trial", 4, {10}); },
       "/trials/trial row 4: 10, outside the experiment's trials 0..9"},
      {"a column shorter than rows_committed",
       [](hid_t f) {
         const h5::Handle d(H5Dopen2(f, "/trials/k_v1", H5P_DEFAULT));
         const hsize_t n = 6;
         REQUIRE(H5Dset_extent(d.get(), &n) >= 0);
       },
       "/trials/k_v1: 6 rows, fewer than rows_committed = 8"},
      {"a column of the wrong type",
       [](hid_t f) { replace_dataset(f, "/trials/converged", H5T_NATIVE_DOUBLE, 8); },
       "/trials/converged: type float64, expected uint8"},
      {"a missing column",
       [](hid_t f) { REQUIRE(H5Ldelete(f, "/trials/lambda0", H5P_DEFAULT) >= 0); },
       "/trials/lambda0: missing (format version " + std::to_string(kResultsFormat.version) +
           " has it)"},
      {"a missing config", [](hid_t f) { REQUIRE(H5Adelete(f, "config") >= 0); },
       "attribute config: missing"},
      {"an unparseable config", [](hid_t f) { h5::write_text(f, "config", "{\"trials\": 10,"); },
       "attribute config: not JSON"},
      {"a config that is no experiment",
       [](hid_t f) { h5::write_text(f, "config", "{\"trails\": 10}"); },
       "attribute config: not an experiment this build reads"},
      {"a config of another seed", [](hid_t f) { h5::write_text(f, "config", config(10, 8)); },
       "attribute seed: = 7, but config has seed 8"},
      {"trials inconsistent with the config",
       [](hid_t f) { h5::write_scalar<std::int64_t>(f, "trials", 12); },
       "attribute trials: = 12, but config describes 10 trials"},
      {"a config_hash that does not match",
       [](hid_t f) { h5::write_text(f, "config_hash", "0123456789abcdef"); },
       "attribute config_hash: = 0123456789abcdef, but config hashes to"},
      {"a foreign format", [](hid_t f) { h5::write_text(f, "format", "someone-else/1"); },
       "not a vsrobust results file (format 'someone-else/1'"},
      {"a later format",
       [](hid_t f) { h5::write_text(f, "format", format_string(kResultsFormat.version + 1)); },
       "by a later vsrobust; this build reads"},
  };
  for (const Damage& d : damages) {
    SECTION(d.what) {
      const TempFile path("damaged.h5");
      write_file(path, 8);
      tamper(path, d.change);
      const std::string before = bytes_of(path);
      CHECK_THROWS_WITH(ResultsReader(path), Contains(path.path() + ": ") && Contains(d.message));
      CHECK_THROWS_WITH(ResultsWriter::resume(path, config(10)), Contains(d.message));
      CHECK(bytes_of(path) == before);
      CHECK_FALSE(fs::exists(path.path() + ".tmp"));
    }
  }
}

TEST_CASE("results: a flipped byte inside a chunk is refused by the checksum",
          "[results][errors]") {
  const TempFile path("flipped.h5");
  write_file(path, 8);
  // The stored chunk of /trials/status: flip a byte in its middle.
  haddr_t where = 0;
  hsize_t size = 0;
  {
    const h5::QuietErrors quiet;
    const h5::Handle f(H5Fopen(path.path().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
    const h5::Handle d(H5Dopen2(f.get(), "/trials/status", H5P_DEFAULT));
    hsize_t offset[1] = {0};
    unsigned mask = 0;
    REQUIRE(H5Dget_chunk_info_by_coord(d.get(), offset, &mask, &where, &size) >= 0);
  }
  REQUIRE(size > 8);
  {
    std::fstream io(path.path(), std::ios::in | std::ios::out | std::ios::binary);
    io.seekg(static_cast<std::streamoff>(where + size / 2));
    const char c = static_cast<char>(io.get() ^ 0x10);
    io.seekp(static_cast<std::streamoff>(where + size / 2));
    io.put(c);
  }
  CHECK_THROWS_WITH(
      ResultsReader(path),
      Contains(
          "/trials/status rows 0..7: cannot be read (data error detected by Fletcher32 checksum)"));
  CHECK_THROWS_WITH(ResultsWriter::resume(path, config(10)), Contains("Fletcher32"));
}

TEST_CASE("results: a file of an earlier format version reads, the columns it predates absent",
          "[results]") {
  // A build one version on, with a column added in that version.
  std::vector<Column> later = trial_columns();
  later.push_back({"new_metric", "1", ColumnType::f64, "a column of the next version",
                   kResultsFormat.version + 1});
  const schema::Schema next{&later, kResultsFormat.version + 1};
  const TempFile path("older.h5");
  write_file(path, 8, true);
  {
    const auto r = open_results(path, next);
    CHECK(r->facts.version == kResultsFormat.version);
    CHECK(r->facts.rows_committed == 8);
    CHECK_FALSE(r->facts.present.back());  // reported absent, not an error
    CHECK(r->facts.present.front());
  }
  // The same file claiming the next version lacks the column: that is an error.
  tamper(path,
         [](hid_t f) { h5::write_text(f, "format", format_string(kResultsFormat.version + 1)); });
  CHECK_THROWS_WITH(open_results(path, next),
                    Contains("/trials/new_metric: missing (format version " +
                             std::to_string(kResultsFormat.version + 1) + " has it)"));
  // This build cannot resume a file of another version.
  const TempFile other("other-version.h5");
  write_file(other, 4);
  tamper(other, [](hid_t f) { h5::write_text(f, "format", format_string(0)); });
  CHECK_THROWS_WITH(ResultsReader(other), Contains("not a vsrobust results file"));
}

TEST_CASE(
    "results: text attributes are fixed-length strings - variable-length ones are refused "
    "from format 6 on and read in files of format 5 and before (docs/results.md)",
    "[results][errors]") {
  const TempFile path("strings.h5");
  write_file(path, 8, true);
  std::vector<TrialRow> rows_before;
  std::string config_before;
  {
    const ResultsReader original(path);
    rows_before = original.read_rows(0, 8);
    config_before = original.config();
  }
  std::size_t texts = 0;
  tamper(path, [&](hid_t f) {
    for (const std::string& o : objects_with_text()) {
      const h5::Handle obj(H5Oopen(f, o.c_str(), H5P_DEFAULT));
      for (const std::string& name : string_attributes(obj.get())) {
        const h5::Handle a(H5Aopen(obj.get(), name.c_str(), H5P_DEFAULT));
        const h5::Handle type(H5Aget_type(a.get()));
        CHECK(H5Tis_variable_str(type.get()) == 0);
        ++texts;
      }
    }
  });
  CHECK(texts >= 4 + 2 * trial_columns().size());  // the root's four, units and description

  // One variable-length attribute in a file of this format: refused, without reading it.
  SECTION("a variable-length attribute in format 6 is refused") {
    struct Case {
      const char* object;
      const char* name;
      std::string message;
    };
    const std::vector<Case> cases = {
        {"/", "format",
         "attribute format: a variable-length string (format 6 on stores "
         "fixed-length strings only)"},
        {"/", "config", "attribute config: not a text"},
        {"/trials/status", "names",
         "/trials/status: attribute names missing or not a list of texts"},
    };
    for (const Case& c : cases) {
      const TempFile damaged("strings-damaged.h5");
      fs::copy_file(path.path(), damaged.path(), fs::copy_options::overwrite_existing);
      tamper(damaged, [&](hid_t f) {
        const h5::Handle obj(H5Oopen(f, c.object, H5P_DEFAULT));
        make_variable(obj.get(), c.name);
      });
      CHECK_THROWS_WITH(ResultsReader(damaged), Contains(c.message));
    }
  }
  // Every text attribute variable-length, the format 5: read, the same rows.
  SECTION("a file of format 5 with variable-length strings reads") {
    tamper(path, [&](hid_t f) {
      h5::write_text(f, "format", format_string(schema::kFixedStringsSince - 1));
      drop_columns_after(f, schema::kFixedStringsSince - 1);
      for (const std::string& o : objects_with_text()) {
        const h5::Handle obj(H5Oopen(f, o.c_str(), H5P_DEFAULT));
        for (const std::string& name : string_attributes(obj.get()))
          make_variable(obj.get(), name.c_str());
      }
    });
    const ResultsReader r(path);
    CHECK(r.format_version() == schema::kFixedStringsSince - 1);
    CHECK(r.rows() == 8);
    CHECK_NOTHROW(r.verify());
    const std::vector<TrialRow> a = r.read_rows(0, 8), &b = rows_before;
    for (std::size_t k = 0; k < a.size(); ++k) {
      CHECK(a[k].trial == b[k].trial);
      CHECK(a[k].run.status == b[k].run.status);
      CHECK(a[k].in.gains.k_v1 == b[k].in.gains.k_v1);
    }
    CHECK(r.config() == config_before);
  }
}

TEST_CASE("results: one writer per path - a second is refused and changes nothing",
          "[results][lock]") {
  const TempFile path("locked.h5");
  write_file(path, 8, true);
  const std::string before = bytes_of(path);
  {
    ResultsWriter first = ResultsWriter::create(path, config(10), 7, 10, true, 4);
    CHECK(fs::exists(path.path() + ".lock"));
    const std::string busy = path.path() + " is being written by another process (pid " +
                             std::to_string(::getpid()) + ")";
    CHECK_THROWS_WITH(ResultsWriter::create(path, config(10), 7, 10, true, 4), busy);
    CHECK_THROWS_WITH(ResultsWriter::create(path, config(10), 7, 10, false, 4), busy);
    CHECK_THROWS_WITH(ResultsWriter::resume(path, config(10), 4), busy);
    // Until its first block is committed, the file it replaces is as it was.
    CHECK(bytes_of(path) == before);
    CHECK(ResultsReader(path).rows() == 8);
    first.append({row(0), row(1), row(2), row(3)});
    CHECK(ResultsReader(path).rows() == 4);
    CHECK_FALSE(fs::exists(path.path() + ".tmp"));
    first.set_complete();
  }
  CHECK_FALSE(fs::exists(path.path() + ".lock"));
  CHECK(ResultsReader(path).complete());
  // A writer that commits nothing leaves the old file and no temporary file.
  const std::string now = bytes_of(path);
  { ResultsWriter unused = ResultsWriter::create(path, config(10), 7, 10, true, 4); }
  CHECK(bytes_of(path) == now);
  CHECK_FALSE(fs::exists(path.path() + ".tmp"));
  // A lock file left by a killed writer (no one holds it) is taken over.
  std::ofstream(path.path() + ".lock") << "pid 1\n";
  CHECK_FALSE(live_writer(path).has_value());
  CHECK_NOTHROW(ResultsWriter::resume(path, config(10), 4));
  CHECK_FALSE(fs::exists(path.path() + ".lock"));
}

TEST_CASE("results: a grid sweep without \"trials\" (one trial per cell) validates", "[results]") {
  const TempFile path("grid.h5");
  const Experiment e = load_experiment(nlohmann::json::parse(
      R"({"sampler": "grid", "calibration": {"alpha_scale": {"values": [0.5, 1, 2]}}})"));
  const TrialSampler sampler(e);
  REQUIRE(sampler.trials() == 3);
  {
    ResultsWriter w =
        ResultsWriter::create(path, to_json(e).dump(), e.seed, sampler.trials(), false);
    w.append({row(0), row(1), row(2)});
    w.set_complete();
  }
  const ResultsReader r(path);
  CHECK(r.rows() == 3);
  CHECK(r.trials() == 3);
}

namespace {
// The bytes of /trials/<column>'s chunk index (its v1 B-tree nodes), from HDF5's own count.
hsize_t chunk_index_bytes(const std::string& path, const char* column) {
  const h5::QuietErrors quiet;
  const h5::Handle fapl = schema::writer_access();  // the writer's (this process has it open)
  const h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()));
  H5O_info_t info;
  const std::string where = std::string("/trials/") + column;
  REQUIRE(H5Oget_info_by_name2(f.get(), where.c_str(), &info, H5O_INFO_META_SIZE, H5P_DEFAULT) >=
          0);
  return info.meta_size.obj.index_size;
}

// A 1-D dataset as the writer makes a column (chunks of 4, shuffle, gzip, Fletcher32) of `type`.
void replace_column(hid_t file, const char* name, hid_t type, const std::vector<double>& values) {
  REQUIRE(H5Ldelete(file, name, H5P_DEFAULT) >= 0);
  const hsize_t n = values.size(), chunk = 4;
  const h5::Handle space(H5Screate_simple(1, &n, nullptr));
  const h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
  H5Pset_chunk(dcpl.get(), 1, &chunk);
  H5Pset_shuffle(dcpl.get());
  H5Pset_deflate(dcpl.get(), 4);
  H5Pset_fletcher32(dcpl.get());
  const h5::Handle d(
      H5Dcreate2(file, name, type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
  REQUIRE(d.valid());
  REQUIRE(H5Dwrite(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0);
}

std::vector<double> column_of(const std::string& path, const char* name) {
  const h5::QuietErrors quiet;
  const h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  const h5::Handle d(H5Dopen2(f.get(), name, H5P_DEFAULT));
  const h5::Handle space(H5Dget_space(d.get()));
  std::vector<double> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get())));
  REQUIRE(H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) >= 0);
  return v;
}

// Overwrite the stored bytes of a dataset's first chunk with zeros (its Fletcher32 is then 0).
void zero_first_chunk(const std::string& path, const char* name) {
  haddr_t where = 0;
  hsize_t size = 0;
  {
    const h5::QuietErrors quiet;
    const h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
    const h5::Handle d(H5Dopen2(f.get(), name, H5P_DEFAULT));
    const h5::Handle space(H5Dget_space(d.get()));
    std::vector<hsize_t> offset(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space.get())));
    unsigned mask = 0;
    REQUIRE(H5Dget_chunk_info_by_coord(d.get(), offset.data(), &mask, &where, &size) >= 0);
  }
  REQUIRE(size > 0);
  std::fstream io(path, std::ios::in | std::ios::out | std::ios::binary);
  io.seekp(static_cast<std::streamoff>(where));
  io.write(std::string(size, '\0').data(), static_cast<std::streamsize>(size));
}
}  // namespace

TEST_CASE(
    "results: a column's chunk index never restructures after the first commit (one root node "
    "sized for the sweep)",
    "[results][crash]") {
  // 100 blocks of one row: the default index (64 entries a node) splits at the 65th chunk, and a
  // writer killed while it splits loses every committed row (tests/crash_test.sh). Sized for
  // the sweep, the index is one node from the first block to the last: its bytes never change.
  const TempFile path("index.h5");
  constexpr std::int64_t kRows = 100;
  ResultsExtent extent;
  extent.rows = kRows;
  ResultsWriter w = ResultsWriter::create(path, config(kRows), 7, kRows, true, 1, {}, extent);
  w.append({row(0)});
  const hsize_t first = chunk_index_bytes(path, "trial");
  REQUIRE(first > 0);
  for (std::int64_t k = 1; k < kRows; ++k) {
    w.append({row(k)});
    if (chunk_index_bytes(path, "trial") != first) FAIL("the chunk index grew at block " << k);
  }
  w.set_complete();
  const ResultsReader r(path);
  CHECK(r.rows() == kRows);
  CHECK(r.column("trial") == [] {
    std::vector<double> v;
    for (std::int64_t k = 0; k < kRows; ++k) v.push_back(static_cast<double>(k));
    return v;
  }());
}

TEST_CASE("results: a sweep of more blocks than one index node holds is refused before any write",
          "[results][crash][errors]") {
  const TempFile path("blocks.h5");
  ResultsExtent extent;
  extent.rows = kMaxBlocksPerColumn + 1;
  CHECK_THROWS_WITH(
      ResultsWriter::create(path, config(10), 7, 10, true, 1, {}, extent),
      path.path() +
          ": 65535 rows in blocks of 1 are 65535 blocks; a results file holds at most 65534 "
          "(its crash-safe chunk index, docs/results.md): use blocks of at least 2 rows (--block)");
  CHECK_FALSE(fs::exists(path.path()));
  CHECK_FALSE(fs::exists(path.path() + ".tmp"));
  extent.rows = kMaxBlocksPerColumn;
  CHECK_NOTHROW(ResultsWriter::create(path, config(10), 7, 10, true, 1, {}, extent));
}

TEST_CASE(
    "results: no silent misread: a type's layout, links, external storage and values "
    "behind their block hash are refused",
    "[results][errors]") {
  const TempFile path("misread.h5");
  write_file(path, 8, true);
  SECTION("a float column whose exponent bias was changed (class and size still float64)") {
    tamper(path, [&](hid_t f) {
      const h5::Handle t(H5Tcopy(H5T_IEEE_F64LE));
      REQUIRE(H5Tset_ebias(t.get(), 1024) >= 0);
      replace_column(f, "/trials/k_v1", t.get(), std::vector<double>(8, 2.0));
    });
    CHECK_THROWS_WITH(
        ResultsReader(path),
        Contains(path.path() + ": /trials/k_v1: type float64 of a layout other than the standard "
                               "one (precision 64, offset 0, order little-endian, sign bit 63, "
                               "exponent 11 bits at 52 with bias 1024, mantissa 52 bits at 0)"));
  }
  SECTION("a column that is a soft link to another") {
    tamper(path, [](hid_t f) {
      REQUIRE(H5Ldelete(f, "/trials/k_v1", H5P_DEFAULT) >= 0);
      REQUIRE(H5Lcreate_soft("/trials/k_v2", f, "/trials/k_v1", H5P_DEFAULT, H5P_DEFAULT) >= 0);
    });
    CHECK_THROWS_WITH(ResultsReader(path),
                      Contains(": /trials/k_v1: a soft link (refused: only datasets of its own)"));
  }
  SECTION("a column that is a second name of another") {
    tamper(path, [](hid_t f) {
      REQUIRE(H5Ldelete(f, "/trials/k_v1", H5P_DEFAULT) >= 0);
      REQUIRE(H5Lcreate_hard(f, "/trials/k_v2", f, "/trials/k_v1", H5P_DEFAULT, H5P_DEFAULT) >= 0);
    });
    CHECK_THROWS_WITH(
        ResultsReader(path),
        Contains("a second name of a dataset already read (refused: only datasets of its own)"));
  }
  SECTION("a column stored in an external file") {
    tamper(path, [](hid_t f) {
      REQUIRE(H5Ldelete(f, "/trials/k_v1", H5P_DEFAULT) >= 0);
      const hsize_t n = 8;
      const h5::Handle space(H5Screate_simple(1, &n, nullptr));
      const h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
      REQUIRE(H5Pset_external(dcpl.get(), "elsewhere.raw", 0, 64) >= 0);
      const h5::Handle d(H5Dcreate2(f, "/trials/k_v1", H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                                    dcpl.get(), H5P_DEFAULT));
      REQUIRE(d.valid());
    });
    CHECK_THROWS_WITH(ResultsReader(path),
                      Contains(": /trials/k_v1: stored in external files (refused: only datasets "
                               "of its own)"));
  }
  SECTION("a value rewritten in place, its chunk's checksums recomputed by HDF5") {
    tamper(path, [](hid_t f) { write_values<double>(f, "/trials/k_v1", 5, {42.0}, false); });
    const ResultsReader r(path);  // k_v1 is not among the columns read at open
    const std::string damaged = path.path() +
                                ": /trials/k_v1 rows 4..7: the values do not match their block "
                                "hash in /trials_hash (the file is damaged)";
    CHECK_THROWS_WITH(r.column("k_v1"), damaged);
    CHECK_THROWS_WITH(r.column("k_v1", 6, 1), damaged);  // a part of the block: the block read
    CHECK(r.column("k_v1", 0, 4) == std::vector<double>{1, 2, 3, 4});  // the blocks not touched
    CHECK_THROWS_WITH(r.verify(), damaged);
  }
  SECTION("the block hashes missing") {
    tamper(path, [](hid_t f) { REQUIRE(H5Ldelete(f, "/trials_hash", H5P_DEFAULT) >= 0); });
    CHECK_THROWS_WITH(ResultsReader(path),
                      Contains(": /trials_hash: missing (format version " +
                               std::to_string(kResultsFormat.version) + " has it)"));
  }
}

TEST_CASE(
    "results: a trajectory reads back as written, q of (19) in its shape - a chunk overwritten "
    "with zeros is refused by its hash",
    "[results][errors]") {
  const TempFile path("zeroed.h5");
  {
    ResultsWriter w = ResultsWriter::create(path, config(10), 7, 10, true, 4);
    Trajectory tr;
    for (int i = 0; i < 5; ++i) {
      tr.t.push_back(0.1 * i);
      tr.q.push_back(Vector4d(1, 0.1 * i, 0, 0));
      tr.q_hat.push_back(Vector4d(1, 0, 0.1 * i, 0));
      tr.e.push_back(Vector3d(i, 0, 0));
      tr.v.push_back(Vector3d(0, i, 0));
      tr.omega.push_back(Vector3d(0, 0, i));
      tr.pixels.push_back({});
      tr.V.push_back(1.0 / (1 + i));
    }
    w.write_trajectory("0", tr, desired_pixels(paper_scene()));
    w.set_text_attribute("sampled_parameters", "[\"alpha_scale\"]");
    w.append({row(0), row(1), row(2), row(3)});
  }
  CHECK(ResultsReader(path).verify().trajectory_datasets == 10);  // with pixels_measured
  {
    const ResultsReader r(path);
    CHECK(r.text_attribute("sampled_parameters") ==
          std::optional<std::string>("[\"alpha_scale\"]"));
    CHECK_FALSE(r.text_attribute("no_such_attribute"));
    CHECK(r.trajectory_names() == std::vector<std::string>{"0"});
    const std::vector<TrajectoryDataset> read = r.trajectory("0");
    CHECK(read.size() == 10);
    const auto q_ds = std::find_if(read.begin(), read.end(),
                                   [](const TrajectoryDataset& d) { return d.name == "q"; });
    REQUIRE(q_ds != read.end());
    CHECK(q_ds->shape == std::vector<std::int64_t>{5, 4});
    for (int i = 0; i < 5; ++i)  // [q0, q_v] of (19), row by row
      CHECK(q_ds->values[static_cast<std::size_t>(4 * i + 1)] == 0.1 * i);
    CHECK_THROWS_WITH(r.trajectory("1"), path.path() + ": no trajectory /trajectories/1");
  }
  const std::vector<double> q = column_of(path, "/trajectories/0/q");
  zero_first_chunk(path, "/trajectories/0/q");
  const std::string damaged =
      path.path() +
      ": /trajectories/0/q: the values do not match their attribute hash (the file is damaged)";
  CHECK_THROWS_WITH(ResultsReader(path).verify(), damaged);
  CHECK_THROWS_WITH(ResultsReader(path).trajectory("0"), damaged);
  CHECK(column_of(path, "/trajectories/0/q") != q);  // HDF5 itself reads the zeros
}

// The readers of the command line and the results fuzzer read in a child (results_contained.hpp):
// a fault of the HDF5 library on a damaged file is a refusal naming the file, never a crash of
// the caller; the child's exit, an interrupt and its memory reach the caller as they were.
TEST_CASE("run_contained: a fault in the child is a refusal naming the file it read") {
  using End = detail::Contained::End;
  const detail::Contained one = detail::run_contained([] {
    detail::note_results_input("a.h5");
    std::raise(SIGFPE);
    return 0;
  });
  CHECK(one.in_child);
  CHECK(one.end == End::faulted);
  CHECK(one.signal == SIGFPE);
  CHECK(one.message == "a.h5: the file is damaged: the HDF5 library faulted reading it (SIGFPE)");
  const detail::Contained two = detail::run_contained([] {
    detail::note_results_input("a.h5");
    detail::note_results_input("b.h5");
    detail::note_results_input("a.h5");  // (opened again: named once)
    std::raise(SIGSEGV);
    return 0;
  });
  CHECK(two.end == End::faulted);
  CHECK(two.message ==
        "a.h5, b.h5: one of these files is damaged: the HDF5 library faulted "
        "reading it (SIGSEGV)");
  // A fault handler of the caller's is not the child's: the child still ends by the signal.
  const auto previous = std::signal(SIGBUS, [](int) { std::_Exit(0); });
  const detail::Contained handled = detail::run_contained([] {
    std::raise(SIGBUS);
    return 0;
  });
  std::signal(SIGBUS, previous);
  CHECK(handled.end == End::faulted);
  CHECK(handled.message ==
        "a results file given as input is damaged: the HDF5 library faulted reading it (SIGBUS)");
  detail::note_results_input("c.h5");  // outside a child: nothing recorded, nothing shared
}

TEST_CASE("run_contained: the child's exit code, interrupt and memory reach the caller") {
  using End = detail::Contained::End;
  const detail::Contained refused = detail::run_contained([] { return 2; });
  CHECK(refused.end == End::exited);
  CHECK(refused.code == 2);
  CHECK(refused.message.empty());
  const detail::Contained threw =
      detail::run_contained([]() -> int { throw std::runtime_error("no"); });
  CHECK(threw.end == End::exited);
  CHECK(threw.code == 1);
  const detail::Contained stopped = detail::run_contained([] {
    std::raise(SIGTERM);
    return 0;
  });
  CHECK(stopped.end == End::interrupted);
  CHECK(stopped.signal == SIGTERM);
  const detail::Contained killed = detail::run_contained([] {
    std::raise(SIGKILL);
    return 0;
  });
  CHECK(killed.end == End::killed);
  CHECK(killed.message == "the process reading the results files was ended by SIGKILL (" +
                              std::string(::strsignal(SIGKILL)) + ")");
  // The peak resident memory counts what the child touched, above what it held at its start.
  constexpr std::size_t kTouchedMiB = 64;
  const detail::Contained idle = detail::run_contained([] { return 0; });
  const detail::Contained touching = detail::run_contained([] {
    std::vector<char> block(kTouchedMiB << 20);
    std::memset(block.data(), 1, block.size());
    return block[block.size() / 2] == 1 ? 0 : 1;
  });
  CHECK(touching.code == 0);
  CHECK(touching.peak_rss_kib >= static_cast<long>(kTouchedMiB << 10));
  CHECK(idle.peak_rss_kib < static_cast<long>(kTouchedMiB << 10));
}
