// Fixed blocks of work, run on this process's threads or spread over the processes of an MPI job,
// with results returned in block order so every reduction is the same for any number of processes
// and threads.
//
// Contract
//   A job is `n` blocks. Block i is a pure function of i and the job's inputs: a Monte Carlo block
//   draws from its own random stream seeded from (seed, i) (optics/mc.h: chunk i of 16384 photons),
//   a table block is one row of nodes. Its result is a byte string (pack_doubles / unpack_doubles for
//   arrays of doubles, bit-exact).
//   BlockExecutor::run(n, threads, fn, progress) calls fn(i) once for each i in [0, n), on some process
//   and thread, and returns all n results in block order on EVERY process. Callers reduce them in that
//   order, so a result never depends on how many processes or threads computed it (bit-identical).
//   `threads` is the number of threads per process (0 = all cores). `progress` (may be null) is
//   advanced by weight(i) (default 1) for each finished block; only the lead process draws it.
//   run() is collective: every process of the job calls it with the same n, in the same order.
//   on_lead(fn): fn runs on the lead process only (rank 0: it reads shared inputs, writes the outputs and
//   prints); its result is returned on every process, and an Error it throws is thrown on every process.
//   Also collective.
//   LocalExecutor: this process alone (parallel_for). process_executor() is the executor the commands
//   use: the local one unless an MPI run installed its own (sdk/mpi, `appfab ... --mpi`); the pointer
//   given to set_process_executor must outlive its use (nullptr restores the local one).
//   Errors: an Error (or other exception) from a block stops the job; run() then throws on every
//   process the Error of the lowest-numbered failing process (its ErrorCode and message; any other
//   exception becomes kInternal with its what()).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "appfab/core/progress.h"

namespace appfab {

using BlockFn = std::function<std::string(std::size_t block)>;
using BlockWeight = std::function<std::uint64_t(std::size_t block)>;

class BlockExecutor {
 public:
  virtual ~BlockExecutor() = default;
  virtual std::vector<std::string> run(std::size_t n, int threads, const BlockFn& fn, Progress* progress,
                                       const BlockWeight& weight = {}) const = 0;
  virtual std::string on_lead(const std::function<std::string()>& fn) const = 0;
  virtual int rank() const = 0;   // this process, 0 = lead
  virtual int ranks() const = 0;  // processes in the job
  bool is_lead() const { return rank() == 0; }
};

class LocalExecutor final : public BlockExecutor {
 public:
  std::vector<std::string> run(std::size_t n, int threads, const BlockFn& fn, Progress* progress,
                               const BlockWeight& weight = {}) const override;
  std::string on_lead(const std::function<std::string()>& fn) const override { return fn(); }
  int rank() const override { return 0; }
  int ranks() const override { return 1; }
};

const BlockExecutor& local_executor();
const BlockExecutor& process_executor();
void set_process_executor(const BlockExecutor* executor);

// Bit-exact byte strings of doubles (the host's representation: every process of a job is the same build).
std::string pack_doubles(const std::vector<double>& values);
std::vector<double> unpack_doubles(const std::string& bytes);

// Test-only fault hook (docs/mpi.md): when $APPFAB_TEST_ABORT_AFTER_BLOCKS = k is set (and
// $APPFAB_TEST_ABORT_RANK is unset or equals `rank`), the process writes one line on stderr and dies
// (std::abort) once it has finished k blocks (counted over the process's life), as a crashed node
// would. The executors call it after each block.
void test_abort_hook(int rank);

}  // namespace appfab
