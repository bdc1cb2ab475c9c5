// VTK snapshots parsed back: complete XML documents, point and line counts, values that
// round-trip exactly, bond states and failure types; atomic writes leave no temporary files.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "field_scenes.hpp"
#include "engine/fields/vtk_writer.hpp"

using namespace dem;
using namespace dem::fields;
using namespace fields_test;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in.good());
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// A minimal reader for the VTK XML PolyData this module writes: ASCII arrays, arrays in a raw
// appended block (UInt64 byte count, then little-endian values) and ASCII string arrays.
struct Vtp {
  std::size_t points = 0, verts = 0, lines = 0;
  std::map<std::string, std::vector<double>> arrays;  // by Name (Points included)
  std::map<std::string, std::vector<std::string>> strings;  // String arrays
  std::map<std::string, int> components;
  std::map<std::string, std::string> formats;  // ascii or appended
  std::set<std::string> field_data;            // names of the FieldData arrays
};

// The value of attribute `name` in the tag text `tag` ("" if absent).
std::string attribute(const std::string& tag, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const std::size_t a = tag.find(key);
  if (a == std::string::npos) return "";
  const std::size_t b = a + key.size();
  return tag.substr(b, tag.find('"', b) - b);
}

template <class T>
std::vector<double> decode(const std::string& bytes) {
  REQUIRE(bytes.size() % sizeof(T) == 0);
  std::vector<double> out(bytes.size() / sizeof(T));
  for (std::size_t k = 0; k < out.size(); ++k) {
    T v;
    std::memcpy(&v, bytes.data() + k * sizeof(T), sizeof(T));
    out[k] = static_cast<double>(v);
  }
  return out;
}

// Scans by hand: std::regex recurses per character and overflows on megabyte documents.
Vtp parse(const std::string& text) {
  Vtp v;
  // The markup ends where the appended binary block starts: nothing in there is markup.
  const std::size_t appended = text.find("<AppendedData encoding=\"raw\">");
  const std::string markup = text.substr(0, appended);
  std::size_t base = std::string::npos;
  if (appended != std::string::npos) {
    base = text.find('_', appended);
    REQUIRE(base != std::string::npos);
    ++base;
    REQUIRE(text.size() > 30);
    CHECK(text.substr(text.size() - 30) == "\n  </AppendedData>\n</VTKFile>\n");
  }
  const std::size_t piece = markup.find("<Piece ");
  REQUIRE(piece != std::string::npos);
  const std::string piece_tag = markup.substr(piece, markup.find('>', piece) - piece);
  v.points = std::stoul(attribute(piece_tag, "NumberOfPoints"));
  v.verts = std::stoul(attribute(piece_tag, "NumberOfVerts"));
  v.lines = std::stoul(attribute(piece_tag, "NumberOfLines"));
  for (std::size_t pos = markup.find("<DataArray "); pos != std::string::npos; pos = markup.find("<DataArray ", pos)) {
    const std::size_t close = markup.find('>', pos);
    const std::string tag = markup.substr(pos, close - pos);
    const std::string name = attribute(tag, "Name");
    REQUIRE(!name.empty());
    const std::string nc = attribute(tag, "NumberOfComponents");
    v.components[name] = nc.empty() ? 1 : std::stoi(nc);
    const std::string format = attribute(tag, "format");
    const std::string type = attribute(tag, "type");
    v.formats[name] = format;
    if (pos < markup.find("</FieldData>")) v.field_data.insert(name);
    if (format == "appended") {
      REQUIRE(tag.back() == '/');  // an empty element
      REQUIRE(base != std::string::npos);
      const std::size_t at = base + std::stoul(attribute(tag, "offset"));
      REQUIRE(at + 8 <= text.size());
      std::uint64_t n = 0;
      std::memcpy(&n, text.data() + at, 8);
      REQUIRE(at + 8 + n <= text.size());
      const std::string bytes = text.substr(at + 8, n);
      std::vector<double>& values = v.arrays[name];
      if (type == "Float64") values = decode<double>(bytes);
      else if (type == "Int64") values = decode<std::int64_t>(bytes);
      else if (type == "Int32") values = decode<std::int32_t>(bytes);
      else if (type == "UInt8") values = decode<std::uint8_t>(bytes);
      else FAIL("unknown type " << type);
      pos = close;
      continue;
    }
    REQUIRE(format == "ascii");
    const std::size_t stop = markup.find("</DataArray>", close);
    REQUIRE(stop != std::string::npos);
    const std::string body = markup.substr(close + 1, stop - close - 1);
    REQUIRE(body.find('<') == std::string::npos);
    std::vector<double> values;
    const char* p = body.c_str();
    char* end = nullptr;
    for (double x = std::strtod(p, &end); end != p; x = std::strtod(p, &end)) {
      values.push_back(x);
      p = end;
    }
    if (type == "String") {
      std::vector<std::string>& out = v.strings[name];
      std::string cur;
      for (double c : values) {
        if (c == 0) {
          out.push_back(cur);
          cur.clear();
        } else {
          cur.push_back(static_cast<char>(c));
        }
      }
      CHECK(out.size() == std::stoul(attribute(tag, "NumberOfTuples")));
    } else {
      v.arrays[name] = values;
    }
    pos = stop;
  }
  return v;
}

bool complete(const std::string& text) {
  const std::string markup = text.substr(0, text.find("<AppendedData"));
  return text.rfind("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\"", 0) == 0 &&
         text.size() > 20 && text.substr(text.size() - 11) == "</VTKFile>\n" &&
         markup.find("</PolyData>") != std::string::npos && markup.find("</Piece>") != std::string::npos;
}

// Every array of a piece has (tuples x components) values; point arrays one tuple per point,
// cell arrays one per cell.
void check_sizes(const Vtp& v, std::size_t point_tuples, std::size_t cell_tuples, const std::vector<std::string>& cell_arrays) {
  for (const auto& [name, values] : v.arrays) {
    if (v.field_data.count(name)) {  // one tuple
      CHECK(values.size() == 1);
      continue;
    }
    if (name == "connectivity" || name == "offsets") continue;
    const bool cell = std::find(cell_arrays.begin(), cell_arrays.end(), name) != cell_arrays.end();
    INFO("array " << name);
    CHECK(values.size() == (cell ? cell_tuples : point_tuples) * static_cast<std::size_t>(v.components.at(name)));
  }
}
}  // namespace

TEST_CASE("a VTK snapshot of a bonded lattice with failures parses back completely", "[vtk]") {
  Simulation sim = broken_lattice();
  REQUIRE(!sim.failures().empty());
  REQUIRE(sim.bond_count(BondState::intact) > 0);
  TempDir dir;
  const VtkSnapshotPaths paths = write_snapshot_vtk(sim, dir.file("snap"));
  CHECK(paths.particles == dir.file("snap_particles.vtp"));
  CHECK(paths.contacts == dir.file("snap_contacts.vtp"));
  CHECK(paths.failures == dir.file("snap_failures.vtp"));

  const Particles& p = sim.particles();
  const std::vector<ContactSnapshot> contacts = sim.contacts();

  SECTION("particles") {
    const std::string text = slurp(paths.particles);
    REQUIRE(complete(text));
    const Vtp v = parse(text);
    CHECK(v.points == p.size());
    CHECK(v.verts == p.size());
    CHECK(v.lines == 0);
    check_sizes(v, p.size(), 0, {});
    for (const char* name : {"radius", "velocity", "angular_velocity", "id", "group", "coordination", "stress",
                             "stress_major", "stress_minor", "stress_mean", "major_direction", "Points"})
      CHECK(v.arrays.count(name) == 1);
    CHECK(v.arrays.at("TimeValue")[0] == sim.time());
    CHECK(v.arrays.at("Step")[0] == static_cast<double>(sim.step()));
    // Values round-trip exactly (shortest round-trip decimal form).
    const auto& pts = v.arrays.at("Points");
    for (std::size_t k = 0; k < p.size(); ++k) {
      CHECK(pts[3 * k] == p.x[k]);
      CHECK(pts[3 * k + 1] == p.y[k]);
      CHECK(v.arrays.at("radius")[k] == p.radius[k]);
      CHECK(v.arrays.at("velocity")[3 * k + 1] == p.vy[k]);
      CHECK(v.arrays.at("id")[k] == p.id[k]);
      CHECK(v.arrays.at("group")[k] == static_cast<double>(p.group[k]));
    }
    // The stress is the module's particle stress of the same state.
    const std::vector<Tensor2> s = particle_stresses(sim);
    double largest = 0;
    for (std::size_t k = 0; k < p.size(); ++k) {
      CHECK(v.arrays.at("stress")[9 * k] == s[k].xx);
      CHECK(v.arrays.at("stress")[9 * k + 4] == s[k].yy);
      CHECK(v.arrays.at("stress_major")[k] == principal(s[k]).major);
      largest = std::max(largest, std::abs(s[k].xx));
    }
    CHECK(largest > 0);
    // Verts are the points in order.
    CHECK(v.arrays.at("offsets").size() == p.size());
    CHECK(v.arrays.at("offsets").back() == static_cast<double>(p.size()));
  }

  SECTION("contacts and bonds") {
    const std::string text = slurp(paths.contacts);
    REQUIRE(complete(text));
    const Vtp v = parse(text);
    CHECK(v.lines == contacts.size());
    CHECK(v.points == 2 * contacts.size());
    CHECK(v.verts == 0);
    check_sizes(v, 2 * contacts.size(), contacts.size(),
                {"i", "j", "fn", "fs", "m", "fn_bond", "fs_bond", "m_bond", "overlap", "bond_state"});
    const auto& state = v.arrays.at("bond_state");
    CHECK(static_cast<std::size_t>(std::count(state.begin(), state.end(), 1.0)) == sim.bond_count(BondState::intact));
    CHECK(static_cast<std::size_t>(std::count(state.begin(), state.end(), 2.0)) == sim.bond_count(BondState::broken));
    for (std::size_t k = 0; k < contacts.size(); ++k) {
      CHECK(v.arrays.at("fn")[k] == contacts[k].fn);
      CHECK(v.arrays.at("i")[k] == p.id[contacts[k].i]);
      // A line joins the two centres: its length is the branch length.
      const auto& pt = v.arrays.at("Points");
      const double len = std::hypot(pt[6 * k + 3] - pt[6 * k], pt[6 * k + 4] - pt[6 * k + 1]);
      CHECK(len == Approx(std::hypot(contacts[k].branch_x, contacts[k].branch_y)).epsilon(1e-12));
    }
    const auto& conn = v.arrays.at("connectivity");
    REQUIRE(conn.size() == 2 * contacts.size());
    CHECK(conn.back() == static_cast<double>(2 * contacts.size() - 1));
  }

  SECTION("failures") {
    const std::string text = slurp(paths.failures);
    REQUIRE(complete(text));
    const Vtp v = parse(text);
    const auto& f = sim.failures();
    CHECK(v.points == f.size());
    CHECK(v.verts == f.size());
    check_sizes(v, f.size(), 0, {});
    for (std::size_t k = 0; k < f.size(); ++k) {
      CHECK(v.arrays.at("type")[k] == static_cast<double>(f[k].type));
      CHECK(v.arrays.at("type")[k] >= 1);
      CHECK(v.arrays.at("type")[k] <= 4);
      CHECK(v.arrays.at("step")[k] == static_cast<double>(f[k].step));
      CHECK(v.arrays.at("time")[k] == f[k].time);
      CHECK(v.arrays.at("Points")[3 * k] == f[k].x);
    }
  }

  SECTION("only the three files are left: no temporary files") {
    std::vector<std::string> names = dir.names();
    std::sort(names.begin(), names.end());
    CHECK(names == std::vector<std::string>{"snap_contacts.vtp", "snap_failures.vtp", "snap_particles.vtp"});
  }
}

TEST_CASE("a VTK snapshot keeps broken bonds and failures of every type", "[vtk]") {
  Simulation sim = relaxing_block(DEM_TEST_DATA "/scene_3000.txt");
  const auto counts = sim.failure_counts();
  for (std::size_t t = 1; t < 5; ++t) REQUIRE(counts[t] > 0);
  REQUIRE(sim.bond_count(BondState::broken) > 0);
  TempDir dir;
  const VtkSnapshotPaths paths = write_snapshot_vtk(sim, dir.file("block"));
  const Vtp contacts = parse(slurp(paths.contacts));
  const auto& state = contacts.arrays.at("bond_state");
  CHECK(static_cast<std::size_t>(std::count(state.begin(), state.end(), 2.0)) == sim.bond_count(BondState::broken));
  CHECK(static_cast<std::size_t>(std::count(state.begin(), state.end(), 1.0)) == sim.bond_count(BondState::intact));
  const Vtp failures = parse(slurp(paths.failures));
  const auto& type = failures.arrays.at("type");
  for (std::size_t t = 1; t < 5; ++t)
    CHECK(static_cast<std::size_t>(std::count(type.begin(), type.end(), static_cast<double>(t))) == counts[t]);
  // The walls load the particles next to them: the stress includes their normal forces.
  const Vtp particles = parse(slurp(paths.particles));
  const std::vector<Tensor2> with_walls = particle_stresses(sim);
  CHECK(particles.arrays.at("stress")[0] == with_walls[0].xx);
  VtkOptions no_walls;
  no_walls.wall_forces = false;
  const Vtp bare = parse(slurp(write_snapshot_vtk(sim, dir.file("bare"), no_walls).particles));
  CHECK(bare.arrays.at("stress_yy") != particles.arrays.at("stress_yy"));
}

TEST_CASE("a scene without failures writes an empty but valid failure file", "[vtk]") {
  HexScene hex = hex_lattice(4, 4, 0.5e-3, 1e-6);
  Simulation sim(hex.particles, hex.domain, rock_law(false), settings());
  TempDir dir;
  const VtkSnapshotPaths paths = write_snapshot_vtk(sim, dir.file("hex"));
  const std::string text = slurp(paths.failures);
  REQUIRE(complete(text));
  const Vtp v = parse(text);
  CHECK(v.points == 0);
  CHECK(v.arrays.at("type").empty());
  // Every disk of the lattice has six contacts.
  const Vtp particles = parse(slurp(paths.particles));
  for (double z : particles.arrays.at("coordination")) CHECK(z == 6);
  CHECK(parse(slurp(paths.contacts)).lines == 3 * 16);
}

TEST_CASE("atomic writes replace the target whole and leave no temporary file on failure", "[vtk][atomic]") {
  TempDir dir;
  const std::string target = dir.file("a.txt");
  write_file_atomically(target, "first");
  write_file_atomically(target, "second, longer");
  CHECK(slurp(target) == "second, longer");

  // A writer that fails half-way: the old file stays, the temporary one is removed.
  CHECK_THROWS_WITH(write_atomically(target,
                                     [](const std::string& tmp) {
                                       std::ofstream(tmp) << "partial";
                                       throw std::runtime_error("disk full");
                                     }),
                    Catch::Matchers::Contains("a.txt") && Catch::Matchers::Contains("disk full"));
  CHECK(slurp(target) == "second, longer");
  CHECK(dir.names() == std::vector<std::string>{"a.txt"});

  // A folder that does not exist: an error naming the file, nothing written anywhere.
  const std::string missing = dir.file("no_such_folder/snap");
  Simulation sim = packing_from_file(DEM_TEST_DATA "/scene_3000.txt");
  CHECK_THROWS_WITH(write_snapshot_vtk(sim, missing), Catch::Matchers::Contains("no_such_folder/snap_particles.vtp"));
  CHECK(dir.names() == std::vector<std::string>{"a.txt"});
}

TEST_CASE("binary snapshots decode to exactly the values of the ASCII ones, in a third less space", "[vtk][binary]") {
  Simulation sim = relaxing_block(DEM_TEST_DATA "/scene_3000.txt");
  const Particles& p = sim.particles();
  const std::vector<ContactSnapshot> contacts = sim.contacts();
  const std::vector<Tensor2> s = particle_stresses(sim);
  const VtkStamp stamp{sim.time(), sim.step(), {{"alpha_percent", 10}}};
  const std::pair<std::string, std::string> docs[] = {
      {particles_vtp(p, s, contacts, stamp, VtkEncoding::ascii), particles_vtp(p, s, contacts, stamp, VtkEncoding::binary)},
      {contacts_vtp(p, contacts, stamp, VtkEncoding::ascii), contacts_vtp(p, contacts, stamp, VtkEncoding::binary)},
      {failures_vtp(sim.failures(), stamp, VtkEncoding::ascii), failures_vtp(sim.failures(), stamp, VtkEncoding::binary)},
      {walls_vtp(sim.walls(), 1.0, stamp, VtkEncoding::ascii), walls_vtp(sim.walls(), 1.0, stamp, VtkEncoding::binary)}};
  for (const auto& [ascii, binary] : docs) {
    REQUIRE(complete(ascii));
    REQUIRE(complete(binary));
    CHECK(ascii.find("<AppendedData") == std::string::npos);
    const Vtp a = parse(ascii), b = parse(binary);
    CHECK(a.points == b.points);
    CHECK(a.lines == b.lines);
    REQUIRE(a.arrays.size() == b.arrays.size());
    for (const auto& [name, values] : a.arrays) {
      INFO("array " << name);
      REQUIRE(b.arrays.count(name) == 1);
      CHECK(b.arrays.at(name) == values);  // bit-exact doubles, same integers
      CHECK(b.formats.at(name) == (a.field_data.count(name) ? "ascii" : "appended"));
    }
    CHECK(a.strings == b.strings);
  }
  // The particles: binary is much smaller than the shortest decimal text.
  CHECK(docs[0].second.size() < 0.7 * docs[0].first.size());
  // Spot check against the state itself.
  const Vtp b = parse(docs[0].second);
  CHECK(b.arrays.at("Points")[3] == p.x[1]);
  CHECK(b.arrays.at("stress")[9 * 2 + 4] == s[2].yy);
  CHECK(b.arrays.at("id")[7] == p.id[7]);
}

TEST_CASE("categories carry their names, the walls are lines with their forces, stamps are in the field data",
          "[vtk]") {
  Simulation sim = relaxing_block(DEM_TEST_DATA "/scene_3000.txt");
  TempDir dir;
  VtkOptions o;
  o.field_values = {{"alpha_percent", 20}, {"seed", 3}, {"shear_displacement", 0.00125}};
  const VtkSnapshotPaths paths = write_snapshot_vtk(sim, dir.file("s"), o);
  REQUIRE(paths.walls == dir.file("s_walls.vtp"));
  CHECK(paths.all().size() == 4);
  for (const std::string& file : paths.all()) {
    INFO(file);
    const Vtp v = parse(slurp(file));
    CHECK(v.arrays.at("alpha_percent") == std::vector<double>{20});
    CHECK(v.arrays.at("seed") == std::vector<double>{3});
    CHECK(v.arrays.at("shear_displacement") == std::vector<double>{0.00125});
    CHECK(v.arrays.at("TimeValue") == std::vector<double>{sim.time()});
  }
  // The integer codes index the name arrays.
  const Vtp failures = parse(slurp(paths.failures));
  CHECK(failures.strings.at("type_names") == std::vector<std::string>{"none", "tensile", "compressive", "TST", "CST"});
  for (std::size_t k = 0; k < sim.failures().size(); ++k)
    CHECK(failures.strings.at("type_names")[static_cast<std::size_t>(failures.arrays.at("type")[k])] ==
          to_string(sim.failures()[k].type));
  CHECK(parse(slurp(paths.contacts)).strings.at("bond_state_names") ==
        std::vector<std::string>{"none", "intact", "broken"});
  CHECK(parse(slurp(paths.particles)).strings.at("group_names") == std::vector<std::string>{"rock", "joint"});

  // Each wall a line between its end points as they are now, with its normal force.
  const Vtp walls = parse(slurp(paths.walls));
  REQUIRE(sim.walls().size() == 2);
  CHECK(walls.lines == 2);
  CHECK(walls.points == 4);
  CHECK(walls.strings.at("wall_names") == std::vector<std::string>{"piston", "floor"});
  const auto& pts = walls.arrays.at("Points");
  for (std::size_t k = 0; k < 2; ++k) {
    const Wall& w = sim.walls()[k];
    CHECK(pts[6 * k] == w.a.x());
    CHECK(pts[6 * k + 1] == w.a.y());
    CHECK(pts[6 * k + 3] == w.b.x());
    CHECK(pts[6 * k + 4] == w.b.y());
    CHECK(walls.arrays.at("normal_force")[k] == w.normal_force());
    CHECK(walls.arrays.at("displacement")[3 * k + 1] == w.displacement.y());
  }
  // The piston has moved down and carries load.
  CHECK(walls.arrays.at("displacement")[1] < 0);
  CHECK(walls.arrays.at("normal_force")[0] > 0);
}
