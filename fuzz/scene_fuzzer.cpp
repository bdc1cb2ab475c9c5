// The engine scene file parser (dem/scene/engine_scene.cpp) on arbitrary bytes.
#include "common/errors.hpp"
#include "common/json_file.hpp"
#include "dem/scene/engine_scene.hpp"
#include "fuzz/fuzz_target.hpp"

DEM_FUZZ_TARGET(scene) {
  try {
    (void)dem::scene::parse_engine_scene(dem::parse_json_strict(dem::fuzz::text(data, size), "scene"), "scene");
  } catch (const dem::InputError&) {
  }
  return 0;
}
