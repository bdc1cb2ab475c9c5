// The campaign file parser (study/campaign.cpp) on arbitrary bytes.
#include "common/errors.hpp"
#include "common/json_file.hpp"
#include "fuzz/fuzz_target.hpp"
#include "study/campaign.hpp"

DEM_FUZZ_TARGET(campaign) {
  try {
    (void)dem::study::parse_campaign(dem::parse_json_strict(dem::fuzz::text(data, size), "campaign"), "campaign");
  } catch (const dem::InputError&) {
  }
  return 0;
}
