#pragma once
// The number of cores this process may run on.

namespace humanfit {

// The process's CPU affinity, which Slurm, taskset and container cpusets restrict
// (std::thread::hardware_concurrency counts the whole machine's); at least 1.
int availableCores();

}  // namespace humanfit
