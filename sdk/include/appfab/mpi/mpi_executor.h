// The MPI block executor: the fixed blocks of core/blocks.h spread over the processes of an MPI job
// (Open MPI; optional build component, docs/mpi.md).
//
// Contract
//   MpiSession: initialises MPI (MPI_THREAD_FUNNELED: only the calling thread talks to MPI; the blocks
//   of a process run on its own threads) once per process and finalises it when destroyed. Started
//   without mpirun/srun it is a job of one process (an MPI singleton).
//   MpiExecutor(session): BlockExecutor over MPI_COMM_WORLD. run(n, threads, fn, ...) gives block i to
//   rank i mod ranks (a fixed assignment: the blocks of one job cost about the same), computes its
//   blocks on `threads` threads, then every rank receives every result (MPI_Allgatherv) in block
//   order, so reductions are bit-identical to the one-process run. Progress: the lead draws its own
//   blocks as they finish and the others' when they arrive; the other ranks never draw.
//   on_lead(fn): fn on rank 0, its result (or its Error) broadcast (MPI_Bcast) to all.
//   Failures: an Error in a block of any rank is thrown on every rank (the lowest failing rank's code
//   and message, prefixed "rank R: "), so all ranks leave together and the lead writes no output. A
//   process that dies (signal, abort, a lost node) is not an Error: MPI's default handler and
//   mpirun/srun end the whole job with a non-zero status and a message naming the rank.
//   Errors: Error(kUnsupported) when MPI cannot be initialised; MPI's own failures abort the job.
#pragma once

#include <memory>

#include "appfab/core/blocks.h"

namespace appfab::mpi {

class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int ranks() const { return ranks_; }

 private:
  int rank_ = 0, ranks_ = 1;
  bool finalize_ = false;
};

class MpiExecutor final : public BlockExecutor {
 public:
  explicit MpiExecutor(const MpiSession& session) : rank_(session.rank()), ranks_(session.ranks()) {}
  std::vector<std::string> run(std::size_t n, int threads, const BlockFn& fn, Progress* progress,
                               const BlockWeight& weight = {}) const override;
  std::string on_lead(const std::function<std::string()>& fn) const override;
  int rank() const override { return rank_; }
  int ranks() const override { return ranks_; }

 private:
  int rank_, ranks_;
};

}  // namespace appfab::mpi
