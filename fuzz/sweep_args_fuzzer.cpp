// The sweep-dimension parser (`study sweep name=v1,v2,...`) on arbitrary text, one argument per line.
#include <string>
#include <vector>

#include "common/errors.hpp"
#include "fuzz/fuzz_target.hpp"
#include "study/campaign.hpp"

DEM_FUZZ_TARGET(sweep_args) {
  std::vector<std::string> args;
  std::string line;
  for (char c : dem::fuzz::text(data, size)) {
    if (c == '\n') {
      args.push_back(line);
      line.clear();
    } else {
      line += c;
    }
  }
  args.push_back(line);
  try {
    (void)dem::study::parse_dimensions(args);
  } catch (const dem::InputError&) {
  }
  return 0;
}
