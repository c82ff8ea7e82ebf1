#pragma once

// Splits [0, n) among `num_threads` std::threads, handing out chunks of `chunk` items from an
// atomic counter (rows of an image differ in cost: sky rows are cheap). `fn(begin, end)` must only
// write to its own items, so the result does not depend on the schedule.

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace longmap::sim {

template <typename Fn>
void ParallelFor(int n, int num_threads, int chunk, Fn&& fn) {
  if (n <= 0) return;
  chunk = std::max(1, chunk);
  num_threads = std::clamp(num_threads, 1, (n + chunk - 1) / chunk);
  if (num_threads == 1) {
    fn(0, n);
    return;
  }
  std::atomic<int> next{0};
  auto worker = [&]() {
    while (true) {
      const int begin = next.fetch_add(chunk);
      if (begin >= n) return;
      fn(begin, std::min(n, begin + chunk));
    }
  };
  std::vector<std::thread> threads;
  threads.reserve(static_cast<size_t>(num_threads - 1));
  for (int i = 0; i + 1 < num_threads; ++i) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
}

}  // namespace longmap::sim
