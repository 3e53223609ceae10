// libFuzzer target for the results reader: any bytes given as a results file must either be
// refused with a FileError or InputError (a message, exit 2 in the CLI) or read; anything else
// (a crash, a sanitizer report, another exception, an allocation above -malloc_limit_mb, a
// hang) is a bug. A file that opens is read as `vsrobust check` reads it (every committed
// chunk of every column and every trajectory dataset) and its rows as `export` reads them.
// Seeded by scripts/fuzz.sh from a small valid file and its bit-flipped copies
// (tests/fuzz/bitflip.py).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "vsrobust/error.hpp"
#include "vsrobust/results.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path =
      "/tmp/vsrobust_fuzz_results_" + std::to_string(::getpid()) + ".h5";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) __builtin_trap();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) __builtin_trap();
  std::fclose(f);
  try {
    const vsrobust::ResultsReader r(path);
    r.verify();
    for (std::int64_t first = 0; first < r.rows(); first += 1024) r.read_rows(first, 1024);
  } catch (const vsrobust::InputError&) {
    // refused with a message: fine
  }
  return 0;
}
