#pragma once
// The unit and meaning of every outcome a lab test reports, by name: a name means the same
// quantity in every test (peak_stress is the test's stress at its peak, in Pa, whatever the
// test). Values are SI in LabResult and in the database; the catalogue also says in which unit a
// table shows them (strengths in MPa and moduli in GPa, as rock mechanics writes them), so
// `dem lab`, `study show` and reports print one way. A new outcome is added here and in its test.
#include <string>
#include <string_view>
#include <vector>

namespace dem::lab {

struct OutcomeInfo {
  std::string name;          // as in LabResult::outcomes and the database
  std::string unit;          // SI: "Pa", "N", "m", "-" (a ratio or share), "bonds", "particles"
  double display_scale = 1;  // shown as value / display_scale ...
  std::string display_unit;  // ... in this unit ("GPa", "MPa", "mm", "" for plain numbers)
  std::string description;   // one line
};

const std::vector<OutcomeInfo>& outcome_catalogue();
// The entry, or nullptr for a name the catalogue does not hold.
const OutcomeInfo* find_outcome(std::string_view name);
// "0.2514 GPa", "0.3235", "1634": the value in its display unit; an unknown name prints plainly.
std::string format_outcome(std::string_view name, double value, int significant = 4);

}  // namespace dem::lab
