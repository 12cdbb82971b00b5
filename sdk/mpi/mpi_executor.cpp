// The MPI block executor (mpi_executor.h).
#include "appfab/mpi/mpi_executor.h"

#include <mpi.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <string>
#include <thread>

#include "appfab/core/error.h"
#include "appfab/core/parallel.h"

namespace appfab::mpi {
namespace {

// A rank's outcome in bytes: {failed, code, message length, message} then its block results.
void put_u64(std::string& out, std::uint64_t v) { out.append(reinterpret_cast<const char*>(&v), sizeof v); }

std::uint64_t get_u64(const char*& p) {
  std::uint64_t v;
  std::memcpy(&v, p, sizeof v);
  p += sizeof v;
  return v;
}

struct Outcome {
  bool failed = false;
  ErrorCode code = ErrorCode::kInternal;
  std::string message;
};

void put_outcome(std::string& out, const Outcome& o) {
  put_u64(out, o.failed ? 1 : 0);
  put_u64(out, static_cast<std::uint64_t>(o.code));
  put_u64(out, o.message.size());
  out += o.message;
}

Outcome get_outcome(const char*& p) {
  Outcome o;
  o.failed = get_u64(p) != 0;
  o.code = static_cast<ErrorCode>(get_u64(p));
  const std::uint64_t len = get_u64(p);
  o.message.assign(p, len);
  p += len;
  return o;
}

// Runs f, turning what it throws into an Outcome.
template <typename F>
Outcome capture(F&& f) {
  Outcome o;
  try {
    f();
  } catch (const Error& e) {
    o = {true, e.code(), e.what()};
  } catch (const std::exception& e) {
    o = {true, ErrorCode::kInternal, e.what()};
  }
  return o;
}

}  // namespace

MpiSession::MpiSession(int* argc, char*** argv) {
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised) {
    int provided = 0;
    if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
      throw Error(ErrorCode::kUnsupported,
                  "--mpi: MPI_Init_thread failed (is this run started by mpirun or srun?)");
    finalize_ = true;
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks_);
}

MpiSession::~MpiSession() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (finalize_ && !finalized) MPI_Finalize();
}

std::vector<std::string> MpiExecutor::run(std::size_t n, int threads, const BlockFn& fn, Progress* progress,
                                          const BlockWeight& weight) const {
  const std::size_t ranks = static_cast<std::size_t>(ranks_), me = static_cast<std::size_t>(rank_);
  const std::size_t mine = n > me ? (n - me + ranks - 1) / ranks : 0;  // blocks me, me + ranks, ...
  std::vector<std::string> own(mine);
  const int t = threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()));
  const Outcome outcome = capture([&] {
    parallel_for(mine, t, [&](std::size_t k) {
      const std::size_t i = me + k * ranks;
      own[k] = fn(i);
      if (progress && rank_ == 0) progress->advance(weight ? weight(i) : 1);
      test_abort_hook(rank_);
    });
  });
  std::string payload;
  put_outcome(payload, outcome);
  if (!outcome.failed)
    for (const std::string& r : own) {
      put_u64(payload, r.size());
      payload += r;
    }
  if (payload.size() > std::size_t(std::numeric_limits<int>::max()))
    throw Error(ErrorCode::kUnsupported,
                "mpi: one process's results of a job exceed 2 GiB; split the job smaller");
  int size = static_cast<int>(payload.size());
  std::vector<int> sizes(ranks), offsets(ranks);
  MPI_Allgather(&size, 1, MPI_INT, sizes.data(), 1, MPI_INT, MPI_COMM_WORLD);
  std::size_t total = 0;
  for (std::size_t r = 0; r < ranks; ++r) {
    if (total > std::size_t(std::numeric_limits<int>::max()))
      throw Error(ErrorCode::kUnsupported, "mpi: the results of one job exceed 2 GiB; split the job smaller");
    offsets[r] = static_cast<int>(total);
    total += std::size_t(sizes[r]);
  }
  std::string all(total, '\0');
  MPI_Allgatherv(payload.data(), size, MPI_CHAR, all.data(), sizes.data(), offsets.data(), MPI_CHAR,
                 MPI_COMM_WORLD);
  std::vector<std::string> results(n);
  for (std::size_t r = 0; r < ranks; ++r) {
    const char* p = all.data() + offsets[r];
    const Outcome o = get_outcome(p);
    if (o.failed) throw Error(o.code, "rank " + std::to_string(r) + ": " + o.message);
    for (std::size_t i = r; i < n; i += ranks) {
      const std::uint64_t len = get_u64(p);
      results[i].assign(p, len);
      p += len;
      if (progress && rank_ == 0 && r != 0) progress->advance(weight ? weight(i) : 1);
    }
  }
  return results;
}

std::string MpiExecutor::on_lead(const std::function<std::string()>& fn) const {
  std::string result, payload;
  if (rank_ == 0) {
    const Outcome outcome = capture([&] { result = fn(); });
    put_outcome(payload, outcome);
    if (!outcome.failed) payload += result;
  }
  std::uint64_t size = payload.size();
  MPI_Bcast(&size, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  payload.resize(size);
  // MPI counts are int: broadcast in pieces of at most 1 GiB.
  for (std::uint64_t at = 0; at < size; at += (1ULL << 30)) {
    const int piece = static_cast<int>(std::min<std::uint64_t>(1ULL << 30, size - at));
    MPI_Bcast(payload.data() + at, piece, MPI_CHAR, 0, MPI_COMM_WORLD);
  }
  const char* p = payload.data();
  const Outcome o = get_outcome(p);
  if (o.failed) throw Error(o.code, o.message);
  return std::string(p, static_cast<std::size_t>(payload.data() + payload.size() - p));
}

}  // namespace appfab::mpi
