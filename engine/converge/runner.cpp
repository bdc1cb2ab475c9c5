#include "converge/runner.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include <time.h>

#include "core/errors.hpp"
#include "lab/macro_tests.hpp"
#include "lab/sample.hpp"

namespace dem::converge {

namespace {

std::string num(double v) { return format_number(v); }

lab::SizeDistribution sizes_of(const BaseSpec& b) {
  lab::SizeDistribution s;
  s.d_mean = b.d_mean;
  s.size_ratio = b.size_ratio;
  return s;
}

// The sample a lab test makes (same fields as the lab's own sample spec), so that it can be
// generated into the cache before the timed run.
lab::SampleSpec sample_of(const RunConfig& c) {
  const BaseSpec& b = c.spec;
  lab::SampleSpec s;
  s.sizes = sizes_of(b);
  s.density = b.params.density;
  s.thickness = b.params.thickness;
  s.seed = c.seed;
  switch (b.scene) {
    case Scene::ucs:
      s.width = b.width;
      s.height = b.height;
      s.void_ratio = 0.20;
      break;
    case Scene::brazilian: {
      const double side = b.diameter + 4.0 * s.sizes.d_max();  // the lab's margin: 2 d_max on each side
      s.width = s.height = side;
      s.void_ratio = 0.20;
      break;
    }
    case Scene::shear:
      s.width = b.shear.width;
      s.height = b.shear.height;
      s.void_ratio = b.shear.void_ratio;
      break;
  }
  return s;
}

double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

std::size_t files_in(const std::string& dir) {
  std::error_code ec;
  if (dir.empty() || !std::filesystem::is_directory(dir, ec)) return 0;
  std::size_t n = 0;
  for (auto it = std::filesystem::directory_iterator(dir, ec); it != std::filesystem::directory_iterator(); ++it) ++n;
  return n;
}

}  // namespace

double BaseSpec::smaller_side() const {
  switch (scene) {
    case Scene::ucs: return std::min(width, height);
    case Scene::brazilian: return diameter;
    case Scene::shear: return std::min(shear.width, shear.height);
  }
  return 0;
}

double BaseSpec::gauge() const {
  switch (scene) {
    case Scene::ucs: return height;
    case Scene::brazilian: return diameter;
    case Scene::shear: return shear.height;
  }
  return 1;
}

nlohmann::json BaseSpec::to_json() const {
  const lab::LabSettings& s = settings;
  nlohmann::json j = {{"scene", converge::to_string(scene)},
                      {"params", lab::to_json(params)},
                      {"settings",
                       {{"dt_factor", s.dt_factor},
                        {"local_damping", s.local_damping},
                        {"loading_speed", s.loading_speed},
                        {"stop_fraction", s.stop_fraction},
                        {"bond_gap", s.bond_gap},
                        {"max_strain", s.max_strain},
                        {"record_every", s.record_every}}},
                      {"d_mean", d_mean},
                      {"size_ratio", size_ratio}};
  switch (scene) {
    case Scene::ucs: j["specimen"] = {{"width", width}, {"height", height}}; break;
    case Scene::brazilian: j["specimen"] = {{"diameter", diameter}}; break;
    case Scene::shear:
      j["specimen"] = {{"width", shear.width},
                       {"height", shear.height},
                       {"void_ratio", shear.void_ratio},
                       {"alpha", shear.alpha},
                       {"normal_stress", shear.normal_stress},
                       {"joint_count", shear.joint_count},
                       {"joint_inclination_deg", shear.joint_inclination_deg},
                       {"shear_sense", shear.shear_sense},
                       {"joint_length", shear.joint_length},
                       {"continuity", shear.continuity},
                       {"joint_thickness_dmin", shear.joint_thickness_dmin},
                       {"axis_band", shear.axis_band},
                       {"residual_window", shear.residual_window},
                       {"residual_tolerance", shear.residual_tolerance}};
      break;
  }
  return j;
}

BaseSpec default_base(Scene scene) {
  BaseSpec b;
  b.scene = scene;
  b.settings.threads = 1;
  // The paper's box scaled by ~0.27 (about 2000 particles at d_mean = 1 mm).
  b.shear.width = 0.06;
  b.shear.height = 0.036;
  b.shear.joint_length = 0.0082;
  b.shear.residual_window = 0.0011;
  return b;
}

nlohmann::json RunConfig::to_json() const {
  return {{"knob", converge::to_string(knob)}, {"value", value}, {"seed", seed}, {"spec", spec.to_json()}};
}

RunConfig apply_knob(const BaseSpec& base, Knob knob, double value, std::uint64_t seed) {
  RunConfig c;
  c.spec = base;
  c.knob = knob;
  c.value = value;
  c.seed = seed;
  if (!std::isfinite(value) || (!(value > 0) && knob != Knob::damping))
    throw InputError("--values: " + converge::to_string(knob) + " = " + num(value) + ": allowed > 0");
  switch (knob) {
    case Knob::resolution: {
      const double d = value >= 1 ? base.smaller_side() / value : value;
      if (!(d > 0 && d <= 0.25 * base.smaller_side()))
        throw InputError("--values: resolution = " + num(value) + " gives d_mean " + num(d) +
                         " m: allowed at least 4 particles across the smaller side " + num(base.smaller_side()) + " m");
      c.spec.d_mean = d;
      break;
    }
    case Knob::dt_factor:
      if (!(value <= 1))
        throw InputError("--values: dt_factor = " + num(value) +
                         ": allowed 0 < dt_factor <= 1 (the engine refuses a step above the critical step)");
      c.spec.settings.dt_factor = value;
      break;
    case Knob::loading_rate:
      if (!(value <= 10)) throw InputError("--values: loading_rate = " + num(value) + " m/s: allowed 0 < speed <= 10");
      c.spec.settings.loading_speed = value;
      break;
    case Knob::damping:
      if (!(value >= 0 && value < 1)) throw InputError("--values: damping = " + num(value) + ": allowed 0 <= damping < 1");
      c.spec.settings.local_damping = value;
      break;
  }
  c.spec.shear.sizes = sizes_of(c.spec);
  lab::validate(c.spec.settings);
  return c;
}

RunOutput run_lab_test(const RunConfig& c) {
  const BaseSpec& b = c.spec;
  const std::string& cache = b.settings.cache_dir;
  if (!cache.empty()) lab::make_sample(sample_of(c), cache);
  const std::size_t cached_before = files_in(cache);
  const double cpu0 = process_cpu_s();
  RunOutput out;
  // What both platen tests record besides their own properties.
  auto record_platen_test = [&out](const lab::LabOutcome& r) {
    out.outcomes["peak_stress"] = r.peak_stress;
    out.outcomes["crack_init_stress"] = r.crack_init_stress;
    out.outcomes["bonds"] = static_cast<double>(r.bonds);
    out.particles = r.particles;
    out.steps = r.steps;
    out.wall_s = r.wall_s;
    std::vector<std::pair<double, double>> pts;
    for (const auto& p : r.curve) pts.emplace_back(p.strain, p.stress);
    out.series.emplace_back("stress_strain", std::move(pts));
  };
  switch (b.scene) {
    case Scene::ucs: {
      const lab::UcsResult r = lab::run_ucs(b.params, {b.width, b.height, sizes_of(b), 0.20}, b.settings, c.seed);
      out.outcomes = {{"E", r.youngs_modulus}, {"nu", r.poisson_ratio}, {"ucs", r.ucs}};
      record_platen_test(r);
      break;
    }
    case Scene::brazilian: {
      const lab::BrazilianResult r = lab::run_brazilian(b.params, {b.diameter, sizes_of(b), 0.20}, b.settings, c.seed);
      out.outcomes = {{"tensile", r.tensile_strength}, {"peak_force", r.peak_force}};
      record_platen_test(r);
      break;
    }
    case Scene::shear: {
      lab::DirectShearSpec spec = b.shear;
      spec.sizes = sizes_of(b);
      const lab::DirectShearResult r = lab::run_direct_shear(b.params, spec, b.settings, c.seed);
      out.outcomes = {{"peak_stress", r.peak_stress},         {"residual_stress", r.residual_stress},
                      {"peak_displacement", r.peak_displacement}, {"crack_init_stress", r.crack_init_stress},
                      {"cst_ratio", r.cst_ratio},             {"axis_share", r.axis_share},
                      {"failures_total", static_cast<double>(r.final_failures.total())},
                      {"bonds", static_cast<double>(r.bonds)}};
      out.particles = r.particles;
      out.steps = r.steps;
      out.wall_s = r.wall_s;
      std::vector<std::pair<double, double>> pts;
      for (const auto& p : r.curve) pts.emplace_back(p.displacement, p.shear_stress);
      out.series.emplace_back("shear_stress", std::move(pts));
      break;
    }
  }
  out.outcomes["cpu_s"] = process_cpu_s() - cpu0;
  if (!cache.empty() && files_in(cache) > cached_before) out.outcomes["sample_generated_in_run"] = 1.0;
  return out;
}

}  // namespace dem::converge
