#pragma once
// The store keys runs and evaluations with the engine's stable hash (FNV-1a, 64 bit), the same
// one that keys the sample cache.
#include "core/stable_hash.hpp"

namespace dem::store {
using dem::stable_hash;
}  // namespace dem::store
