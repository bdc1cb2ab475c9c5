#include "errors.hpp"

#include <sstream>

namespace dem {

std::string format_number(double v, int precision) {
  std::ostringstream os;
  os.precision(precision);
  os << v;
  return os.str();
}

void require_field(bool ok, const std::string& what, const std::string& field, double value,
                   const std::string& allowed) {
  if (!ok) throw InputError(what + " '" + field + "' = " + format_number(value) + ": allowed " + allowed);
}

}  // namespace dem
