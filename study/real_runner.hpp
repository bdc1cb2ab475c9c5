#pragma once
// The backend of the `study` executable: dem::lab::run_direct_shear and the engine's own
// checks of a spec and its lab settings. The tests inject a synthetic runner instead.
#include "study/sweep.hpp"

namespace dem::study {

ShearBackend engine_backend();

}  // namespace dem::study
