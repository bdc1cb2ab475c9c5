#pragma once
// One entry point per fuzz target: libFuzzer's LLVMFuzzerTestOneInput in the fuzzing build
// (cmake --preset fuzz, clang), or a named function that the corpus replay test calls on every
// committed input (tests/fuzz/, every build). The rule each target checks: whatever the bytes,
// the parser either accepts them or throws dem::InputError (a message naming the field); any
// other exception, a crash or a sanitizer report is a defect.
#include <cstddef>
#include <cstdint>
#include <string_view>

#ifdef DEM_LIBFUZZER
#define DEM_FUZZ_TARGET(name) extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
#else
#define DEM_FUZZ_TARGET(name) int fuzz_##name(const std::uint8_t* data, std::size_t size)
#endif

namespace dem::fuzz {
inline std::string_view text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}
}  // namespace dem::fuzz
