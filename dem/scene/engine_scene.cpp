#include "dem/scene/engine_scene.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <algorithm>
#include <random>
#include <set>
#include <sstream>

#include "common/errors.hpp"
#include "common/json_file.hpp"
#include "common/schema_json.hpp"
#include "common/format.hpp"
#include "engine/fields/vtk_writer.hpp"
#include "engine/io/particle_file.hpp"

namespace dem::scene {
namespace {

// ---- strict JSON helpers: every message starts with "<context>: <field path>" ----

struct Reader {
  std::string context;

  [[noreturn]] void fail(const std::string& path, const std::string& msg) const {
    throw InputError(context + ": " + path + (msg.rfind("= ", 0) == 0 ? " " : ": ") + msg);
  }

  void keys(const nlohmann::json& j, const std::string& path, const std::vector<std::string>& allowed) const {
    if (!j.is_object()) fail(path.empty() ? "(top level)" : path, "expected an object");
    for (const auto& [key, value] : j.items()) {
      bool ok = false;
      for (const auto& a : allowed) ok = ok || a == key;
      if (!ok) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(join(path, key), "unknown field (allowed: " + list + ")");
      }
    }
  }

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  // A finite number in [lo, hi] (open ends when lo_open / hi_open).
  double number(const nlohmann::json& j, const std::string& path, double lo, double hi, bool lo_open = false,
                bool hi_open = false) const {
    if (!j.is_number()) fail(path, "expected a number");
    const double v = j.get<double>();
    const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
    if (!ok) {
      std::string range;
      const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
      if (has_lo) range += format_number(lo) + (lo_open ? " < " : " <= ");
      range += "value";
      if (has_hi) range += (hi_open ? " < " : " <= ") + format_number(hi);
      if (!has_lo && !has_hi) range = "a finite number";
      fail(path, "= " + format_number(v) + ": allowed " + range);
    }
    return v;
  }

  std::int64_t integer(const nlohmann::json& j, const std::string& path, std::int64_t lo) const {
    if (!j.is_number_integer()) fail(path, "expected an integer");
    const std::int64_t v = j.get<std::int64_t>();
    if (v < lo) fail(path, "= " + std::to_string(v) + ": allowed >= " + std::to_string(lo));
    return v;
  }

  std::string string(const nlohmann::json& j, const std::string& path) const {
    if (!j.is_string() || j.get<std::string>().empty()) fail(path, "expected a non-empty string");
    return j.get<std::string>();
  }

  Vec2 point(const nlohmann::json& j, const std::string& path) const {
    if (!j.is_array() || j.size() != 2 || !j[0].is_number() || !j[1].is_number())
      fail(path, "expected [x, y] (two numbers)");
    const Vec2 v(j[0].get<double>(), j[1].get<double>());
    if (!std::isfinite(v.x()) || !std::isfinite(v.y())) fail(path, "expected finite numbers");
    return v;
  }

  const nlohmann::json& required(const nlohmann::json& j, const std::string& path, const std::string& key) const {
    if (!j.contains(key)) fail(join(path, key), "missing");
    return j.at(key);
  }
};

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string resolve(const std::string& p, const std::string& base) {
  if (base.empty() || std::filesystem::path(p).is_absolute()) return p;
  return (std::filesystem::path(base) / p).string();
}

WallSpec parse_wall(const Reader& r, const nlohmann::json& j, const std::string& path, std::size_t k) {
  r.keys(j, path, {"name", "a", "b", "inside", "velocity", "servo"});
  WallSpec w;
  w.name = j.contains("name") ? r.string(j["name"], path + ".name") : "wall" + std::to_string(k);
  for (char c : w.name)
    if (c == ',' || c == '"' || std::isspace(static_cast<unsigned char>(c)))
      r.fail(path + ".name", "'" + w.name + "': no commas, quotes or spaces (it names CSV columns)");
  w.a = r.point(r.required(j, path, "a"), path + ".a");
  w.b = r.point(r.required(j, path, "b"), path + ".b");
  if (!((w.b - w.a).norm() > 0)) r.fail(path + ".b", "coincides with a; a wall needs length > 0");
  w.inside = r.point(r.required(j, path, "inside"), path + ".inside");
  const Vec2 along = (w.b - w.a).normalized();
  if (std::abs((w.inside - w.a).x() * along.y() - (w.inside - w.a).y() * along.x()) == 0)
    r.fail(path + ".inside", "lies on the wall's line; give a point on the material side");
  if (j.contains("velocity")) w.velocity = r.point(j["velocity"], path + ".velocity");
  if (j.contains("servo")) {
    const std::string sp = path + ".servo";
    const nlohmann::json& s = j["servo"];
    r.keys(s, sp, {"target_stress", "loaded_length", "max_speed", "relaxation"});
    WallServo servo;
    servo.target_stress = r.number(r.required(s, sp, "target_stress"), sp + ".target_stress", 0, kInf);
    servo.loaded_length = s.contains("loaded_length")
                              ? r.number(s["loaded_length"], sp + ".loaded_length", 0, kInf, true)
                              : (w.b - w.a).norm();
    if (s.contains("max_speed")) servo.max_speed = r.number(s["max_speed"], sp + ".max_speed", 0, kInf, true);
    if (s.contains("relaxation")) servo.relaxation = r.number(s["relaxation"], sp + ".relaxation", 0, 1, true);
    if (j.contains("velocity")) r.fail(path + ".velocity", "a servo wall sets its own velocity; give one of velocity, servo");
    w.servo = servo;
  }
  return w;
}

// Uniform double in [0, 1) from 53 random bits (same on every standard library).
double uniform01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

}  // namespace

bool is_engine_scene(const nlohmann::json& j) { return j.is_object() && j.contains("particles"); }

EngineScene parse_engine_scene(const nlohmann::json& j, const std::string& context, const std::string& base_dir) {
  const Reader r{context};
  r.keys(j, "", {"description", "particles", "material", "thickness", "alpha", "law", "bonds", "walls", "damping", "local_damping", "dt_factor", "dt",
                 "skin", "stop", "output"});
  EngineScene s;

  // particles
  const nlohmann::json& pj = r.required(j, "", "particles");
  r.keys(pj, "particles", {"file", "lattice"});
  if (pj.contains("file") == pj.contains("lattice")) r.fail("particles", "give exactly one of file, lattice");
  if (pj.contains("file")) {
    s.particle_file = resolve(r.string(pj["file"], "particles.file"), base_dir);
  } else {
    const nlohmann::json& l = pj["lattice"];
    const std::string lp = "particles.lattice";
    r.keys(l, lp, {"width", "height", "d_min", "d_max", "seed"});
    LatticeSpec spec;
    spec.width = r.number(r.required(l, lp, "width"), lp + ".width", 0, kInf, true);
    spec.height = r.number(r.required(l, lp, "height"), lp + ".height", 0, kInf, true);
    spec.d_max = r.number(r.required(l, lp, "d_max"), lp + ".d_max", 0, std::min(spec.width, spec.height), true);
    spec.d_min = r.number(r.required(l, lp, "d_min"), lp + ".d_min", 0, spec.d_max, true);
    if (l.contains("seed")) spec.seed = static_cast<std::uint64_t>(r.integer(l["seed"], lp + ".seed", 0));
    s.lattice = spec;
  }

  // material and law
  if (j.contains("material")) {
    // Field by field from the Table 1 defaults (which are valid), validating after each, so
    // that a range error names the field that caused it.
    schema::read_json(lab::micro_schema(), s.material, j["material"], r.context + ": material");
  }
  if (j.contains("thickness")) s.thickness = r.number(j["thickness"], "thickness", 0, 10, true);
  if (j.contains("alpha")) {
    s.alpha = r.number(j["alpha"], "alpha", 0, 100, false, true) / 100.0;
    check_alpha(s.alpha, s.material.contact.bond.alpha_critical, r.context);
  }
  if (j.contains("law")) {
    const std::string law = j["law"].is_string() ? j["law"].get<std::string>() : "";
    const auto& names = ContactLaws::names;
    if (std::find(names.begin(), names.end(), law) == names.end())
      r.fail("law", "allowed " + join_names(std::vector<std::string>(names.begin(), names.end())));
    s.law = law;
  }
  if (j.contains("bonds")) {
    if (!j["bonds"].is_boolean()) r.fail("bonds", "expected true or false");
    s.bonds = j["bonds"].get<bool>();
    if (s.bonds && !ContactLaws::bonds(s.law)) r.fail("bonds", "law \"" + s.law + "\" has no bonds");
  }

  // walls
  if (j.contains("walls")) {
    if (!j["walls"].is_array()) r.fail("walls", "expected an array of walls");
    std::set<std::string> names;
    for (std::size_t k = 0; k < j["walls"].size(); ++k) {
      const std::string path = "walls[" + std::to_string(k) + "]";
      WallSpec w = parse_wall(r, j["walls"][k], path, k);
      if (!names.insert(w.name).second) r.fail(path + ".name", "'" + w.name + "' is used by another wall");
      s.walls.push_back(std::move(w));
    }
  }

  // time stepping
  // The lab's name for the quantity; the old key is refused rather than read under another name.
  if (j.contains("damping")) r.fail("damping", "is now 'local_damping', the name of the lab settings");
  if (j.contains("local_damping")) s.local_damping = r.number(j["local_damping"], "local_damping", 0, 1, false, true);
  if (j.contains("dt") && j.contains("dt_factor")) r.fail("dt", "give one of dt, dt_factor");
  if (j.contains("dt")) s.dt = r.number(j["dt"], "dt", 0, kInf, true);
  if (j.contains("dt_factor")) s.dt_factor = r.number(j["dt_factor"], "dt_factor", 0, 1, true);
  if (j.contains("skin")) s.skin = r.number(j["skin"], "skin", 0, kInf, true);

  // stop
  const nlohmann::json& st = r.required(j, "", "stop");
  r.keys(st, "stop", {"steps", "time"});
  if (st.contains("steps") == st.contains("time")) r.fail("stop", "give exactly one of steps, time");
  if (st.contains("steps")) s.stop_steps = r.integer(st["steps"], "stop.steps", 1);
  else s.stop_time = r.number(st["time"], "stop.time", 0, kInf, true);

  // output
  if (j.contains("output")) {
    const nlohmann::json& o = j["output"];
    r.keys(o, "output", {"csv", "every", "vtk", "vtk_every"});
    if (o.contains("csv")) s.csv = resolve(r.string(o["csv"], "output.csv"), base_dir);
    if (o.contains("every")) s.every = r.integer(o["every"], "output.every", 1);
    if (o.contains("vtk")) s.vtk = resolve(r.string(o["vtk"], "output.vtk"), base_dir);
    if (o.contains("vtk_every")) {
      s.vtk_every = r.integer(o["vtk_every"], "output.vtk_every", 0);
      if (s.vtk.empty()) r.fail("output.vtk_every", "needs output.vtk (the folder)");
    }
  }
  return s;
}

void jittered_lattice(const LatticeSpec& l, double density, double thickness, Particles& out) {
  std::mt19937_64 g(l.seed);
  const auto nx = static_cast<std::int64_t>(std::floor(l.width / l.d_max));
  const auto ny = static_cast<std::int64_t>(std::floor(l.height / l.d_max));
  for (std::int64_t iy = 0; iy < ny; ++iy)
    for (std::int64_t ix = 0; ix < nx; ++ix) {
      const double r = 0.5 * (l.d_min + (l.d_max - l.d_min) * uniform01(g));
      const double room = 0.5 * l.d_max - r;  // centre may move this far without leaving its cell
      const double x = (static_cast<double>(ix) + 0.5) * l.d_max + room * (2 * uniform01(g) - 1);
      const double y = (static_cast<double>(iy) + 0.5) * l.d_max + room * (2 * uniform01(g) - 1);
      out.add(x, y, r, density, thickness);
    }
}

Particles make_particles(const EngineScene& s, std::optional<Domain>* periodic_box) {
  Particles p;
  if (s.lattice) {
    jittered_lattice(*s.lattice, s.material.density, s.thickness, p);
    if (periodic_box) periodic_box->reset();
  } else {
    const ParticleFile f = read_particle_file(s.particle_file);
    for (std::size_t k = 0; k < f.x.size(); ++k) p.add(f.x[k], f.y[k], f.r[k], s.material.density, s.thickness);
    if (periodic_box) *periodic_box = f.periodic_box;
  }
  if (p.size() == 0) throw InputError("particles: the scene has no particles");
  return p;
}

std::unique_ptr<Simulation> build_simulation(const EngineScene& s) {
  std::optional<Domain> box;
  Particles p = make_particles(s, &box);
  double d_mean = 0;
  for (double r : p.radius) d_mean += 2 * r;
  d_mean /= static_cast<double>(p.size());

  SimulationSettings set;
  // An explicit dt is used from the start (as scene A does); a factor needs the critical step
  // of the finished scene (walls, bonds), so a tiny placeholder is replaced at the end.
  set.dt = s.dt ? *s.dt : 1e-15;
  set.local_damping = s.local_damping;
  set.skin = s.skin ? *s.skin : 0.1 * d_mean;
  set.thickness = s.thickness;
  const ParticleContactParams& pc = s.material.contact.particle;
  const ContactLaw law = *ContactLaws::make(s.law, lab::contact_params(s.material, s.alpha), s.bonds);
  auto sim = std::make_unique<Simulation>(std::move(p), box ? *box : Domain::open(), law, set);
  for (const WallSpec& ws : s.walls) {
    Wall w = make_wall(ws.name, ws.a, ws.b, ws.inside);
    w.velocity = ws.velocity;
    w.servo = ws.servo;
    w.contact = ParticleContactParams{pc.kn, pc.ks, pc.mu, 0.0};
    sim->add_wall(std::move(w));
  }
  if (s.bonds) sim->install_bonds(0.0, [](std::int32_t, std::int32_t) { return true; });
  if (!s.dt) sim->set_time_step(s.dt_factor * sim->critical_time_step());
  return sim;
}

std::string csv_header(const Simulation& sim) {
  std::string h =
      "step,time,kinetic,kinetic_translational,stored,friction,rolling,bond,damping,external_work,energy_balance,"
      "contacts";
  for (const Wall& w : sim.walls()) h += "," + w.name + "_fx," + w.name + "_fy," + w.name + "_normal_stress";
  return h;
}

std::string csv_row(const Simulation& sim) {
  const EnergyLedger e = sim.energy();
  char buf[64];
  std::string row = std::to_string(sim.step());
  auto add = [&](double v) {
    std::snprintf(buf, sizeof buf, ",%.17g", v);
    row += buf;
  };
  add(sim.time());
  for (double v : {e.kinetic(), e.kinetic_translational, e.stored, e.friction, e.rolling, e.bond, e.damping,
                   e.external_work, e.energy_balance()})
    add(v);
  row += "," + std::to_string(sim.contact_count());
  for (const Wall& w : sim.walls()) {
    add(w.force.x());
    add(w.force.y());
    add(w.normal_stress(sim.settings().thickness));
  }
  return row;
}

RunResult run_engine_scene(const EngineScene& s, const RunOptions& options) {
  using clock = std::chrono::steady_clock;
  std::unique_ptr<Simulation> sim = build_simulation(s);
  const std::int64_t total =
      s.stop_steps ? *s.stop_steps
                   : std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(*s.stop_time / sim->time_step() - 1e-9)));
  RunResult res;
  res.particles = sim->particles().size();
  res.dt = sim->time_step();

  std::ofstream csv;
  auto write_row = [&] {
    if (!csv.is_open()) return;
    csv << csv_row(*sim) << '\n';
    csv.flush();  // one row at a time, so a long run can be watched
    if (!csv) throw std::runtime_error("output.csv: cannot write '" + s.csv + "'");
    ++res.csv_rows;
  };
  if (!s.csv.empty()) {
    const auto parent = std::filesystem::path(s.csv).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    csv.open(s.csv, std::ios::trunc);
    if (!csv) throw std::runtime_error("output.csv: cannot open '" + s.csv + "' for writing");
    csv << csv_header(*sim) << '\n';
  }
  auto write_vtk = [&] {
    if (s.vtk.empty()) return;
    std::filesystem::create_directories(s.vtk);
    char stem[32];
    std::snprintf(stem, sizeof stem, "step%010lld", static_cast<long long>(sim->step()));
    for (auto& f : fields::write_snapshot_vtk(*sim, (std::filesystem::path(s.vtk) / stem).string()).all())
      res.vtk_files.push_back(f);
  };

  write_row();
  write_vtk();
  const bool tty = options.progress && isatty(STDERR_FILENO);
  const auto t0 = clock::now();
  auto last_report = t0;
  std::int64_t done = 0;
  while (done < total) {
    // Advance to the next output step (CSV or VTK) or the end, in pieces of at most 1000
    // steps so that progress reports stay regular.
    std::int64_t next = std::min(total, (done / s.every + 1) * s.every);
    if (!s.vtk.empty() && s.vtk_every > 0) next = std::min(next, (done / s.vtk_every + 1) * s.vtk_every);
    while (done < next) {
      const std::int64_t n = std::min<std::int64_t>(next - done, 1000);
      sim->advance(n);
      done += n;
      const auto now = clock::now();
      const double since = std::chrono::duration<double>(now - last_report).count();
      if (options.progress && since >= (tty ? 0.25 : 2.0)) {
        const double rate = static_cast<double>(done) / std::chrono::duration<double>(now - t0).count();
        std::fprintf(stderr, "%sstep %lld/%lld  t = %.6g s  %.0f steps/s%s", tty ? "\r" : "",
                     static_cast<long long>(done), static_cast<long long>(total), sim->time(), rate, tty ? "   " : "\n");
        std::fflush(stderr);
        last_report = now;
      }
    }
    if (done % s.every == 0 || done == total) write_row();
    if ((s.vtk_every > 0 && done % s.vtk_every == 0) || done == total) write_vtk();
  }
  if (tty) std::fputc('\n', stderr);
  res.wall_s = std::chrono::duration<double>(clock::now() - t0).count();
  res.steps = sim->step();
  res.time = sim->time();
  res.energy = sim->energy();
  res.contacts = sim->contact_count();
  res.bonds = sim->bond_count();
  return res;
}

int run_scene_command(const std::string& path, const nlohmann::json& j, const std::vector<std::string>& sets,
                      bool json) {
  EngineScene s = parse_engine_scene(j, path);
  for (const std::string& kv : sets) {
    const auto [name, v] = lab::split_assignment(kv);
    lab::micro_schema().set_text(s.material, name, v, "--set");
  }
  lab::validate(s.material);
  const RunResult r = run_engine_scene(s, {true});
  const double rate = r.wall_s > 0 ? static_cast<double>(r.steps) / r.wall_s : 0.0;
  if (json) {
    nlohmann::json out = {{"scene", path},
                          {"particles", r.particles},
                          {"steps", r.steps},
                          {"time", r.time},
                          {"dt", r.dt},
                          {"wall_s", r.wall_s},
                          {"steps_per_s", rate},
                          {"kinetic", r.energy.kinetic()},
                          {"kinetic_translational", r.energy.kinetic_translational},
                          {"stored", r.energy.stored},
                          {"dissipated", r.energy.dissipated()},
                          {"external_work", r.energy.external_work},
                          {"energy_balance", r.energy.energy_balance()},
                          {"contacts", r.contacts},
                          {"bonds", r.bonds},
                          {"csv", s.csv},
                          {"csv_rows", r.csv_rows},
                          {"vtk_files", r.vtk_files}};
    std::cout << out.dump() << "\n";
  } else {
    std::printf("%s: %zu particles, %lld steps (dt %.4g s, t = %.6g s) in %.3g s (%.0f steps/s), KE %.10g J, "
                "energy balance %.6g J, %zu contacts, %zu bonds%s%s\n",
                path.c_str(), r.particles, static_cast<long long>(r.steps), r.dt, r.time, r.wall_s, rate,
                r.energy.kinetic(), r.energy.energy_balance(), r.contacts, r.bonds, s.csv.empty() ? "" : ", csv ",
                s.csv.c_str());
  }
  return 0;
}

}  // namespace dem::scene

namespace dem::cli {
int run_engine_scene_file(const std::string& path, const std::vector<std::string>& sets, bool json) {
  return scene::run_scene_command(path, read_json_file(path, "scene file"), sets, json);
}
}  // namespace dem::cli
