#pragma once
// The version of the model's results: raise it whenever a change alters what any law, the
// integrator, the sample generation or a lab test computes, so that stored runs and cached
// samples of the old model are not taken for the new one. Run keys and the sample cache key
// include it with the build flavour (tests/engine/model_version_test.cpp fails when a law's
// output changes and the version does not).
#include <string>

namespace dem {

// 2026.12.3: the crack initiation stress is interpolated to the step of the first bond failure
// (engine/lab/curve_landmarks.hpp), not read at the next curve record; the laws are those of
// 2026.12.2.
inline constexpr const char* kModelVersion = "2026.12.3";

// "2026.12.3 native": what run keys hold.
std::string results_version();

}  // namespace dem
