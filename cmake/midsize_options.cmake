# Compile options shared by every midsize target.
add_library(midsize_options INTERFACE)
add_library(midsize::options ALIAS midsize_options)
target_compile_options(midsize_options INTERFACE
  -Wall -Wextra -Wpedantic
  # No fused multiply-add contraction: the golden world hash must be the same
  # in Debug, Release and sanitizer builds.
  -ffp-contract=off)
if(MIDSIZE_SANITIZE)
  target_compile_options(midsize_options INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
    # GCC's flow analysis misreads the sanitizers' checks (std::regex, std::function
    # moves at -O1): noise that buries the real warnings
    -Wno-maybe-uninitialized)
  target_link_options(midsize_options INTERFACE -fsanitize=address,undefined)
endif()
if(MIDSIZE_FUZZ)
  # coverage instrumentation for libFuzzer in every library the targets link
  target_compile_options(midsize_options INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  target_link_options(midsize_options INTERFACE -fsanitize=address,undefined)
endif()
