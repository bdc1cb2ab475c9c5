// Engine scene files (docs/scene-file.md): strict parsing, a small box run with CSV output,
// and benchmark scene A (campaigns/scenes/bench-a.json) against LAMMPS.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "common/errors.hpp"
#include "dem/scene/engine_scene.hpp"

namespace {

using dem::InputError;
using dem::scene::EngineScene;
using dem::scene::parse_engine_scene;
using nlohmann::json;

json load(const std::string& relative) {
  std::ifstream in(std::string(DEM_SOURCE_DIR) + "/" + relative);
  REQUIRE(in);
  json j;
  in >> j;
  return j;
}

std::string temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("dem_scene_test_" + std::to_string(getpid()) + "_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d.string();
}

// The InputError message of parsing j ("" if it parsed).
std::string parse_error(const json& j) {
  try {
    parse_engine_scene(j, "t.json", DEM_SOURCE_DIR);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::size_t column(const std::string& name) const {
    for (std::size_t k = 0; k < header.size(); ++k)
      if (header[k] == name) return k;
    FAIL("no CSV column " << name);
    return 0;
  }
};

Csv read_csv(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in);
  Csv c;
  std::string line, cell;
  REQUIRE(std::getline(in, line));
  std::stringstream hs(line);
  while (std::getline(hs, cell, ',')) c.header.push_back(cell);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<double> row;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    REQUIRE(row.size() == c.header.size());
    c.rows.push_back(row);
  }
  return c;
}

// 50 disks in a closed box, the top wall servo-driven down onto them; no damping.
json box_scene() {
  json j = load("campaigns/scenes/confined-box.json");
  j["local_damping"] = 0.0;
  j["stop"] = {{"steps", 3000}};
  j["output"] = {{"every", 300}};
  return j;
}

}  // namespace

TEST_CASE("the shipped engine scenes parse", "[scene]") {
  const EngineScene a = parse_engine_scene(load("campaigns/scenes/bench-a.json"), "bench-a.json", DEM_SOURCE_DIR);
  CHECK(a.law == "hooke");
  CHECK(a.dt.value() == 5.3e-7);
  CHECK(a.local_damping == 0.0);
  CHECK(a.stop_steps.value() == 200);
  CHECK(std::filesystem::exists(a.particle_file));
  const EngineScene b = parse_engine_scene(load("campaigns/scenes/confined-box.json"), "confined-box.json");
  REQUIRE(b.walls.size() == 4);
  CHECK(b.walls[3].name == "top");
  REQUIRE(b.walls[3].servo);
  CHECK(b.walls[3].servo->target_stress == 1.0e6);
  REQUIRE(b.lattice);
  CHECK(b.material.contact.particle.mu == 0.5);
  CHECK(dem::scene::is_engine_scene(load("campaigns/scenes/bench-a.json")));
  CHECK_FALSE(dem::scene::is_engine_scene(load("campaigns/scenes/ucs.json")));
}

TEST_CASE("engine scene parsing rejects typos and out-of-range values, naming the field path", "[scene]") {
  const json base = load("campaigns/scenes/confined-box.json");
  REQUIRE(parse_error(base).empty());
  struct Case {
    std::string pointer;  // JSON pointer to change
    json value;
    std::string expected;  // in the message
  };
  const std::vector<Case> cases = {
      {"/walls/1/servo", {{"target_stress", 1e6}, {"max_sped", 1.0}}, "walls[1].servo.max_sped"},
      {"/walls/3/servo/target_stress", -5.0, "walls[3].servo.target_stress"},
      {"/walls/3/servo/relaxation", 1.5, "walls[3].servo.relaxation"},
      {"/walls/0/inside", json::array({0.005}), "walls[0].inside"},
      {"/walls/2/b", json::array({0.010, 0.0}), "walls[2].b"},
      {"/dampin", 0.5, "dampin: unknown field"},
      {"/local_damping", 1.0, "local_damping"},
      {"/damping", 0.5, "damping: is now 'local_damping'"},
      {"/dt_factor", 0.0, "dt_factor"},
      {"/law", "hertz", "law"},
      {"/material/kn", -1.0, "material: kn = -1 is out of range"},
      {"/material/frction", 0.5, "material: unknown micro-parameter 'frction'"},
      {"/particles/lattice/d_min", 2e-3, "particles.lattice.d_min"},
      {"/particles/lattice/widht", 1.0, "particles.lattice.widht"},
      {"/stop", json::object(), "stop"},
      {"/stop", {{"steps", 0}}, "stop.steps"},
      {"/output/every", 0, "output.every"},
      {"/output/vtk_evry", 10, "output.vtk_evry"},
  };
  for (const Case& c : cases) {
    json j = base;
    j[json::json_pointer(c.pointer)] = c.value;
    const std::string msg = parse_error(j);
    INFO(c.pointer << " -> " << msg);
    CHECK(msg.find(c.expected) != std::string::npos);
    CHECK(msg.rfind("t.json: ", 0) == 0);
  }
  json both = base;
  both["particles"]["file"] = "x.txt";
  CHECK(parse_error(both).find("particles: give exactly one of file, lattice") != std::string::npos);
  json bonds_hooke = base;
  bonds_hooke["law"] = "hooke";
  bonds_hooke["bonds"] = true;
  CHECK(parse_error(bonds_hooke).find("bonds") != std::string::npos);
  json no_stop = base;
  no_stop.erase("stop");
  CHECK(parse_error(no_stop).find("stop: missing") != std::string::npos);
}

TEST_CASE("the jittered lattice has no overlaps and stays inside its box", "[scene]") {
  dem::scene::LatticeSpec l{0.010, 0.005, 0.8e-3, 1.0e-3, 7};
  dem::Particles p;
  dem::scene::jittered_lattice(l, 2700, 1.0, p);
  REQUIRE(p.size() == 50);
  for (std::size_t a = 0; a < p.size(); ++a) {
    CHECK(p.x[a] - p.radius[a] >= 0);
    CHECK(p.x[a] + p.radius[a] <= l.width);
    CHECK(p.y[a] - p.radius[a] >= 0);
    CHECK(p.y[a] + p.radius[a] <= l.height);
    CHECK(p.radius[a] >= 0.4e-3);
    CHECK(p.radius[a] <= 0.5e-3);
    for (std::size_t b = a + 1; b < p.size(); ++b)
      CHECK(std::hypot(p.x[a] - p.x[b], p.y[a] - p.y[b]) >= p.radius[a] + p.radius[b]);
  }
}

TEST_CASE("a servo box scene runs: CSV rows and columns, walls loaded, energy balanced undamped", "[scene]") {
  const std::string dir = temp_dir("box");
  json j = box_scene();
  j["output"]["csv"] = dir + "/box.csv";
  j["output"]["vtk"] = dir + "/vtk";
  j["output"]["vtk_every"] = 1500;
  const EngineScene s = parse_engine_scene(j, "box");
  const dem::scene::RunResult r = dem::scene::run_engine_scene(s, {false});
  CHECK(r.particles == 50);
  CHECK(r.steps == 3000);
  CHECK(r.csv_rows == 11);  // step 0, then every 300 steps
  CHECK(r.vtk_files.size() == 3 * 4);  // steps 0, 1500, 3000; particles, contacts, failures, walls each
  for (const auto& f : r.vtk_files) CHECK(std::filesystem::exists(f));

  const Csv c = read_csv(dir + "/box.csv");
  REQUIRE(c.rows.size() == 11);
  CHECK(c.header.size() == 12 + 3 * 4);
  CHECK(c.header[0] == "step");
  CHECK(c.header.back() == "top_normal_stress");
  for (std::size_t k = 0; k < c.rows.size(); ++k) CHECK(c.rows[k][0] == 300.0 * static_cast<double>(k));
  const std::size_t work = c.column("external_work"), balance = c.column("energy_balance"),
                    damping = c.column("damping"), stress = c.column("top_normal_stress"),
                    contacts = c.column("contacts");
  const auto& last = c.rows.back();
  INFO("external work " << last[work] << " J, balance " << last[balance] << " J, top stress " << last[stress]);
  CHECK(last[work] > 0);  // the servo wall pushed the disks
  CHECK(last[stress] > 0);
  CHECK(last[contacts] > 0);
  CHECK(last[damping] == 0.0);
  double worst = 0;
  for (const auto& row : c.rows) worst = std::max(worst, std::abs(row[balance] - c.rows.front()[balance]));
  // Contacts that open or close within a step (wall impacts) leave a small error.
  CHECK(worst < 1e-2 * last[work]);
  std::filesystem::remove_all(dir);
}

TEST_CASE("campaigns/scenes/bench-a.json reproduces LAMMPS's scene A kinetic energy at step 10 to 1e-9",
          "[scene][lammps]") {
  const std::string dir = temp_dir("bench");
  json j = load("campaigns/scenes/bench-a.json");
  j["particles"]["file"] = DEM_TEST_DATA "/scene_3000.txt";
  j["stop"] = {{"steps", 10}};
  j["output"]["csv"] = dir + "/a.csv";
  const EngineScene s = parse_engine_scene(j, "bench-a.json");
  const dem::scene::RunResult r = dem::scene::run_engine_scene(s, {false});
  REQUIRE(r.particles == 3000);
  const Csv c = read_csv(dir + "/a.csv");
  REQUIRE(c.rows.size() == 2);
  const auto& row = c.rows.back();
  CHECK(row[c.column("step")] == 10);
  // ../shared/bench/README.md validation table (serial LAMMPS): translational KE, contacts.
  const double lammps = 2.82926801224;
  const double ke = row[c.column("kinetic_translational")];
  INFO("KE " << ke << " vs LAMMPS " << lammps);
  CHECK(std::abs(ke - lammps) / lammps < 1e-9);
  CHECK(row[c.column("contacts")] == 6478);
  std::filesystem::remove_all(dir);
}
