#pragma once
/// The project's assertion: a broken invariant stops the program with the
/// condition, file and line, in every build type — Release and the sanitizer
/// build (which defines NDEBUG) included, as Box2D's B2_ENABLE_ASSERT keeps
/// its checks. For invariants only: bad input gets an error, never an assert.

#include <cstdio>
#include <cstdlib>

namespace midsize::detail {

[[noreturn]] inline void assertion_failed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: midsize invariant broken: %s\n", file, line, condition);
  std::abort();
}

}  // namespace midsize::detail

#define MIDSIZE_ASSERT(condition)                                             \
  do {                                                                        \
    if (!(condition)) ::midsize::detail::assertion_failed(#condition, __FILE__, __LINE__); \
  } while (false)
