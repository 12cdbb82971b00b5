// Fixed blocks of work on this process (blocks.h); the MPI executor lives in sdk/mpi.
#include "appfab/core/blocks.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "appfab/core/error.h"
#include "appfab/core/parallel.h"

namespace appfab {
namespace {
std::atomic<const BlockExecutor*> g_process_executor{nullptr};
std::atomic<std::uint64_t> g_hook_blocks{0};
}  // namespace

std::vector<std::string> LocalExecutor::run(std::size_t n, int threads, const BlockFn& fn, Progress* progress,
                                            const BlockWeight& weight) const {
  std::vector<std::string> results(n);
  const int t = threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()));
  parallel_for(n, t, [&](std::size_t i) {
    results[i] = fn(i);
    if (progress) progress->advance(weight ? weight(i) : 1);
    test_abort_hook(process_executor().rank());
  });
  return results;
}

const BlockExecutor& local_executor() {
  static const LocalExecutor executor;
  return executor;
}

const BlockExecutor& process_executor() {
  const BlockExecutor* e = g_process_executor.load();
  return e ? *e : local_executor();
}

void set_process_executor(const BlockExecutor* executor) { g_process_executor.store(executor); }

std::string pack_doubles(const std::vector<double>& values) {
  std::string bytes(values.size() * sizeof(double), '\0');
  if (!values.empty()) std::memcpy(bytes.data(), values.data(), bytes.size());
  return bytes;
}

std::vector<double> unpack_doubles(const std::string& bytes) {
  if (bytes.size() % sizeof(double) != 0)
    throw Error(ErrorCode::kInternal, "unpack_doubles: " + std::to_string(bytes.size()) +
                                          " bytes is not a whole number of doubles");
  std::vector<double> values(bytes.size() / sizeof(double));
  if (!values.empty()) std::memcpy(values.data(), bytes.data(), bytes.size());
  return values;
}

void test_abort_hook(int rank) {
  const std::uint64_t blocks_done = ++g_hook_blocks;
  static const char* after = std::getenv("APPFAB_TEST_ABORT_AFTER_BLOCKS");
  if (!after || !*after) return;
  static const char* only_rank = std::getenv("APPFAB_TEST_ABORT_RANK");
  if (only_rank && *only_rank && std::strtol(only_rank, nullptr, 10) != rank) return;
  if (blocks_done != std::strtoull(after, nullptr, 10)) return;
  std::fprintf(stderr,
               "appfab: APPFAB_TEST_ABORT_AFTER_BLOCKS=%s: process of rank %d dies after %llu blocks\n",
               after, rank, static_cast<unsigned long long>(blocks_done));
  std::fflush(stderr);
  std::abort();
}

}  // namespace appfab
