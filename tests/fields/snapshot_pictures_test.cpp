// Figs 6-9 style pictures: what each picture holds (lines per contact above the force
// threshold, widths by |F_n|, crosses along the principal axes, bonds by state, breakages by
// type, joint particles), and the PNG files: signature, size, pixels where the picture says.
#include <catch2/catch.hpp>

#include <cairo.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

#include "field_scenes.hpp"
#include "engine/fields/snapshot_pictures.hpp"
#include "engine/fields/vtk_writer.hpp"

using namespace dem;
using namespace dem::fields;
using namespace fields_test;
namespace pc = dem::fields::picture_colors;

namespace {

bool same(const plot::Color& a, const plot::Color& b) { return a.r == b.r && a.g == b.g && a.b == b.b && a.a == b.a; }

std::size_t count_color(const std::vector<plot::Segment>& s, const plot::Color& c) {
  return static_cast<std::size_t>(std::count_if(s.begin(), s.end(), [&](const plot::Segment& x) { return same(x.color, c); }));
}

struct Png {
  int width = 0, height = 0;
  cairo_surface_t* surface = nullptr;
  explicit Png(const std::string& path) {
    surface = cairo_image_surface_create_from_png(path.c_str());
    if (cairo_surface_status(surface) == CAIRO_STATUS_SUCCESS) {
      width = cairo_image_surface_get_width(surface);
      height = cairo_image_surface_get_height(surface);
    }
  }
  ~Png() { cairo_surface_destroy(surface); }
  Png(const Png&) = delete;
  Png& operator=(const Png&) = delete;
  // RGB of pixel (x, y), each 0..255.
  std::array<int, 3> at(double x, double y) const {
    cairo_surface_flush(surface);
    const unsigned char* data = cairo_image_surface_get_data(surface);
    const int stride = cairo_image_surface_get_stride(surface);
    const auto px = *reinterpret_cast<const std::uint32_t*>(data + static_cast<int>(y) * stride + 4 * static_cast<int>(x));
    return {static_cast<int>((px >> 16) & 0xff), static_cast<int>((px >> 8) & 0xff), static_cast<int>(px & 0xff)};
  }
};

bool near(const std::array<int, 3>& px, const plot::Color& c, int tolerance = 12) {
  return std::abs(px[0] - static_cast<int>(std::lround(255 * c.r))) <= tolerance &&
         std::abs(px[1] - static_cast<int>(std::lround(255 * c.g))) <= tolerance &&
         std::abs(px[2] - static_cast<int>(std::lround(255 * c.b))) <= tolerance;
}

bool png_signature(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  return in.gcount() == 8 && std::string(sig, 8) == std::string("\x89PNG\r\n\x1a\n", 8);
}
}  // namespace

TEST_CASE("the four pictures of a bonded lattice hold its contacts, stresses, bonds and breakages", "[pictures]") {
  Simulation sim = broken_lattice();
  REQUIRE(!sim.failures().empty());
  const std::vector<ContactSnapshot> contacts = sim.contacts();
  const Particles& p = sim.particles();

  PictureOptions o;
  o.force_percentile = 0.0;
  o.title = "lattice";
  const SnapshotPictures pics = snapshot_pictures(sim, o);

  SECTION("particles: faint disks, joint particles in their own colour") {
    for (const plot::FieldPicture* pic : {&pics.force_chains, &pics.principal_stress, &pics.bonds, &pics.breakages}) {
      REQUIRE(pic->disks.size() == p.size());
      CHECK(pic->title.rfind("lattice: ", 0) == 0);
      const auto joint = std::count_if(pic->disks.begin(), pic->disks.end(),
                                       [](const plot::Disk& d) { return same(d.fill, pc::joint); });
      CHECK(static_cast<std::size_t>(joint) == static_cast<std::size_t>(std::count(p.group.begin(), p.group.end(), ParticleGroup::joint)));
      CHECK(joint == 8);
      CHECK(std::any_of(pic->legend.begin(), pic->legend.end(), [](const plot::LegendEntry& e) { return e.label == "joint particles"; }));
    }
  }

  SECTION("force chains: one line per loaded contact, width growing with |Fn|, tension red") {
    std::size_t loaded = 0, tensile = 0;
    double fmax = 0;
    for (const auto& c : contacts) {
      loaded += c.fn != 0;
      tensile += c.fn < 0;
      fmax = std::max(fmax, std::abs(c.fn));
    }
    const auto& s = pics.force_chains.segments;
    CHECK(s.size() == loaded);
    CHECK(count_color(s, pc::tension) == tensile);
    CHECK(count_color(s, pc::compression) == loaded - tensile);
    REQUIRE(!s.empty());
    CHECK(s.back().width_px == Approx(o.max_force_width_px));  // thin under thick; the widest is the largest force
    CHECK(std::is_sorted(s.begin(), s.end(), [](const auto& a, const auto& b) { return a.width_px < b.width_px; }));
    // A line's width is proportional to |Fn| to within one quantisation level.
    for (const auto& c : contacts) {
      if (c.fn == 0) continue;
      const double xi = p.x[c.i], yi = p.y[c.i];
      const auto it = std::find_if(s.begin(), s.end(), [&](const plot::Segment& g) { return g.x0 == xi && g.y0 == yi && g.x1 == xi - c.branch_x && g.y1 == yi - c.branch_y; });
      REQUIRE(it != s.end());
      const double ideal = o.max_force_width_px * std::abs(c.fn) / fmax;
      CHECK(it->width_px >= std::max(o.min_force_width_px, ideal) - 1e-12);
      CHECK(it->width_px <= std::max(o.min_force_width_px, ideal + o.max_force_width_px / 16) + 1e-12);
    }
    // The force threshold drops the weaker half.
    PictureOptions half = o;
    half.force_percentile = 0.5;
    const auto fewer = snapshot_pictures(sim, half).force_chains.segments.size();
    CHECK(fewer <= loaded / 2 + 2);
    CHECK(fewer >= loaded / 2 - 2);
  }

  SECTION("bonds: intact grey, every failed bond red on top") {
    std::size_t intact = 0;
    for (const auto& c : contacts) intact += c.bond == BondState::intact;
    std::set<std::pair<std::int32_t, std::int32_t>> failed;
    for (const auto& f : sim.failures()) failed.insert({std::min(f.id_i, f.id_j), std::max(f.id_i, f.id_j)});
    REQUIRE(!failed.empty());
    CHECK(intact == sim.bond_count(BondState::intact));
    CHECK(count_color(pics.bonds.segments, pc::intact_bond) == intact);
    CHECK(count_color(pics.bonds.segments, pc::broken_bond) == failed.size());
    CHECK(pics.bonds.segments.size() == intact + failed.size());
    CHECK(same(pics.bonds.segments.back().color, pc::broken_bond));  // drawn on top
    // A broken bond joins the current centres of its two particles.
    const auto idx = p.index_of_id();
    const auto [a, b] = *failed.begin();
    const double xa = p.x[idx[a]], ya = p.y[idx[a]], xb = p.x[idx[b]], yb = p.y[idx[b]];
    CHECK(std::any_of(pics.bonds.segments.begin(), pics.bonds.segments.end(), [&](const plot::Segment& g) {
      return same(g.color, pc::broken_bond) && g.x0 == xa && g.y0 == ya && g.x1 == Approx(xb) && g.y1 == Approx(yb);
    }));
  }

  SECTION("breakages: a dot per failure, coloured by type, with counts in the legend") {
    const auto& f = sim.failures();
    REQUIRE(pics.breakages.markers.size() == f.size());
    const auto counts = sim.failure_counts();
    for (std::size_t t = 1; t < 5; ++t) {
      const auto n = std::count_if(pics.breakages.markers.begin(), pics.breakages.markers.end(),
                                   [&](const plot::Marker& m) { return same(m.color, pc::failure[t]); });
      CHECK(static_cast<std::size_t>(n) == counts[t]);
      const std::string label = std::string(t == 1 ? "tensile" : t == 2 ? "compressive" : t == 3 ? "TST" : "CST") +
                                " (" + std::to_string(counts[t]) + ")";
      CHECK(std::any_of(pics.breakages.legend.begin(), pics.breakages.legend.end(),
                        [&](const plot::LegendEntry& e) { return e.label == label && same(e.color, pc::failure[t]); }));
    }
    for (const auto& m : pics.breakages.markers)
      CHECK(std::any_of(f.begin(), f.end(), [&](const BondFailure& b) { return b.x == m.x && b.y == m.y; }));
  }

  SECTION("stress crosses: two segments per stressed particle, centred on it") {
    const auto& s = pics.principal_stress.segments;
    REQUIRE(!s.empty());
    CHECK(s.size() <= 2 * p.size());
    for (const auto& g : s) {
      const double cx = 0.5 * (g.x0 + g.x1), cy = 0.5 * (g.y0 + g.y1);
      bool centred = false;
      for (std::size_t k = 0; k < p.size() && !centred; ++k)
        centred = std::abs(cx - p.x[k]) < 1e-12 && std::abs(cy - p.y[k]) < 1e-12;
      CHECK(centred);
    }
  }
}

TEST_CASE("breakages of all four types get their own colours, CST blue and TST red as in the paper", "[pictures]") {
  Simulation sim = relaxing_block(DEM_TEST_DATA "/scene_3000.txt");
  const auto counts = sim.failure_counts();
  const SnapshotPictures pics = snapshot_pictures(sim);
  const auto& markers = pics.breakages.markers;
  CHECK(markers.size() == sim.failures().size());
  for (std::size_t t = 1; t < 5; ++t) {
    REQUIRE(counts[t] > 0);
    CHECK(static_cast<std::size_t>(std::count_if(markers.begin(), markers.end(), [&](const plot::Marker& m) {
            return same(m.color, pc::failure[t]);
          })) == counts[t]);
  }
  CHECK(pc::failure[static_cast<int>(BondFailureType::cst)].b > 0.8);  // blue
  CHECK(pc::failure[static_cast<int>(BondFailureType::tst)].r > 0.8);  // red
  // The four colours differ.
  for (int a = 1; a < 5; ++a)
    for (int b = a + 1; b < 5; ++b) CHECK(!same(pc::failure[a], pc::failure[b]));
  // Compressed broken bonds and the opened ones: one red line per failed pair.
  CHECK(count_color(pics.bonds.segments, pc::broken_bond) <= sim.failures().size());
  CHECK(count_color(pics.bonds.segments, pc::broken_bond) >= sim.bond_count(BondState::broken));
}

TEST_CASE("a disk squeezed along 30 degrees gets a compressive stress cross along 30 degrees", "[pictures]") {
  const double r = 0.5e-3, delta = 2e-6, theta = std::numbers::pi / 6;
  const double a = 2 * r - delta;
  Particles p;
  for (int k = -1; k <= 1; ++k) p.add(k * a * std::cos(theta), k * a * std::sin(theta), r, 2700, 1);
  Simulation sim(p, Domain::open(), rock_law(false), settings());
  PictureOptions o;
  o.stress_percentile = 0;
  const auto s = snapshot_pictures(sim, o).principal_stress.segments;
  // Three particles with one non-zero principal value each (minor = 0 gives no segment).
  REQUIRE(s.size() == 3);
  for (const auto& g : s) {
    CHECK(same(g.color, pc::stress_compression));
    const double angle = std::atan2(g.y1 - g.y0, g.x1 - g.x0);
    CHECK(std::abs(std::sin(angle - theta)) < 1e-9);
  }
  // The middle disk carries twice the stress of an end disk: its segment is twice as long
  // (unless capped).
  std::vector<double> len;
  for (const auto& g : s) len.push_back(std::hypot(g.x1 - g.x0, g.y1 - g.y0));
  std::sort(len.begin(), len.end());
  CHECK(len[0] == Approx(len[1]));
  CHECK(len[2] == Approx(2 * len[0]));
}

TEST_CASE("snapshot PNG files are complete pictures, written atomically", "[pictures][png]") {
  Simulation sim = broken_lattice();
  TempDir dir;
  PictureOptions o;
  o.force_percentile = 0.0;
  const std::vector<std::string> paths = write_snapshot_pictures(sim, dir.file("lat"), o);
  const std::vector<std::string> expected = {dir.file("lat_force_chains.png"), dir.file("lat_principal_stress.png"),
                                             dir.file("lat_bonds.png"), dir.file("lat_breakages.png"),
                                             dir.file("lat_grid.png")};
  REQUIRE(paths == expected);
  for (const auto& path : paths) {
    INFO(path);
    REQUIRE(std::filesystem::exists(path));
    CHECK(png_signature(path));
    CHECK(std::filesystem::file_size(path) > 10000);
    Png img(path);
    CHECK(img.width == (path == expected.back() ? 2 * o.grid_panel_width_px : o.width_px));
    CHECK(img.height > 300);
  }
  // Nothing but the five pictures in the folder.
  CHECK(dir.names().size() == 5);

  // Pixels where the pictures say: the widest force chain line and the top breakage dot.
  const SnapshotPictures pics = snapshot_pictures(sim, o);
  {
    const plot::FieldLayout L = plot::field_layout(pics.force_chains, o.width_px);
    const plot::Segment& g = pics.force_chains.segments.back();
    Png img(expected[0]);
    CHECK(near(img.at(L.px(0.5 * (g.x0 + g.x1)), L.py(0.5 * (g.y0 + g.y1))), g.color));
  }
  {
    const plot::FieldLayout L = plot::field_layout(pics.breakages, o.width_px);
    const plot::Marker& m = pics.breakages.markers.back();
    Png img(expected[3]);
    CHECK(near(img.at(L.px(m.x), L.py(m.y)), m.color));
    // Far from the failures (bottom left) the top right particle shows plain.
    const Particles& p = sim.particles();
    std::size_t far = 0;
    for (std::size_t k = 1; k < p.size(); ++k)
      if (p.x[k] + p.y[k] > p.x[far] + p.y[far]) far = k;
    CHECK(near(img.at(L.px(p.x[far]), L.py(p.y[far])), pc::rock, 3));
  }

  // Only the grid when asked; a missing folder is an error naming the file.
  PictureOptions grid_only = o;
  grid_only.single_pictures = false;
  CHECK(write_snapshot_pictures(sim, dir.file("g"), grid_only) == std::vector<std::string>{dir.file("g_grid.png")});
  CHECK_THROWS_WITH(write_snapshot_pictures(sim, dir.file("missing/x"), o), Catch::Matchers::Contains("missing/x_force_chains.png"));
  CHECK(dir.names().size() == 6);
}

TEST_CASE("picture options out of range are rejected", "[pictures][errors]") {
  Simulation sim = broken_lattice(4, 2);
  PictureOptions o;
  o.force_percentile = 1.5;
  CHECK_THROWS_AS(snapshot_pictures(sim, o), std::invalid_argument);
  o = {};
  o.width_px = 0;
  CHECK_THROWS_AS(snapshot_pictures(sim, o), std::invalid_argument);
  o = {};
  o.marker_px = -1;
  CHECK_THROWS_AS(snapshot_pictures(sim, o), std::invalid_argument);
}

// Timing of the snapshot writers on the 30000-particle benchmark packing with bonds, echelon
// joints and failures. Hidden: run with `fields_unit_tests "[.bench]"`; set
// DEM_FIELDS_BENCH_OUT to keep the files.
TEST_CASE("snapshot writing time at 30000 particles", "[.bench]") {
  const char* scene = std::getenv("DEM_FIELDS_BENCH_SCENE");
  const std::string path = scene ? scene : DEM_SOURCE_DIR "/../shared/bench/scene_30000.txt";
  if (!std::filesystem::exists(path)) {
    WARN("no scene file " << path);
    return;
  }
  const ParticleFile f = read_particle_file(path);
  const double box = f.periodic_box->length_x();
  // Three parallel inclined joints in echelon (bands of joint particles), as in the paper.
  auto in_joint = [box](double x, double y) {
    const double c = std::cos(0.5), s = std::sin(0.5);
    for (int k = -1; k <= 1; ++k) {
      const double cx = 0.5 * box + k * 0.25 * box, cy = 0.5 * box;
      const double u = (x - cx) * c + (y - cy) * s, v = -(x - cx) * s + (y - cy) * c;
      if (std::abs(u) < 0.1 * box && std::abs(v) < 0.004 * box) return true;
    }
    return false;
  };
  Particles p;
  for (std::size_t k = 0; k < f.x.size(); ++k)
    p.add(f.x[k], f.y[k], f.r[k], 2700, 1, in_joint(f.x[k], f.y[k]) ? ParticleGroup::joint : ParticleGroup::rock);
  SimulationSettings s = settings(1e-8, 1.0, 0.3);
  Simulation sim(p, Domain::open(), rock_law(true, 1.0, 1.5), s);
  const std::vector<ParticleGroup> group = p.group;
  sim.install_bonds(0.0, [&](std::int32_t a, std::int32_t b) {
    return group[a] == ParticleGroup::rock && group[b] == ParticleGroup::rock;
  });
  sim.set_time_step(0.2 * sim.critical_time_step());
  Wall piston = make_wall("piston", Vec2(-0.01, box + 0.5e-3), Vec2(box + 0.01, box + 0.5e-3), Vec2(0, 0));
  piston.velocity = Vec2(0, -2.0);
  sim.add_wall(piston);
  sim.add_wall(make_wall("floor", Vec2(-0.01, -0.5e-3), Vec2(box + 0.01, -0.5e-3), Vec2(0, 1)));
  sim.advance(1500);

  const char* keep = std::getenv("DEM_FIELDS_BENCH_OUT");
  TempDir dir;
  const std::string stem = keep ? std::string(keep) + "/bench" : dir.file("bench");
  using clock = std::chrono::steady_clock;
  auto seconds = [](clock::time_point a, clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };

  const auto t0 = clock::now();
  const auto contacts = sim.contacts();
  const auto t1 = clock::now();
  const auto stresses = particle_stresses(sim);
  const auto t2 = clock::now();
  const VtkSnapshotPaths vtk = write_snapshot_vtk(sim, stem);
  const auto t3 = clock::now();
  const SnapshotPictures pics = snapshot_pictures(sim);
  const auto t4 = clock::now();
  PictureOptions singles;
  singles.grid = false;
  write_snapshot_pictures(sim, stem, singles);
  const auto t5 = clock::now();
  PictureOptions grid;
  grid.single_pictures = false;
  write_snapshot_pictures(sim, stem, grid);
  const auto t6 = clock::now();

  std::printf("snapshot of %zu particles, %zu contacts, %zu intact / %zu broken bonds, %zu failures\n", sim.particles().size(),
              contacts.size(), sim.bond_count(BondState::intact), sim.bond_count(BondState::broken), sim.failures().size());
  std::printf("  contacts()                 %8.3f s\n", seconds(t0, t1));
  std::printf("  particle_stresses(sim)     %8.3f s\n", seconds(t1, t2));
  std::printf("  write_snapshot_vtk         %8.3f s  (%.1f + %.1f + %.1f MB)\n", seconds(t2, t3),
              std::filesystem::file_size(vtk.particles) / 1e6, std::filesystem::file_size(vtk.contacts) / 1e6,
              std::filesystem::file_size(vtk.failures) / 1e6);
  std::printf("  snapshot_pictures (build)  %8.3f s  (segments %zu / %zu / %zu, markers %zu)\n", seconds(t3, t4),
              pics.force_chains.segments.size(), pics.principal_stress.segments.size(), pics.bonds.segments.size(),
              pics.breakages.markers.size());
  std::printf("  four single PNGs (1200 px) %8.3f s\n", seconds(t4, t5));
  std::printf("  2x2 grid PNG (800 px)      %8.3f s\n", seconds(t5, t6));
  // Each picture alone, and without the particles, at 1200 px.
  const char* names[4] = {"force chains", "principal stress", "bonds", "breakages"};
  const auto all = pics.all();
  for (int k = 0; k < 4; ++k) {
    plot::FieldPicture bare = all[k];
    bare.disks.clear();
    const auto a = clock::now();
    plot::write_field_png(all[k], stem + "_timing.png", 1200);
    const auto b = clock::now();
    plot::write_field_png(bare, stem + "_timing.png", 1200);
    const auto c = clock::now();
    std::printf("  %-17s PNG %8.3f s, without disks %8.3f s\n", names[k], seconds(a, b), seconds(b, c));
  }
  std::filesystem::remove(stem + "_timing.png");
  CHECK(stresses.size() == sim.particles().size());
}

TEST_CASE("a few disks flung out of the sample do not widen the picture window, and the force and stress pictures have keys",
          "[pictures]") {
  HexScene hex = hex_lattice(30, 30, 0.5e-3, 1e-6);  // a 3 x 2.6 cm block of 900 disks
  double xmax = 0;
  for (std::size_t k = 0; k < hex.particles.size(); ++k) xmax = std::max(xmax, hex.particles.x[k] + 0.5e-3);
  hex.particles.add(0.2, 0.01, 0.5e-3, 2700, 1);  // one disk 17 cm to the right
  Simulation sim(hex.particles, Domain::open(), rock_law(false), settings());
  const SnapshotPictures pics = snapshot_pictures(sim);
  // The window is the block's with its 2 % margin, not stretched to the stray disk.
  CHECK(pics.force_chains.xmax < 1.1 * xmax);
  CHECK(pics.force_chains.xmax > xmax);
  // A handful of disks is not a few per mille: below 500 disks every one is in the window.
  HexScene small = hex_lattice(10, 10, 0.5e-3, 1e-6);
  small.particles.add(0.2, 0.01, 0.5e-3, 2700, 1);
  Simulation few(small.particles, Domain::open(), rock_law(false), settings());
  CHECK(snapshot_pictures(few).force_chains.xmax > 0.2);
  // The keys: three force widths (the widest at the largest force), two stress lengths.
  REQUIRE(pics.force_chains.line_keys.size() == 3);
  CHECK(pics.force_chains.line_keys[0].width_px == PictureOptions{}.max_force_width_px);
  CHECK(pics.force_chains.line_keys[0].width_px > pics.force_chains.line_keys[2].width_px);
  REQUIRE(pics.principal_stress.line_keys.size() == 2);
  CHECK(pics.principal_stress.line_keys[0].length == Approx(2 * pics.principal_stress.line_keys[1].length));
  CHECK_THAT(pics.principal_stress.line_keys[0].label, Catch::Matchers::Contains("MPa"));
}
