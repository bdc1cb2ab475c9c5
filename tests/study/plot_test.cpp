// `study plot`: the PNG charts behind Figs 4 and 5, failures by type and CST ratio against
// alpha, one set per group of runs that differ in more than alpha and seed; and the list of the
// engine's field pictures (Figs 6-9).
#include <catch2/catch.hpp>

#include <cairo.h>

#include <filesystem>
#include <fstream>

#include "study/campaign.hpp"
#include "study/plots.hpp"
#include "study/sweep.hpp"
#include "study_test_support.hpp"

using Catch::Contains;
using dem::store::ResultsDb;
using study_test::FakeShear;
using study_test::TempDir;

namespace {

void sweep(ResultsDb& db, const std::vector<std::string>& dims, const std::string& field_root = "") {
  dem::study::SweepRequest r;
  r.dimensions = dem::study::parse_dimensions(dims);
  const auto plan = dem::study::build_plan(dem::study::parse_campaign(study_test::small_campaign_json()), r, "test");
  FakeShear fake;
  dem::study::SweepOptions o;
  o.cores = 2;
  o.field_root = field_root;
  const auto id = db.ensure_campaign("sweep", plan.campaign_name, plan.campaign_spec, "test");
  REQUIRE(dem::study::run_sweep(db, id, plan.runs, fake.runner(), o).exit_code() == 0);
}

// A real PNG with some drawing in it: the signature, a plausible size, and its pixel size.
std::pair<int, int> check_png(const std::string& path) {
  INFO(path);
  REQUIRE(std::filesystem::exists(path));
  CHECK(std::filesystem::file_size(path) > 10'000);
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  CHECK(std::string(sig, 8) == std::string("\x89PNG\r\n\x1a\n", 8));
  cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
  REQUIRE(cairo_surface_status(s) == CAIRO_STATUS_SUCCESS);
  const std::pair<int, int> size{cairo_image_surface_get_width(s), cairo_image_surface_get_height(s)};
  cairo_surface_destroy(s);
  return size;
}

}  // namespace

TEST_CASE("study plot draws Fig. 4 with one panel per alpha, Fig. 5, failures and CST ratio against alpha",
          "[study][plot]") {
  TempDir dir;
  ResultsDb db(dir.file("dem.sqlite"));
  sweep(db, {"alpha=0,5,10,20", "seed=1,2,3"});
  dem::study::PlotOptions o;
  o.out_dir = dir.file("figures");
  o.campaign = "test-alpha";
  const auto out = dem::study::write_study_plots(db, o);
  REQUIRE(out.written.size() == 4);
  CHECK(out.groups.size() == 1);
  CHECK(out.groups[0].runs == 12);
  CHECK(out.written[0] == dir.file("figures/fig4_shear_stress_failures.png"));
  CHECK(out.written[1] == dir.file("figures/fig5_strength_vs_alpha.png"));
  CHECK(out.written[2] == dir.file("figures/failures_vs_alpha.png"));
  CHECK(out.written[3] == dir.file("figures/cst_ratio_vs_alpha.png"));
  // Fig. 4: four panels of 700 x 480 in two columns, under a title.
  const auto [w4, h4] = check_png(out.written[0]);
  CHECK(w4 == 1400);
  CHECK(h4 > 960);
  for (std::size_t k = 1; k < out.written.size(); ++k) {
    const auto [w, h] = check_png(out.written[k]);
    CHECK(w == 900);
    CHECK(h == 600);
  }
  CHECK(out.field_pictures.empty());

  // Only two alphas: two panels side by side.
  TempDir other;
  ResultsDb db2(other.file("dem.sqlite"));
  sweep(db2, {"alpha=0,20", "seed=1"});
  o.out_dir = other.file("figures");
  const auto two = dem::study::write_study_plots(db2, o);
  const auto [w2, h2] = check_png(two.written[0]);
  CHECK(w2 == 1400);
  CHECK(h2 < 960);

  // One alpha: a single chart.
  TempDir single;
  ResultsDb db3(single.file("dem.sqlite"));
  sweep(db3, {"alpha=10", "seed=1,2"});
  o.out_dir = single.file("figures");
  const auto one = dem::study::write_study_plots(db3, o);
  const auto [w1, h1] = check_png(one.written[0]);
  CHECK(w1 == 900);
  CHECK(h1 == 600);
}

TEST_CASE("runs that differ in normal stress are plotted as separate groups", "[study][plot]") {
  TempDir dir;
  ResultsDb db(dir.file("dem.sqlite"));
  sweep(db, {"alpha=0,10", "normal_stress=0.1e6,0.3e6", "seed=1,2"});
  dem::study::PlotOptions o;
  o.out_dir = dir.file("figures");
  const auto out = dem::study::write_study_plots(db, o);
  REQUIRE(out.groups.size() == 2);
  CHECK(out.groups[0].label == "normal_stress=100000");
  CHECK(out.groups[1].label == "normal_stress=300000");
  CHECK(out.groups[0].runs == 4);
  REQUIRE(out.written.size() == 8);
  CHECK(out.written[0] == dir.file("figures/fig4_shear_stress_failures_1.png"));
  CHECK(out.written[4] == dir.file("figures/fig4_shear_stress_failures_2.png"));
  for (const auto& p : out.written) check_png(p);
}

TEST_CASE("study plot lists the engine's field pictures and refuses an empty campaign", "[study][plot][cli]") {
  TempDir dir;
  const std::string db_path = dir.file("dem.sqlite");
  {
    ResultsDb db(db_path);
    sweep(db, {"alpha=0,10", "seed=1"}, dir.file("fields"));
  }
  const auto r = study_test::cli({"plot", "--db", db_path, "--out", dir.file("figs")});
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Contains(dir.file("figs/fig5_strength_vs_alpha.png")));
  CHECK_THAT(r.out, Contains("field pictures (Figs 6-9)") && Contains("bond_breakage.png") && Contains("final.vtk"));
  CHECK_THAT(r.out, !Contains("(missing)"));
  CHECK(std::filesystem::exists(dir.file("figs/cst_ratio_vs_alpha.png")));

  const auto none = study_test::cli({"plot", "--db", db_path, "--campaign", "other", "--out", dir.file("x")});
  CHECK(none.code == 1);
  CHECK_THAT(none.err, Contains("no complete direct shear runs in campaign 'other'"));
}
