#pragma once
// Episodes on several threads: each index writes only its own results, so
// what comes out does not depend on the number of threads.

#include <algorithm>
#include <atomic>
#include <functional>
#include <thread>
#include <vector>

namespace midsize::experiments::detail {

/// Runs `work(k)` for k = 0 … count − 1 on `jobs` threads.
inline void for_each_index(int count, int jobs, const std::function<void(int)>& work) {
  std::atomic<int> next{0};
  auto loop = [&] {
    for (int k; (k = next.fetch_add(1)) < count;) work(k);
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < std::clamp(jobs, 1, count); ++j) threads.emplace_back(loop);
  loop();
  for (std::thread& th : threads) th.join();
}

}  // namespace midsize::experiments::detail
