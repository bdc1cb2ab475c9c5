// What a calibration hands over: the --json summary, calibrated.json (read back as MicroParams),
// atomic writes, the history chart and the Table 2-like table.
#include <filesystem>
#include <fstream>

#include <catch2/catch.hpp>

#include "calibrate/calibration.hpp"
#include "calibrate/fake_model.hpp"
#include "calibrate/report.hpp"
#include "calibrate_test_support.hpp"

using Catch::Matchers::Contains;
using calibrate_test::TempDir;
using namespace dem::calibrate;

namespace {

const CalibrationResult& calibrated() {
  static const CalibrationResult r = run_calibration(calibrate_test::basic_spec(), fake_macro_model());
  return r;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST_CASE("the --json summary has the four properties with target, DEM mean, scatter and error", "[calibrate][report]") {
  const CalibrationSpec spec = calibrate_test::basic_spec();
  const nlohmann::json j = summary_json(spec, calibrated());
  for (const char* p : {"E", "nu", "ucs", "tensile"}) {
    INFO(p);
    const auto& prop = j.at("properties").at(p);
    CHECK(prop.at("target").is_number());
    CHECK(prop.at("dem").is_number());
    CHECK(prop.at("scatter").is_number());
    CHECK(prop.at("rel_error").is_number());
    CHECK(std::fabs(prop.at("rel_error").get<double>()) <= 0.02);
  }
  CHECK(j.at("properties").size() == 4);
  CHECK(j.at("properties").at("E").at("target") == 0.28e9);  // SI
  CHECK(j.at("evaluations") == calibrated().history.size());
  CHECK(j.at("wall_s").is_number());
  CHECK(j.at("result") == "targets met");
  const auto& best = calibrated().history[static_cast<std::size_t>(*calibrated().best)];
  CHECK(j.at("properties").at("ucs").at("dem") == best.mean[2]);
}

TEST_CASE("calibrated.json holds every micro-parameter and the calibration metadata, and reads back",
          "[calibrate][report]") {
  TempDir dir;
  const CalibrationSpec spec = calibrate_test::basic_spec();
  const nlohmann::json j = calibrated_json(spec, calibrated());
  for (const auto& n : dem::lab::micro_param_names()) CHECK(j.at("parameters").contains(n));
  const auto& meta = j.at("calibration");
  CHECK(meta.at("targets").at("E").at("value") == 0.28e9);
  CHECK(meta.at("achieved").at("tensile").at("within_tolerance") == true);
  CHECK(meta.at("evaluations") == calibrated().history.size());
  CHECK(meta.at("result") == "targets met");
  CHECK(meta.at("free").size() == 6);

  const std::string path = dir.file("out/calibrated.json");
  write_file_atomic(path, j.dump(2));
  const auto p = load_calibrated(path);
  const auto& best = calibrated().history[static_cast<std::size_t>(*calibrated().best)].params;
  CHECK(dem::lab::to_json(p) == dem::lab::to_json(best));
  // a plain parameter object reads too
  write_file_atomic(dir.file("plain.json"), dem::lab::to_json(best).dump());
  CHECK(dem::lab::to_json(load_calibrated(dir.file("plain.json"))) == dem::lab::to_json(best));
}

TEST_CASE("no successful evaluation means nothing calibrated to write", "[calibrate][report]") {
  const CalibrationSpec spec = calibrate_test::basic_spec();
  CalibrationResult none;
  none.history.resize(2);
  CHECK_THROWS_WITH(calibrated_json(spec, none), Contains("no evaluation succeeded"));
  const auto j = summary_json(spec, none);
  CHECK(j.at("properties").at("E").at("dem").is_null());
}

TEST_CASE("atomic writes replace the file whole and leave no temporary behind", "[calibrate][report]") {
  TempDir dir;
  const std::string path = dir.file("a/b/c.json");
  write_file_atomic(path, "one");
  write_file_atomic(path, "two");
  CHECK(slurp(path) == "two");
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.file("a/b"))) {
    (void)e;
    ++files;
  }
  CHECK(files == 1);
}

TEST_CASE("the history chart is a PNG beside the output JSON", "[calibrate][report]") {
  TempDir dir;
  const std::string json_path = dir.file("results/calibrated.json");
  CHECK(chart_path_for(json_path) == dir.file("results/calibrated.png"));
  write_history_chart(calibrate_test::basic_spec(), calibrated(), chart_path_for(json_path));
  const std::string png = slurp(dir.file("results/calibrated.png"));
  REQUIRE(png.size() > 1000);
  CHECK(png.substr(1, 3) == "PNG");
}

TEST_CASE("the table lists target, DEM mean, seed scatter, error and tolerance for each property",
          "[calibrate][report]") {
  const std::string compact = summary_table(calibrate_test::basic_spec(), calibrated());
  CHECK_THAT(compact, Contains("Training (SE)") && Contains("0.28 GPa +-2%") && Contains("Result:      targets met"));
  for (std::size_t at = 0, next; at < compact.size(); at = next + 1) {  // fits 100 columns
    next = compact.find('\n', at);
    if (next == std::string::npos) next = compact.size();
    INFO(compact.substr(at, next - at));
    CHECK(next - at <= 100);
  }
  const std::string t = summary_table(calibrate_test::basic_spec(), calibrated(), true);
  CHECK_THAT(t, Contains("Young's modulus E") && Contains("Poisson ratio nu") && Contains("Compressive strength UCS") &&
                    Contains("Tensile strength"));
  CHECK_THAT(t, Contains("0.28 GPa") && Contains("2.16 MPa") && Contains("0.33 MPa"));
  CHECK_THAT(t, Contains("Seed scatter") && Contains("Error %") && Contains("yes (+-2 %)"));
  CHECK_THAT(t, Contains("Evaluations: ") && Contains("Wall time:") && Contains("Result:      targets met"));
}

TEST_CASE("a progress line shows the evaluation, the errors, the best so far and the ETA", "[calibrate][report]") {
  const auto& r = calibrated();
  Progress p;
  p.record = &r.history[1];
  p.best = &r.history[0];
  p.elapsed_s = 12.0;
  p.eta_s = 30.0;
  p.max_evaluations = 60;
  const std::string line = progress_line(p);
  CHECK_THAT(line, Contains("eval 2/60 scaling:") && Contains("E ") && Contains("tensile ") && Contains("best #1") &&
                       Contains("12.0 s") && Contains("ETA 30.0 s"));
}

TEST_CASE("a property whose seed scatter is too large for its tolerance is marked not resolved, with the seeds it needs",
          "[calibrate][report]") {
  CalibrationSpec spec = calibrate_test::basic_spec();
  spec.seeds = std::vector<std::uint64_t>{1, 2, 3};
  CalibrationResult r;
  EvaluationRecord e;
  e.ok = true;
  for (Property p : kProperties) {
    const auto k = static_cast<std::size_t>(p);
    e.mean[k] = spec.targets[k].value;
    e.scatter[k] = 0.01 * spec.targets[k].value;  // 1 % sd: se 0.58 %, within half of 2 %
    e.rel_error[k] = 0;
  }
  // The tensile strength as measured over 30 Brazilian seeds: 10.9 % sd, se 6.3 % with 3 seeds.
  const auto t = static_cast<std::size_t>(Property::tensile);
  e.scatter[t] = 0.109 * spec.targets[t].value;
  r.history.push_back(e);
  r.best = 0;
  const nlohmann::json j = summary_json(spec, r);
  CHECK(j["properties"]["E"]["resolved"] == true);
  CHECK(j["properties"]["E"]["seeds_to_resolve"] == 2);  // (2 x 1 / 2)^2 = 1, at least 2
  CHECK(j["properties"]["tensile"]["resolved"] == false);
  const double tol = spec.targets[t].tolerance;
  CHECK(j["properties"]["tensile"]["seeds_to_resolve"].get<long>() ==
        static_cast<long>(std::ceil((2 * 0.109 / tol) * (2 * 0.109 / tol))));
  const std::string table = summary_table(spec, r);
  CHECK_THAT(table, Contains("Not resolved by the training seeds") && Contains("tensile") && Contains("standard error 6.3 % over 3 seeds"));
  CHECK_THAT(table, !Contains("ucs      standard error"));
}
