// `dem lab direct_shear --snapshots DIR --snapshot-every 20` on a small box, as a process: the
// .pvd lists every snapshot file written, each once, with the shear displacement of its field
// data as its time, in order; the periodic snapshots are at every 20 % of the strain limit.
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "support/xml_attribute.hpp"

#include "support/temp_dir.hpp"

namespace fs = std::filesystem;

using dem::testing::xml_attribute;

namespace {

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}


// The one value of a FieldData array of an ASCII-headed VTK file.
double field_value(const std::string& text, const std::string& name) {
  const std::size_t at = text.find("Name=\"" + name + "\"");
  REQUIRE(at != std::string::npos);
  REQUIRE(at < text.find("</FieldData>"));
  return std::stod(text.substr(text.find('>', at) + 1));
}

}  // namespace

TEST_CASE("dem lab --snapshot-every: the .pvd lists every snapshot with its shear displacement as time",
          "[scene][cli][pvd]") {
  const dem::testing::TempDir dir("dem_snapshots_test");
  const std::string snaps = dir.file("snaps");
  std::string cmd = "'";
  cmd += DEM_EXE;  // built up step by step: GCC 12 warns (-Wrestrict, a known false positive) on "'" + std::string
  cmd += "' lab direct_shear --seeds 1 --cache '' --set direct_shear.width=0.03 "
         "--set direct_shear.height=0.018 --set direct_shear.joint_count=2 "
         "--set direct_shear.joint_length=0.006 --set direct_shear.residual_window=0.0006 "
         "--set lab.max_strain=0.2 --snapshots '";
  cmd += snaps + "' --snapshot-every 20 >'" + dir.file("out.txt") + "' 2>&1";
  const int status = std::system(cmd.c_str());
  INFO(slurp(dir.file("out.txt")));
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);

  const std::string pvd = slurp(snaps + "/direct_shear_seed1.pvd");
  REQUIRE(pvd.find("<VTKFile type=\"Collection\"") != std::string::npos);
  std::vector<std::string> files;
  std::map<std::string, double> time_of;
  double last = -1;
  for (std::size_t pos = pvd.find("<DataSet "); pos != std::string::npos; pos = pvd.find("<DataSet ", pos + 1)) {
    const std::string tag = pvd.substr(pos, pvd.find("/>", pos) - pos);
    const std::string file = xml_attribute(tag, "file");
    const double t = std::stod(xml_attribute(tag, "timestep"));
    CHECK(t >= last);
    last = t;
    files.push_back(file);
    time_of[file] = t;
    // Its time is the shear displacement stamped into the file.
    const std::string text = slurp(snaps + "/" + file);
    INFO(file);
    REQUIRE(!text.empty());
    CHECK(field_value(text, "shear_displacement") == Approx(t).epsilon(1e-15));
    CHECK(field_value(text, "seed") == 1);
  }
  // Every .vtp written is listed, once.
  std::set<std::string> on_disk;
  for (const auto& e : fs::directory_iterator(snaps))
    if (e.path().extension() == ".vtp") on_disk.insert(e.path().filename().string());
  CHECK(std::set<std::string>(files.begin(), files.end()) == on_disk);
  CHECK(files.size() == on_disk.size());
  // Four files per snapshot: the peak, the end and at least the first periodic one (20 % of the
  // 6 mm limit, 1.2 mm), each at or past its share.
  for (const char* label : {"peak", "end", "at_20pct"}) CHECK(on_disk.count(std::string("direct_shear_seed1_") + label + "_walls.vtp"));
  CHECK(time_of.at("direct_shear_seed1_at_20pct_particles.vtp") >= 0.2 * 0.2 * 0.03);
  CHECK(time_of.at("direct_shear_seed1_end_particles.vtp") >= time_of.at("direct_shear_seed1_peak_particles.vtp"));
  // Pictures only at the peak and the end.
  CHECK(fs::exists(snaps + "/direct_shear_seed1_end_breakages.png"));
  CHECK_FALSE(fs::exists(snaps + "/direct_shear_seed1_at_20pct_breakages.png"));
}
