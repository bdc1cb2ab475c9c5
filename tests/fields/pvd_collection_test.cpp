// The .pvd collection of a run's snapshots, parsed back: every snapshot file listed once with its
// time (the shear displacement), sorted by time, one part per kind of file, paths relative to the
// collection's folder, rewritten whole after every snapshot.
#include <catch2/catch.hpp>

#include "support/xml_attribute.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "engine/fields/pvd_collection.hpp"
#include "support/temp_dir.hpp"

using namespace dem::fields;

using dem::testing::xml_attribute;

namespace {

struct Entry {
  double time = 0;
  int part = -1;
  std::string name, file;
};


std::vector<Entry> parse(const std::string& text) {
  REQUIRE(text.rfind("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\"", 0) == 0);
  REQUIRE(text.find("</Collection>\n</VTKFile>\n") != std::string::npos);
  std::vector<Entry> out;
  for (std::size_t pos = text.find("<DataSet "); pos != std::string::npos; pos = text.find("<DataSet ", pos + 1)) {
    const std::string tag = text.substr(pos, text.find("/>", pos) - pos);
    out.push_back({std::stod(xml_attribute(tag, "timestep")), std::stoi(xml_attribute(tag, "part")), xml_attribute(tag, "name"),
                   xml_attribute(tag, "file")});
  }
  return out;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

}  // namespace

TEST_CASE("a run's .pvd lists every snapshot file with its shear displacement as time", "[vtk][pvd]") {
  dem::testing::TempDir dir("dem_pvd_test");
  const std::string folder = dir.file("run");
  std::filesystem::create_directories(folder);
  PvdCollection pvd(folder + "/fields.pvd");
  const auto files = [&](const std::string& label) {
    return std::vector<std::string>{folder + "/" + label + "_particles.vtp", folder + "/" + label + "_contacts.vtp",
                                    folder + "/" + label + "_failures.vtp", folder + "/" + label + "_walls.vtp"};
  };
  pvd.add(0.0006, files("at_10pct"));
  const std::size_t after_one = parse(slurp(pvd.path())).size();
  CHECK(after_one == 4);
  pvd.add(0.0021, files("end"));
  pvd.add(0.0013, files("peak"));  // written after the end one here: the file is still in time order

  const std::vector<Entry> e = parse(slurp(folder + "/fields.pvd"));
  REQUIRE(e.size() == 12);
  std::map<std::string, int> part_of;
  std::map<double, int> per_time;
  for (std::size_t k = 0; k < e.size(); ++k) {
    INFO(e[k].file);
    if (k > 0) CHECK(e[k].time >= e[k - 1].time);
    ++per_time[e[k].time];
    // The part follows the kind of file, the same across times.
    if (part_of.count(e[k].name)) CHECK(part_of[e[k].name] == e[k].part);
    part_of[e[k].name] = e[k].part;
    CHECK(e[k].file.find('/') == std::string::npos);  // relative to the .pvd's folder
    CHECK(e[k].file.find(e[k].name) != std::string::npos);
  }
  CHECK(per_time == std::map<double, int>{{0.0006, 4}, {0.0013, 4}, {0.0021, 4}});
  CHECK(part_of == std::map<std::string, int>{{"particles", 0}, {"contacts", 1}, {"failures", 2}, {"walls", 3}});
  CHECK(e[0].file == "at_10pct_particles.vtp");
  CHECK(e[4].file == "peak_particles.vtp");
  CHECK(e[11].file == "end_walls.vtp");
  // Times round-trip exactly.
  CHECK(e[8].time == 0.0021);
}

TEST_CASE("a resumed run goes on with the collection it had begun, each file listed once", "[vtk][pvd][checkpoint]") {
  dem::testing::TempDir dir("dem_pvd_resume");
  const std::string path = dir.file("fields.pvd");
  const auto files = [&](const std::string& label) {
    return std::vector<std::string>{dir.file(label + "_particles.vtp"), dir.file(label + "_walls.vtp")};
  };
  // No collection yet: an empty one.
  CHECK(PvdCollection::resumed(path).datasets().empty());
  {
    PvdCollection before(path);
    before.add(0.001 / 3, files("at_a&b"));  // a time that needs all 17 digits, a name that needs escaping
    before.add(0.0013, files("peak"));
  }
  PvdCollection resumed = PvdCollection::resumed(path);
  REQUIRE(resumed.datasets().size() == 4);
  CHECK(resumed.datasets()[0].time == 0.001 / 3);
  CHECK(resumed.datasets()[0].file == "at_a&b_particles.vtp");
  CHECK(resumed.datasets()[3].part == "walls");
  // The peak snapshot written again (the run stopped after writing it, before its checkpoint):
  // listed once, as an uninterrupted run lists it.
  resumed.add(0.0013, files("peak"));
  resumed.add(0.0021, files("end"));
  PvdCollection whole(dir.file("whole.pvd"));
  whole.add(0.001 / 3, files("at_a&b"));
  whole.add(0.0013, files("peak"));
  whole.add(0.0021, files("end"));
  CHECK(slurp(path) == slurp(whole.path()));
  // Not a collection: refused naming the file.
  std::ofstream(dir.file("other.pvd")) << "<html/>";
  CHECK_THROWS_WITH(PvdCollection::resumed(dir.file("other.pvd")), Catch::Contains("other.pvd") && Catch::Contains("not a ParaView collection"));
}
