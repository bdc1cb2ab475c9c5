// docs/inputs.md is the text the schemas make: a changed field (name, unit, range, default,
// meaning) fails here until the page is made again with `dem inputs > docs/inputs.md`.
#include <filesystem>
#include <fstream>
#include <string>

#include <catch2/catch.hpp>

#include "engine/lab/inputs_reference.hpp"
#include "engine/lab/lab_registry.hpp"
#include "engine/lab/lab_test.hpp"
#include "engine/lab/micro_params.hpp"

using Catch::Matchers::Contains;

TEST_CASE("docs/inputs.md is what the schemas make", "[lab][schema]") {
  std::ifstream in(std::filesystem::path(DEM_SOURCE_DIR) / "docs/inputs.md");
  REQUIRE(in);
  const std::string page((std::istreambuf_iterator<char>(in)), {});
  CHECK(page == dem::lab::inputs_reference());  // else: dem inputs > docs/inputs.md
}

TEST_CASE("the input reference lists every field of every schema once, with its range", "[lab][schema]") {
  const std::string page = dem::lab::inputs_reference();
  for (const auto& f : dem::lab::micro_schema().fields()) CHECK_THAT(page, Contains("| `" + f.name + "` |"));
  for (const auto& f : dem::lab::lab_settings_schema().fields()) CHECK_THAT(page, Contains("| `" + f.name + "` |"));
  for (const auto& t : dem::lab::lab_tests()) {
    CHECK_THAT(page, Contains("## Test `" + t.name + "`"));
    for (const auto& n : t.spec_fields()) CHECK_THAT(page, Contains("| `" + n + "` |"));
  }
  CHECK_THAT(page, Contains("0.17 <= void_ratio <= 1"));
}

TEST_CASE("the JSON Schema files for editors hold every field with its range, choices and default", "[lab][schema]") {
  const auto schemas = dem::lab::input_json_schemas();
  REQUIRE(schemas.count("micro-parameters.schema.json") == 1);
  REQUIRE(schemas.count("lab-settings.schema.json") == 1);
  for (const auto& t : dem::lab::lab_tests()) REQUIRE(schemas.count(t.name + "-spec.schema.json") == 1);
  const auto& micro = schemas.at("micro-parameters.schema.json");
  CHECK(micro.at("additionalProperties") == false);
  for (const auto& f : dem::lab::micro_schema().fields()) CHECK(micro.at("properties").contains(f.name));
  // kn > 0 is an exclusive minimum; the envelope is one of its named readings; defaults are Table 1
  CHECK(micro.at("properties").at("kn").at("exclusiveMinimum") == 0.0);
  CHECK(micro.at("properties").at("kn").at("default") == 3.0e8);
  CHECK(micro.at("properties").at("envelope").at("enum") == nlohmann::json({"printed", "closed"}));
  const auto& lab = schemas.at("lab-settings.schema.json");
  CHECK(lab.at("properties").at("loading").at("enum") == nlohmann::json({"fixed", "adaptive", "adaptive_to_peak", "elastic_fast", "residual_fast"}));
}

TEST_CASE("docs/schemas holds the JSON Schema files the schemas make", "[lab][schema]") {
  for (const auto& [name, doc] : dem::lab::input_json_schemas()) {
    INFO(name << " (else: dem inputs --json-schema docs/schemas)");
    std::ifstream in(std::filesystem::path(DEM_SOURCE_DIR) / "docs/schemas" / name);
    REQUIRE(in);
    CHECK(nlohmann::json::parse(in) == doc);
  }
}
