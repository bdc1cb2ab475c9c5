#pragma once
// Shared helpers of the study tests: a scratch directory, a small campaign file, and a fake
// direct shear runner that synthesises a plausible test (elastic rise, peak, drop to a residual,
// bond failures by type with positions) from the plan, counting its calls and keeping what it
// returned so tests compare the database against it.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <numbers>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

#include "engine/lab/direct_shear.hpp"
#include "plot/canvas.hpp"
#include "store/results_db.hpp"
#include "study/cli.hpp"
#include "study/sweep.hpp"
#include "support/temp_dir.hpp"

namespace study_test {

struct TempDir : dem::testing::TempDir {
  TempDir() : dem::testing::TempDir("dem_study_test") {}
};

inline std::string write_file(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

inline std::string shipped_campaign() { return std::string(DEM_SOURCE_DIR) + "/campaigns/echelon-alpha.json"; }

// A quick campaign with Table 1 parameters inline, so no test depends on results/calibrated.json.
inline nlohmann::json small_campaign_json() {
  return nlohmann::json::parse(R"({
    "name": "test-alpha",
    "test": "direct_shear",
    "spec": {"width": 0.219, "height": 0.131, "normal_stress": 0.1e6, "joint_count": 3, "joint_length": 0.03,
             "continuity": 0.6, "joint_inclination_deg": 45, "residual_window": 0.004},
    "lab": {"max_strain": 0.05, "record_every": 200},
    "parameters": {},
    "alpha": [0, 5, 10, 20],
    "seeds": [1, 2, 3],
    "scales": {"quick": {"width": 0.06, "height": 0.036, "joint_length": 0.0082, "residual_window": 0.0011},
               "paper": {"width": 0.219, "height": 0.131}},
    "default_scale": "quick"
  })");
}

inline std::string write_campaign(const TempDir& dir, const nlohmann::json& j = small_campaign_json(),
                                  const std::string& name = "campaign.json") {
  return write_file(dir.file(name), j.dump(2));
}

class FakeShear {
 public:
  int points = 60;
  std::set<std::string> fail_keys;                       // runs that throw
  std::function<void(const dem::study::RunPlan&, const dem::lab::ShearPoint&)> on_point;  // after each progress call
  std::function<void(const dem::study::RunPlan&)> on_start;
  // With a field folder: also real end-of-test pictures (end_breakages.png, end_force_chains.png),
  // 300 x 200, filled with a grey whose level is 10 x alpha, so a montage shows which is which.
  bool end_pictures = false;

  // As the registry's direct shear test: the DirectShearResult turned into a LabResult by the
  // same function (dem::lab::to_lab_result).
  dem::study::LabRunner runner() {
    return [this](const dem::study::RunPlan& p, const dem::lab::RunContext& context) {
      return dem::lab::to_lab_result(run(p, context));
    };
  }
  dem::study::LabBackend backend() { return {runner(), "fake"}; }

  int calls() const { return calls_.load(); }
  dem::lab::DirectShearResult result(const std::string& key) const {
    std::lock_guard lock(mutex_);
    return results_.at(key);
  }
  std::map<std::string, dem::lab::DirectShearResult> results() const {
    std::lock_guard lock(mutex_);
    return results_;
  }
  std::vector<int> threads_seen() const {
    std::lock_guard lock(mutex_);
    return threads_;
  }

  // The synthetic test: peak and crack initiation fall with alpha, residual follows the normal
  // stress, failures begin at crack initiation and rise sharply towards the peak; the CST share
  // grows with alpha.
  dem::lab::DirectShearResult run(const dem::study::RunPlan& plan, const dem::lab::RunContext& context) {
    ++calls_;
    {
      std::lock_guard lock(mutex_);
      threads_.push_back(context.threads);
    }
    if (on_start) on_start(plan);
    if (fail_keys.count(plan.run_key)) throw std::runtime_error("synthetic failure of run " + plan.run_key);
    struct {
      double alpha, normal_stress, width, height, void_ratio, d_mean;
    } spec;
    const auto& js = plan.setup.spec;
    spec = {js.at("alpha").get<double>() / 100.0, js.at("normal_stress").get<double>(), js.at("width").get<double>(),
            js.at("height").get<double>(), js.at("void_ratio").get<double>(), js.at("d_mean").get<double>()};
    const double a = spec.alpha, ac = plan.micro.contact.bond.alpha_critical;
    const double w = (1 - a / ac) * (1 - a / ac);
    const double seed_factor = 1 + 0.03 * (static_cast<double>(plan.seed % 7) - 3) / 3;
    const double peak = (0.6e6 * w + 0.9 * spec.normal_stress) * seed_factor;
    const double crack = peak * (0.45 + 0.1 * w);
    const double residual = 0.3 * peak + 0.5 * spec.normal_stress;
    const double u_max = plan.setup.lab.max_strain * spec.width, u_peak = 0.35 * u_max;
    const double u_crack = u_peak * std::asin(crack / peak) * 2 / std::numbers::pi;
    const auto n_failures = static_cast<std::int64_t>(150 * (1 + 2 * a) + 10 * static_cast<double>(plan.seed));
    const double share_cst = 0.15 + 0.8 * a, share_tensile = 0.1, share_comp = 0.02;

    dem::lab::DirectShearResult r;
    std::mt19937_64 rng(plan.seed * 1000003ULL + static_cast<std::uint64_t>(std::llround(plan.alpha_percent * 100)));
    std::uniform_real_distribution<double> ux(0, spec.width), uy(-0.1, 0.1);
    dem::lab::FailureCounts prev;
    std::int32_t id = 0;
    for (int i = 0; i < points; ++i) {
      dem::lab::ShearPoint p;
      p.displacement = u_max * (i + 1) / points;
      const double u = p.displacement;
      p.shear_stress = u < u_peak ? peak * std::sin(std::numbers::pi / 2 * u / u_peak)
                                  : residual + (peak - residual) * std::exp(-(u - u_peak) / (0.15 * u_max));
      p.normal_stress = spec.normal_stress * (1 + 0.01 * std::sin(7.0 * i));
      p.dilation = 1e-5 * std::max(0.0, u - u_crack) / u_max;
      double t = (u - u_crack) / (1.5 * (u_peak - u_crack));
      t = std::clamp(t, 0.0, 1.0);
      const double total = static_cast<double>(n_failures) * t * t * (3 - 2 * t);  // cumulative: never falls
      p.failures.cst = static_cast<std::int64_t>(std::floor(total * share_cst));
      p.failures.tensile = static_cast<std::int64_t>(std::floor(total * share_tensile));
      p.failures.compressive = static_cast<std::int64_t>(std::floor(total * share_comp));
      p.failures.tst = static_cast<std::int64_t>(std::floor(total * (1 - share_cst - share_tensile - share_comp)));
      const std::pair<std::int64_t, dem::BondFailureType> grow[] = {
          {p.failures.tensile - prev.tensile, dem::BondFailureType::tensile},
          {p.failures.compressive - prev.compressive, dem::BondFailureType::compressive},
          {p.failures.tst - prev.tst, dem::BondFailureType::tst},
          {p.failures.cst - prev.cst, dem::BondFailureType::cst}};
      for (const auto& [n, type] : grow)
        for (std::int64_t k = 0; k < n; ++k) {
          dem::BondFailure f;
          f.step = static_cast<std::int64_t>(i + 1) * plan.setup.lab.record_every;
          f.time = u / plan.setup.lab.loading_speed;
          f.x = ux(rng);
          f.y = spec.height * (0.5 + uy(rng));
          f.id_i = id++;
          f.id_j = id++;
          f.type = type;
          f.f = 0.5;
          f.fn = type == dem::BondFailureType::cst ? 10.0 : -10.0;
          f.fs = 5.0;
          f.m = 1e-4;
          r.failures.push_back(f);
          r.failure_displacement.push_back(u);
        }
      if (prev.total() == 0 && p.failures.total() > 0) r.crack_init_stress = p.shear_stress;
      prev = p.failures;
      if (p.shear_stress > r.peak_stress) {
        r.peak_stress = p.shear_stress;
        r.peak_displacement = u;
      }
      r.curve.push_back(p);
      if (context.progress) context.progress({p.displacement, p.shear_stress, p.failures.total()});
      if (on_point) on_point(plan, p);
    }
    r.residual_stress = r.curve.back().shear_stress;
    r.final_failures = prev;
    r.bridges.cst_axis_share = 0.2 + 0.5 * a;
    r.particles = std::llround(spec.width * spec.height / (1 + spec.void_ratio) /
                               (std::numbers::pi * spec.d_mean * spec.d_mean / 4));
    r.bonds = 2 * r.particles;
    r.steps = static_cast<std::int64_t>(points) * plan.setup.lab.record_every;
    if (!plan.field_dir.empty()) {
      for (const char* name : {"bond_breakage.png", "force_chains.png", "final.vtk"}) {
        const std::string path = (std::filesystem::path(plan.field_dir) / name).string();
        std::ofstream(path) << "fake field picture";
        r.artifacts.push_back(path);
      }
      if (end_pictures)
        for (const char* name : {"end_breakages.png", "end_force_chains.png"}) {
          const std::string path = (std::filesystem::path(plan.field_dir) / name).string();
          const double level = 10 * plan.alpha_percent / 255.0;
          dem::plot::write_image(300, 200, dem::plot::ImageFormat::png, path, [&](cairo_t* cr) {
            cairo_set_source_rgb(cr, level, level, level);
            cairo_paint(cr);
          });
          r.artifacts.push_back(path);
        }
    }
    std::lock_guard lock(mutex_);
    results_[plan.run_key] = r;
    return r;
  }

 private:
  std::atomic<int> calls_{0};
  mutable std::mutex mutex_;
  std::map<std::string, dem::lab::DirectShearResult> results_;
  std::vector<int> threads_;
};

struct CliRun {
  int code = 0;
  std::string out, err;
};

inline CliRun cli(const std::vector<std::string>& args, const dem::study::LabBackend& backend = {},
                  const std::atomic<bool>* stop = nullptr, int cores = 2) {
  std::ostringstream out, err;
  dem::study::CliContext ctx;
  ctx.backend = backend;
  ctx.out = &out;
  ctx.err = &err;
  ctx.stop = stop;
  ctx.cores = cores;
  ctx.code_version = "test";
  CliRun r;
  r.code = dem::study::run_cli(args, ctx);
  r.out = out.str();
  r.err = err.str();
  return r;
}

inline std::int64_t count(const dem::store::ResultsDb& db, const std::string& sql,
                          const std::vector<nlohmann::json>& params = {}) {
  return db.query(sql, params).rows.at(0).at(0).get<std::int64_t>();
}

}  // namespace study_test
