#pragma once
// Shipped models parsed once per process: every bot of a process (an
// experiment builds thousands) shares one copy, as the files do not change
// while it runs. One cache per model kind, keyed by where the model lies.

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "midsize/sim/result.hpp"

namespace midsize::agents::detail {

/// The model of kind T at `key`: loaded by `load` (a Result<U> of something
/// a shared_ptr<const T> takes) the first time, shared after that; a failed
/// load is not kept, and is tried again next time.
template <typename T, typename Load>
Result<std::shared_ptr<const T>> shipped_once(const std::string& key, Load&& load) {
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const T>> loaded;
  const std::lock_guard<std::mutex> lock(mutex);
  if (auto it = loaded.find(key); it != loaded.end()) return it->second;
  auto model = load();
  if (!model) return model.error();
  std::shared_ptr<const T> shared = [&] {
    if constexpr (requires { std::shared_ptr<const T>(std::move(*model)); })
      return std::shared_ptr<const T>(std::move(*model));
    else
      return std::make_shared<const T>(std::move(*model));
  }();
  loaded.emplace(key, shared);
  return shared;
}

}  // namespace midsize::agents::detail
