// The model version guards stored runs and cached samples: a change to what a law, the
// integrator, the sample generator or the bonding rule computes must come with a new
// kModelVersion. This test holds a fingerprint of those computations for each version; when
// the fingerprint changes and the version does not, it fails and says what to do.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <string>

#include <fmt/format.h>

#include "common/stable_hash.hpp"
#include "engine/core/laws/bond.hpp"
#include "engine/core/model_version.hpp"
#include "engine/lab/rock_scene.hpp"
#include "engine/lab/sample.hpp"

using namespace dem;

namespace {

// Nine significant digits: far above the last-bit noise of a different instruction order,
// far below any change of the model.
void put(std::string& out, double v) { out += fmt::format("{:.9g};", v); }

// The bond law on a grid of pairs, gaps, options and loads.
std::string bond_law_trace() {
  std::string out;
  for (int thickness = 0; thickness < 2; ++thickness)
    for (int envelope = 0; envelope < 2; ++envelope)
      for (double alpha : {0.0, 0.1, 0.2}) {
        BondParams p;
        p.thickness_rule = static_cast<BondThickness>(thickness);
        p.envelope = static_cast<BondEnvelope>(envelope);
        p.alpha = alpha;
        for (double g0 : {0.0, 2e-5}) {
          const BondConstants c = make_bond_constants(0.5e-3, 0.75e-3, g0, 1.0, p);
          for (double v : {c.thickness, c.kn, c.ks, c.km, c.r_cb, c.r_tb, c.shear_scale, c.rolling_scale}) put(out, v);
          for (double fn = -c.r_tb; fn <= c.r_cb; fn += 0.125 * (c.r_cb + c.r_tb))
            for (double fs : {0.0, 0.3 * c.shear_scale, 0.9 * c.shear_scale})
              out += std::to_string(static_cast<int>(classify_failure(fn, fs, 0.2 * c.rolling_scale, c, p.envelope)));
          const PostFailureLimits lim = post_failure_limits(c, p);
          put(out, lim.normal_force), put(out, lim.shear_cap), put(out, lim.moment_cap);
        }
      }
  return out;
}

// A small sample of the default packing, bonded by the default rule, shaken for 2000 steps.
std::string bonded_sample_trace(int threads) {
  lab::Packing packing;
  const lab::Sample sample = lab::make_sample(lab::sample_spec(0.012, 0.012, packing, 2700.0, 7));
  Particles p = sample.particles;
  for (std::size_t k = 0; k < p.size(); ++k) {
    p.vx[k] = 3.0 * std::sin(1.7 * static_cast<double>(k));
    p.vy[k] = 3.0 * std::cos(2.3 * static_cast<double>(k));
  }
  const lab::MicroParams micro;
  auto sim = lab::make_rock_simulation(p, micro, lab::RockSpecimen{.alpha = 0.0, .thickness = 1.0, .threads = threads}, lab::LabSettings{});
  std::string out = fmt::format("n={};bonds={};", p.size(), sim->bond_count());
  sim->advance(2000);
  const Particles& q = sim->particles();
  for (std::size_t k = 0; k < q.size(); ++k) put(out, q.x[k]), put(out, q.y[k]);
  out += fmt::format("failures={};", sim->failures().size());
  for (const BondFailure& f : sim->failures()) out += std::to_string(static_cast<int>(f.type));
  return out;
}

// One entry per model version: add the new fingerprint when you raise kModelVersion.
const std::map<std::string, std::string> kFingerprints = {
    {"2026.12.2", "610be5da224c224a"},
    {"2026.12.3", "610be5da224c224a"},  // a lab measurement changed (crack initiation), not the laws
};

}  // namespace

TEST_CASE("the model version changes whenever the model's output does", "[model_version]") {
  const std::string fingerprint = stable_hash(bond_law_trace() + "|" + bonded_sample_trace(1));
  INFO("model version " << kModelVersion << ", fingerprint " << fingerprint
                        << ": if you changed what the model computes, raise kModelVersion "
                           "(engine/core/model_version.hpp) and add this fingerprint for it here");
  REQUIRE(kFingerprints.count(kModelVersion) == 1);
  CHECK(kFingerprints.at(kModelVersion) == fingerprint);
}

TEST_CASE("the fingerprint's trace is the same on one and two threads", "[model_version]") {
  // Otherwise the guard would fail on a machine with another core count.
  const std::string one = bonded_sample_trace(1);
  CHECK(one == bonded_sample_trace(2));
  // The shaking breaks bonds, so that the trace covers the failure criterion too.
  CHECK(one.find("failures=0;") == std::string::npos);
}
