#include "particle_contact.hpp"

#include <string>

#include "../errors.hpp"

namespace dem {

void validate(const ParticleContactParams& p, const char* context) {
  auto fail = [context](const char* field, const char* range, double v) {
    throw InputError(std::string(context) + " parameter '" + field + "' = " + std::to_string(v) +
                     " is out of range: allowed " + range);
  };
  if (!(p.kn > 0)) fail("k_n", "> 0 N/m", p.kn);
  if (!(p.ks > 0)) fail("k_s", "> 0 N/m", p.ks);
  if (!(p.mu >= 0)) fail("mu_p", ">= 0", p.mu);
  if (!(p.beta >= 0 && p.beta <= 2)) fail("beta_p", "0 <= beta_p <= 2", p.beta);
}

}  // namespace dem
