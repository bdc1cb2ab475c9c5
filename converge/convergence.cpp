#include "converge/convergence.hpp"

#include "engine/lab/lab_registry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "common/errors.hpp"
#include "common/format.hpp"
#include "common/statistics.hpp"
#include "engine/lab/lab_test.hpp"
#include "engine/lab/outcome_units.hpp"

namespace dem::converge {

namespace {

std::string num(double v) { return format_number(v); }

bool same_value(double a, double b) { return std::fabs(a - b) <= 1e-9 * std::max(std::fabs(a), std::fabs(b)); }

// Seed mean and sample sd, 0 for no values (and the sd for one).
double mean_of(const std::vector<double>& v) { return seed_statistics(v).mean; }
double sd_of(const std::vector<double>& v) { return seed_statistics(v).sd; }

// An outcome's display unit and scale, from the outcome catalogue (plain for a name it lacks).
std::pair<std::string, double> display_of(const std::string& outcome) {
  const lab::OutcomeInfo* i = lab::find_outcome(outcome);
  return i ? std::pair{i->display_unit, i->display_scale} : std::pair{std::string(), 1.0};
}

std::string pct(double x) { return format_share(x); }

bool is_fixed(const std::string& loading) { return loading == fixed_loading(); }

// What the "why" of chosen settings says of a knob without data.
std::string no_data_text(Knob k) { return to_string(k) + ": no convergence data, lab default kept. "; }

// " with elastic_fast loading" for a setting of another control than fixed, else "".
std::string label_of(const Setting& s) {
  return s.extrapolated || is_fixed(s.loading) ? std::string() : " with " + s.loading + " loading";
}

// Intercept at x = 0 of the least-squares line through (x, y); needs two distinct x.
double intercept_at_zero(const std::vector<double>& x, const std::vector<double>& y) {
  const double mx = mean_of(x), my = mean_of(y);
  double sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    sxx += (x[k] - mx) * (x[k] - mx);
    sxy += (x[k] - mx) * (y[k] - my);
  }
  return my - (sxy / sxx) * mx;
}

// The zero-rate limit from the fixed-rate settings (ascending by value, fixed loading): per seed
// run at two or more of the kZeroRatePoints slowest speeds, each outcome of interest extrapolated
// to speed 0; the seed mean and scatter of those. Throws InputError with fewer than two speeds.
Setting zero_rate_limit(const std::vector<Setting>& fixed, const std::vector<std::string>& outcomes) {
  std::vector<const Setting*> slow;
  for (const Setting& s : fixed)
    if (slow.size() < static_cast<std::size_t>(kZeroRatePoints)) slow.push_back(&s);
  if (slow.size() < 2)
    throw InputError("reference loading_speed = 0 (the zero-rate limit) needs fixed-rate runs at two speeds or more, "
                     "have " + std::to_string(slow.size()));
  Setting z;
  z.value = kZeroRate;
  z.extrapolated = true;
  std::string fitted_speeds;
  for (const Setting* s : slow) fitted_speeds += (fitted_speeds.empty() ? "" : ", ") + num(s->value);
  for (const std::string& o : outcomes) {
    std::map<std::uint64_t, std::pair<std::vector<double>, std::vector<double>>> by_seed;
    for (const Setting* s : slow)
      for (const auto& [seed, v] : s->per_seed.at(o)) {
        by_seed[seed].first.push_back(s->value);
        by_seed[seed].second.push_back(v);
      }
    std::vector<double> limits;
    for (const auto& [seed, xy] : by_seed)
      if (xy.first.size() >= 2) {
        const double limit = intercept_at_zero(xy.first, xy.second);
        z.per_seed[o][seed] = limit;
        limits.push_back(limit);
      }
    if (limits.empty())
      throw InputError("reference loading_speed = 0 (the zero-rate limit): no seed was run at two of the speeds " +
                       fitted_speeds);
    z.mean[o] = mean_of(limits);
    z.scatter[o] = sd_of(limits);
    z.seeds = static_cast<int>(limits.size());
  }
  return z;
}

}  // namespace

const std::string& fixed_loading() {
  static const std::string name = lab::to_string(lab::Loading::fixed);
  return name;
}

std::vector<std::string> outcomes_of_interest(const std::string& test, const std::vector<std::string>& given,
                                              const std::string& where) {
  const lab::LabTestType& t = lab::lab_test(test, "convergence");
  if (given.empty()) return t.convergence_outcomes;
  for (const std::string& o : given)
    if (std::find(t.outcomes.begin(), t.outcomes.end(), o) == t.outcomes.end())
      throw_unknown(where, "outcome of the " + test + " test", o, t.outcomes);
  return given;
}

const Setting& KnobSummary::reference() const {
  for (const Setting& s : settings)
    if (s.reference) return s;
  throw InputError("convergence summary of " + to_string(knob) + " has no reference setting");
}

const Setting& KnobSummary::cost_reference() const {
  const Setting& ref = reference();
  if (!ref.extrapolated) return ref;
  for (const Setting& s : settings)
    if (!s.extrapolated && is_fixed(s.loading)) return s;  // ascending: the slowest
  return ref;
}

double default_reference(Knob knob, const std::vector<RunRecord>& runs) {
  if (runs.empty()) throw InputError("no convergence runs of knob '" + to_string(knob) + "'");
  if (knob == Knob::resolution) {
    // Finest: the smallest mean particle diameter actually run.
    std::map<double, std::vector<double>> d;
    bool have_d = true;
    for (const RunRecord& r : runs) {
      auto it = r.outcomes.find("d_mean");
      if (it == r.outcomes.end()) {
        have_d = false;
        break;
      }
      d[r.value].push_back(it->second);
    }
    if (have_d) {
      double best = runs.front().value, best_d = std::numeric_limits<double>::infinity();
      for (const auto& [v, ds] : d)
        if (mean_of(ds) < best_d) {
          best_d = mean_of(ds);
          best = v;
        }
      return best;
    }
    // Without d_mean: values >= 1 count particles across (more is finer), smaller ones are d_mean.
    const bool counts = std::all_of(runs.begin(), runs.end(), [](const RunRecord& r) { return r.value >= 1; });
    double best = runs.front().value;
    for (const RunRecord& r : runs) best = counts ? std::max(best, r.value) : std::min(best, r.value);
    return best;
  }
  // Fixed-rate runs decide the reference of the loading speed; without any, the slowest of all.
  std::vector<double> fixed_values;
  for (const RunRecord& r : runs)
    if (is_fixed(r.loading) && std::none_of(fixed_values.begin(), fixed_values.end(),
                                            [&](double v) { return same_value(v, r.value); }))
      fixed_values.push_back(r.value);
  if (knob == Knob::loading_speed && fixed_values.size() >= 2) return kZeroRate;
  double lo = INFINITY;
  for (const RunRecord& r : runs)
    if (fixed_values.empty() || is_fixed(r.loading)) lo = std::min(lo, r.value);
  return lo;
}

PairedError paired_error(const Setting& s, const Setting& ref, const std::string& outcome) {
  const double r = ref.mean.at(outcome);
  const double scale = std::fabs(r) > 0 ? std::fabs(r) : 1.0;
  std::vector<double> diffs;
  const auto& ref_seeds = ref.per_seed.at(outcome);
  for (const auto& [seed, v] : s.per_seed.at(outcome))
    if (auto it = ref_seeds.find(seed); it != ref_seeds.end()) diffs.push_back(v - it->second);
  PairedError p;
  p.seeds = static_cast<int>(diffs.size());
  if (diffs.empty()) return p;
  p.difference = mean_of(diffs);
  p.mean = p.difference / scale;
  // Each difference divided before the sd, as the chosen files were first written, to the bit.
  std::vector<double> relative;
  for (double d : diffs) relative.push_back(d / scale);
  p.scatter = sd_of(relative);
  return p;
}

double outcome_allowance(const Setting& ref, const std::string& outcome, double tolerance) {
  const double se = ref.seeds >= 2 ? ref.rel_scatter.at(outcome) / std::sqrt(static_cast<double>(ref.seeds)) : 0.0;
  return std::max(tolerance, se);
}

KnobSummary summarize(const std::string& test, Knob knob, const std::vector<RunRecord>& runs, std::optional<double> reference,
                      const std::vector<std::string>& outcomes) {
  KnobSummary out;
  out.test = test;
  out.knob = knob;
  out.outcomes = outcomes_of_interest(test, outcomes);
  if (runs.empty()) throw InputError("no convergence runs of " + test + " knob '" + to_string(knob) + "'");
  out.campaign_id = runs.front().campaign_id;
  const double ref = reference ? *reference : default_reference(knob, runs);

  // Group by (loading control, value): fixed first, then the other controls by name; values ascending.
  std::vector<std::vector<const RunRecord*>> groups;
  std::vector<std::pair<std::string, double>> keys;
  for (const RunRecord& r : runs) {
    for (const std::string& o : out.outcomes)
      if (!r.outcomes.count(o))
        throw InputError("convergence run of " + to_string(knob) + " = " + num(r.value) + " seed " +
                         std::to_string(r.seed) + " has no outcome '" + o + "'");
    auto it = std::find_if(keys.begin(), keys.end(),
                           [&](const auto& k) { return k.first == r.loading && same_value(k.second, r.value); });
    if (it == keys.end()) {
      keys.emplace_back(r.loading, r.value);
      groups.push_back({&r});
    } else {
      groups[static_cast<std::size_t>(it - keys.begin())].push_back(&r);
    }
  }
  std::vector<std::size_t> order(keys.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const bool fa = is_fixed(keys[a].first), fb = is_fixed(keys[b].first);
    if (fa != fb) return fa;
    if (keys[a].first != keys[b].first) return keys[a].first < keys[b].first;
    return keys[a].second < keys[b].second;
  });

  for (std::size_t k : order) {
    Setting s;
    s.value = keys[k].second;
    s.loading = keys[k].first;
    s.seeds = static_cast<int>(groups[k].size());
    std::map<std::string, std::vector<double>> by_outcome;
    std::vector<double> wall, ps;
    for (const RunRecord* r : groups[k]) {
      for (const auto& [name, v] : r->outcomes)
        if (std::isfinite(v)) by_outcome[name].push_back(v);
      for (const std::string& o : out.outcomes) s.per_seed[o][r->seed] = r->outcomes.at(o);
      wall.push_back(r->wall_s);
      ps.push_back(r->particle_steps);
    }
    for (const auto& [name, v] : by_outcome) {
      s.mean[name] = mean_of(v);
      s.scatter[name] = sd_of(v);
    }
    s.wall_s = mean_of(wall);
    s.particle_steps = mean_of(ps);
    s.reference = is_fixed(s.loading) && same_value(s.value, ref);
    out.settings.push_back(std::move(s));
  }
  if (knob == Knob::loading_speed && ref == kZeroRate) {
    std::vector<Setting> fixed;
    for (const Setting& s : out.settings)
      if (is_fixed(s.loading)) fixed.push_back(s);
    Setting z = zero_rate_limit(fixed, out.outcomes);
    z.reference = true;
    out.settings.insert(out.settings.begin(), std::move(z));
  }
  const auto ref_it = std::find_if(out.settings.begin(), out.settings.end(), [](const Setting& s) { return s.reference; });
  if (ref_it == out.settings.end()) {
    std::string have;
    for (const Setting& s : out.settings)
      if (is_fixed(s.loading)) have += (have.empty() ? "" : ", ") + num(s.value);
    throw InputError("reference " + to_string(knob) + " = " + num(ref) + ": no runs of " + fixed_loading() +
                     " loading at that value (have " + have + ")");
  }
  out.reference_value = ref_it->value;
  const Setting reference_setting = *ref_it;
  for (Setting& s : out.settings) {
    bool first = true;
    for (const std::string& o : out.outcomes) {
      const double r = reference_setting.mean.at(o);
      const double scale = std::fabs(r) > 0 ? std::fabs(r) : 1.0;
      const double e = std::fabs(s.mean.at(o) - r) / scale;
      s.rel_error[o] = e;
      s.rel_scatter[o] = s.scatter.at(o) / scale;
      if (first || e > s.error) {
        s.error = e;
        s.worst = o;
        first = false;
      }
    }
    for (const std::string& o : out.outcomes) s.paired[o] = paired_error(s, reference_setting, o);
  }
  return out;
}

std::vector<std::size_t> pareto_front(const std::vector<CostError>& points) {
  std::vector<std::size_t> front;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const CostError& p = points[i];
    if (!std::isfinite(p.cost) || !std::isfinite(p.error)) continue;
    bool dominated = false;
    for (std::size_t j = 0; j < points.size() && !dominated; ++j) {
      if (j == i) continue;
      const CostError& q = points[j];
      if (!std::isfinite(q.cost) || !std::isfinite(q.error)) continue;
      dominated = q.cost <= p.cost && q.error <= p.error && (q.cost < p.cost || q.error < p.error);
    }
    if (!dominated) front.push_back(i);
  }
  std::sort(front.begin(), front.end(), [&](std::size_t a, std::size_t b) {
    return points[a].cost < points[b].cost || (points[a].cost == points[b].cost && a < b);
  });
  return front;
}

Choice choose(const KnobSummary& s, double tolerance, double max_value) {
  if (!(tolerance > 0)) throw InputError("tolerance = " + num(tolerance) + ": allowed > 0 (a relative error)");
  const Setting& ref = s.reference();
  const Setting& base = s.cost_reference();
  Choice c;
  c.knob = s.knob;
  c.reference_value = ref.value;
  const Setting* best = ref.extrapolated ? nullptr : &ref;
  // Each outcome within the tolerance, or within its seed standard error at the reference
  // where that is larger (a difference the seeds cannot show is not one).
  std::map<std::string, double> allowance;
  for (const std::string& o : s.outcomes) allowance[o] = outcome_allowance(ref, o, tolerance);
  auto governing = [&](const Setting& st) {  // the outcome nearest its allowance
    std::string worst = s.outcomes.front();
    for (const std::string& o : s.outcomes)
      if (st.rel_error.at(o) / allowance.at(o) > st.rel_error.at(worst) / allowance.at(worst)) worst = o;
    return worst;
  };
  auto inside = [&](const Setting& st) {
    const std::string o = governing(st);
    return st.rel_error.at(o) <= allowance.at(o);
  };
  std::vector<std::string> rejected;
  bool capped = false;
  for (const Setting& cand : s.settings) {
    if (cand.extrapolated) continue;
    if (cand.value > max_value && !cand.reference) {
      capped = true;
      continue;
    }
    // Every setting of its control between the candidate and the reference (inclusive) must be inside.
    const double lo = std::min(cand.value, ref.value), hi = std::max(cand.value, ref.value);
    bool ok = true;
    for (const Setting& between : s.settings)
      if (!between.extrapolated && between.loading == cand.loading && between.value >= lo && between.value <= hi &&
          !inside(between))
        ok = false;
    if (!ok) {
      if (inside(cand))
        rejected.push_back(num(cand.value) + label_of(cand) + " (" + pct(cand.rel_error.at(governing(cand))) + " in " +
                           governing(cand) + ", but a setting nearer the reference is outside)");
      continue;
    }
    if (!best || cand.particle_steps < best->particle_steps) best = &cand;
  }
  const bool none_inside = best == nullptr;
  if (none_inside) best = &base;
  c.value = best->value;
  c.loading = best->loading;
  c.worst = best->extrapolated ? best->worst : governing(*best);
  c.error = best->rel_error.at(c.worst);
  const PairedError& paired = best->paired.at(c.worst);
  c.error_scatter = paired.scatter;
  c.seeds = paired.seeds;
  c.allowance = allowance.at(c.worst);
  c.error_se = paired.se();
  c.resolved = best == &ref || (!none_inside && c.seeds >= 2 && c.error + 2 * c.error_se <= c.allowance);
  c.mean = best->mean;
  c.cost_ratio = best->particle_steps > 0 ? base.particle_steps / best->particle_steps : 1.0;
  c.time_ratio = best->run_time() > 0 ? base.run_time() / best->run_time() : 1.0;
  const std::string unit = lab::knob_unit(s.knob);
  const std::string reference_text =
      ref.extrapolated ? "the zero-rate limit" : "the reference " + num(ref.value) + unit;
  std::ostringstream why;
  why << to_string(s.knob) << " = " << num(c.value) << unit << label_of(*best) << ": ";
  if (best == &ref) {
    why << "no cheaper setting is within " << pct(tolerance) << " of the reference, so the reference itself";
  } else if (none_inside) {
    why << "no setting is within " << pct(tolerance) << " of " << reference_text << ", so the slowest " << fixed_loading()
        << " rate (error " << pct(c.error) << " in " << c.worst << ")";
  } else {
    why << "the cheapest setting within " << pct(tolerance) << " of " << reference_text << " (error " << pct(c.error)
        << " in " << c.worst << ", seed scatter of the error " << pct(c.error_scatter) << "), " << num(c.cost_ratio)
        << "x fewer particle-steps, " << num(c.time_ratio) << "x less run time";
    if (&base != &ref) why << " than the slowest " << fixed_loading() << " rate " << num(base.value) << unit;
  }
  if (ref.extrapolated) why << "; the zero-rate limit is extrapolated per seed from the " << fixed_loading() << " rates";
  for (const Setting& other : s.settings)
    if (!other.extrapolated && !inside(other)) {
      const std::string o = governing(other);
      why << "; " << num(other.value) << label_of(other) << " is outside (" << pct(other.rel_error.at(o)) << " in " << o
          << ")";
      break;
    }
  for (const std::string& o : s.outcomes)
    if (allowance.at(o) > tolerance) why << "; " << o << " allowed its seed standard error " << pct(allowance.at(o));
  for (const std::string& r : rejected) why << "; not " << r;
  if (capped) why << "; values above " << num(max_value) << " not considered (stability cap)";
  if (!c.resolved && !none_inside)
    why << "; NOT RESOLVED: error + 2 standard errors = " << pct(c.error + 2 * c.error_se) << " > " << pct(c.allowance)
        << " with " << c.seeds << " seeds; run more seeds before trusting this choice";
  if (none_inside) why << "; NOT RESOLVED: outside the tolerance; run slower rates";
  c.why = why.str();
  return c;
}

ChosenSettings choose_settings(const std::string& test, const std::vector<KnobSummary>& summaries, double tolerance,
                               double smaller_side, double max_dt_factor) {
  ChosenSettings out;
  out.test = test;
  out.tolerance = tolerance;
  const lab::LabSettings defaults;
  out.loading_speed = defaults.loading_speed;
  out.dt_factor = defaults.dt_factor;
  out.local_damping = defaults.local_damping;
  out.d_mean = 1.0e-3;
  std::ostringstream why;
  double error_sum = 0;
  for (Knob k : all_knobs()) {
    const KnobSummary* s = nullptr;
    for (const KnobSummary& x : summaries)
      if (x.knob == k) s = &x;
    if (!s) {
      why << no_data_text(k);
      continue;
    }
    Choice c = choose(*s, tolerance,
                      k == Knob::dt_factor ? max_dt_factor : std::numeric_limits<double>::infinity());
    error_sum += c.error;
    switch (k) {
      case Knob::loading_speed:
        out.loading_speed = c.value;
        out.loading = c.loading;
        if (c.mean.count("strain_rate")) out.strain_rate = c.mean.at("strain_rate");
        if (c.mean.count("inertial_number")) out.inertial_number = c.mean.at("inertial_number");
        break;
      case Knob::dt_factor: out.dt_factor = c.value; break;
      case Knob::local_damping: out.local_damping = c.value; break;
      case Knob::resolution:
        out.d_mean = c.mean.count("d_mean") ? c.mean.at("d_mean") : (c.value < 1 ? c.value : smaller_side / c.value);
        break;
    }
    why << c.why << ". ";
    out.choices.push_back(std::move(c));
  }
  out.smaller_side = smaller_side;
  out.particles_across = out.d_mean > 0 ? smaller_side / out.d_mean : 0;
  why << "Knobs are chosen one at a time from the defaults; their errors add up to at most about "
      << pct(error_sum) << " together.";
  out.why = why.str();
  return out;
}

nlohmann::json to_json(const ChosenSettings& c) {
  nlohmann::json knobs = nlohmann::json::object();
  for (const Choice& k : c.choices)
    knobs[to_string(k.knob)] = {{"value", k.value},         {"reference", k.reference_value},
                                {"loading", k.loading},
                                {"error", k.error},         {"error_scatter", k.error_scatter},
                                {"error_se", k.error_se},   {"allowance", k.allowance},
                                {"seeds", k.seeds},
                                {"resolved", k.resolved},
                                {"worst_outcome", k.worst}, {"cost_ratio", k.cost_ratio},
                                {"time_ratio", k.time_ratio}, {"why", k.why}};
  return {{"test", c.test},                    {"tolerance", c.tolerance},
          {"loading_speed", c.loading_speed},  {"loading", c.loading},
          {"dt_factor", c.dt_factor},
          {"local_damping", c.local_damping},  {"d_mean", c.d_mean},
          {"particles_across", c.particles_across}, {"smaller_side", c.smaller_side},
          {"strain_rate", c.strain_rate},      {"inertial_number", c.inertial_number},
          {"why", c.why},
          {"knobs", knobs}};
}

nlohmann::json keep_unstudied_knobs(nlohmann::json chosen, const nlohmann::json& earlier, const std::string& source) {
  if (!earlier.is_object() || earlier.value("test", std::string()) != chosen.at("test").get<std::string>())
    throw InputError(source + ": not the chosen settings of the " + chosen.at("test").get<std::string>() + " test");
  const auto fields_of = [](Knob k) -> std::vector<std::string> {
    switch (k) {
      case Knob::loading_speed: return {"loading_speed", "loading", "strain_rate", "inertial_number"};
      case Knob::resolution: return {"d_mean", "particles_across", "smaller_side"};
      case Knob::dt_factor: return {"dt_factor"};
      case Knob::local_damping: return {"local_damping"};
    }
    return {};
  };
  const nlohmann::json old_knobs = earlier.value("knobs", nlohmann::json::object());
  for (Knob k : all_knobs()) {
    const std::string name = to_string(k);
    if (chosen["knobs"].contains(name) || !old_knobs.contains(name)) continue;
    chosen["knobs"][name] = old_knobs.at(name);
    for (const std::string& f : fields_of(k))
      if (earlier.contains(f)) chosen[f] = earlier.at(f);
    std::string why = chosen.at("why").get<std::string>();
    if (const auto at = why.find(no_data_text(k)); at != std::string::npos)
      why.replace(at, no_data_text(k).size(), name + ": no data in this database, kept from " + source + ". ");
    chosen["why"] = why;
  }
  return chosen;
}

std::string format_summary(const KnobSummary& s) {
  std::ostringstream os;
  char line[512];
  os << s.test << " / " << to_string(s.knob) << " (campaign " << s.campaign_id << "), reference "
     << num(s.reference_value) << lab::knob_unit(s.knob) << "\n";
  std::snprintf(line, sizeof line, "%10s %-12s %5s", "value", "loading", "seeds");
  os << line;
  for (const std::string& o : s.outcomes) {
    const std::string unit = display_of(o).first;
    std::snprintf(line, sizeof line, " %18s", (o + (unit.empty() ? "" : " " + unit)).c_str());
    os << line;
  }
  std::snprintf(line, sizeof line, " %9s %9s %8s %9s %11s %7s %9s\n", "error", "err sd", "worst", "run s",
                "part-steps", "cost x", "I");
  os << line;
  const Setting& base = s.cost_reference();
  for (const Setting& st : s.settings) {
    std::snprintf(line, sizeof line, "%10.4g %-12s %5d", st.value, st.extrapolated ? "zero-rate" : st.loading.c_str(),
                  st.seeds);
    os << line;
    for (const std::string& o : s.outcomes) {
      const double f = 1.0 / display_of(o).second;
      char cell[64];
      std::snprintf(cell, sizeof cell, "%.4g+-%.2g", st.mean.at(o) * f, st.scatter.at(o) * f);
      std::snprintf(line, sizeof line, " %18s", cell);
      os << line;
    }
    const double inertial = st.mean.count("inertial_number") ? st.mean.at("inertial_number") : NAN;
    std::snprintf(line, sizeof line, " %9s %9s %8s %9.3g %11.3g %7.3g %9.2g%s\n", pct(st.error).c_str(),
                  pct(st.error_scatter()).c_str(), st.worst.c_str(), st.run_time(), st.particle_steps,
                  st.particle_steps > 0 ? base.particle_steps / st.particle_steps : NAN, inertial,
                  st.extrapolated ? "  (reference, extrapolated)" : st.reference ? "  (reference)" : "");
    os << line;
  }
  // The signed errors paired by seed: what a rate moves, with its standard error over the seeds.
  os << "paired with the reference by seed (mean +- standard error of (x - x_ref) / |mean_ref|)\n";
  std::snprintf(line, sizeof line, "%10s %-12s %5s", "value", "loading", "seeds");
  os << line;
  for (const std::string& o : s.outcomes) {
    std::snprintf(line, sizeof line, " %18s", o.c_str());
    os << line;
  }
  os << "\n";
  for (const Setting& st : s.settings) {
    if (st.reference) continue;
    std::snprintf(line, sizeof line, "%10.4g %-12s %5d", st.value, st.loading.c_str(), st.paired_seeds());
    os << line;
    for (const std::string& o : s.outcomes) {
      const PairedError& p = st.paired.at(o);
      const std::string cell = format_percent(p.mean) + "+-" + format_share(p.se());
      std::snprintf(line, sizeof line, " %18s", cell.c_str());
      os << line;
    }
    os << "\n";
  }
  return os.str();
}

static nlohmann::json paired_json(const std::map<std::string, PairedError>& paired) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [o, p] : paired)
    j[o] = {{"difference", p.difference}, {"mean", p.mean}, {"se", p.se()}, {"scatter", p.scatter}, {"seeds", p.seeds}};
  return j;
}

nlohmann::json to_json(const KnobSummary& s) {
  nlohmann::json settings = nlohmann::json::array();
  for (const Setting& st : s.settings)
    settings.push_back({{"value", st.value},
                        {"loading", st.loading},
                        {"extrapolated", st.extrapolated},
                        {"seeds", st.seeds},
                        {"mean", st.mean},
                        {"scatter", st.scatter},
                        {"rel_error", st.rel_error},
                        {"rel_scatter", st.rel_scatter},
                        {"error", st.error},
                        {"error_scatter", st.error_scatter()},
                        {"paired", paired_json(st.paired)},
                        {"worst", st.worst},
                        {"wall_s", st.wall_s},
                        {"run_s", st.run_time()},
                        {"particle_steps", st.particle_steps},
                        {"reference", st.reference}});
  return {{"test", s.test},
          {"knob", to_string(s.knob)},
          {"campaign_id", s.campaign_id},
          {"reference", s.reference_value},
          {"outcomes", s.outcomes},
          {"settings", settings}};
}

}  // namespace dem::converge
