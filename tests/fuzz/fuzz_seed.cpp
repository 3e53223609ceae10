// The results fuzzer's seed: the sweep of an experiment file written to a results file in blocks
// of 4 trials, as `vsrobust run EXPERIMENT -o OUT --block 4` writes it, from the fuzz build's own
// objects (scripts/fuzz.sh; the fuzz build has no command line).
#include <exception>
#include <iostream>

#include "vsrobust/experiment.hpp"
#include "vsrobust/sweep.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: vsrobust_fuzz_seed EXPERIMENT.json OUT.h5\n";
    return 2;
  }
  try {
    const vsrobust::Experiment e = vsrobust::load_experiment_file(argv[1]);
    vsrobust::RunOptions o;
    o.output = argv[2];
    o.force = true;
    o.block = 4;
    vsrobust::run_sweep(e, o);
  } catch (const std::exception& x) {
    std::cerr << "vsrobust_fuzz_seed: " << x.what() << "\n";
    return 1;
  }
  return 0;
}
