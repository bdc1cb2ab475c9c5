#pragma once
// The two kinds of failure a user can meet: bad input, and a run that went wrong.
#include <stdexcept>
#include <string>

namespace dem {

// A value in a scene, campaign or spec that is missing, unknown or out of range.
// The message names the field and the allowed range.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A run that cannot continue: time step above critical, NaN, energy blow-up.
// The message says where (particle, position) and when (step, time).
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A number as it appears in messages (6 significant digits by default).
std::string format_number(double v, int precision = 6);

// Throws InputError "<what> '<field>' = <value>: allowed <allowed>" unless ok.
void require_field(bool ok, const std::string& what, const std::string& field, double value,
                   const std::string& allowed);

}  // namespace dem
