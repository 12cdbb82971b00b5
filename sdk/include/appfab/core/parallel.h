// Thread helpers shared by the modules (header-only).
//   - run_on_threads(requested, worker): runs the same worker on `requested` threads (0: all cores,
//     at most 64); the calling thread is one of them. Workers pull their items from a shared atomic
//     counter of their own, so results never depend on the thread count.
//   - parallel_for(n, threads, f): f(i) for i in [0, n) on up to `threads` threads (≤ 0 means 1, never
//     more than n) with dynamic scheduling, so uneven items balance. Each index must write only its own
//     outputs. The first exception thrown by any f(i) stops handing out indices and is rethrown in the
//     caller after every thread has joined.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace appfab {

template <typename Worker>
void run_on_threads(int requested, Worker&& worker) {
  int threads = requested > 0 ? requested : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, 64);
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back([&worker] { worker(); });
  worker();
  for (auto& th : pool) th.join();
}

template <typename F>
void parallel_for(std::size_t n, int threads, F&& f) {
  const std::size_t t =
      std::clamp<std::size_t>(static_cast<std::size_t>(std::max(threads, 1)), 1, std::max<std::size_t>(n, 1));
  if (t <= 1) {
    for (std::size_t i = 0; i < n; ++i) f(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  run_on_threads(static_cast<int>(std::min<std::size_t>(t, 64)), [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < n;) {
      try {
        f(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next.store(n);  // stop handing out work
      }
    }
  });
  if (error) std::rethrow_exception(error);
}

}  // namespace appfab
