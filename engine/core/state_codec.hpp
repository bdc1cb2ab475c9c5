#pragma once
// The exact binary form of a SimulationState (common/byte_codec.hpp): what a checkpoint holds
// of the simulation. Only a build of the same code resumes it bit for bit; the caller records
// the code identity beside it.
#include "common/byte_codec.hpp"
#include "engine/core/simulation_state.hpp"

namespace dem {

void write_state(ByteWriter& out, const SimulationState& s);
// The state written by write_state; std::runtime_error (naming the item) for a cut or foreign buffer.
SimulationState read_state(ByteReader& in);

}  // namespace dem
