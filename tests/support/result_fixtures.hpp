#pragma once
// Results in tests: the value of a midsize::Result, or a test failure that
// carries the Result's error, so a test reads as it did with plain pointers.

#include <gtest/gtest.h>

#include <memory>
#include <utility>

#include "midsize/sim/result.hpp"

namespace midsize::test {

/// The created object, or nullptr after failing the test with the reason.
template <typename T>
std::unique_ptr<T> created_or_fail(Result<std::unique_ptr<T>> r) {
  if (!r) {
    ADD_FAILURE() << r.error().message();
    return nullptr;
  }
  return std::move(*r);
}

}  // namespace midsize::test
