// Every committed fuzz input (fuzz/corpus/<target>/: the seeds and what fuzzing kept, crashes
// found included once fixed) through its target, in every build: a parser that crashes, throws
// anything but an input error, or a query guard that lets a write through fails here.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <string>

#include <catch2/catch.hpp>

int fuzz_campaign(const std::uint8_t*, std::size_t);
int fuzz_targets(const std::uint8_t*, std::size_t);
int fuzz_scene(const std::uint8_t*, std::size_t);
int fuzz_sweep_args(const std::uint8_t*, std::size_t);
int fuzz_query_guard(const std::uint8_t*, std::size_t);

TEST_CASE("every committed fuzz input goes through its target without a crash or an unexpected error", "[fuzz]") {
  const std::map<std::string, std::function<int(const std::uint8_t*, std::size_t)>> targets = {
      {"campaign", fuzz_campaign},     {"targets", fuzz_targets},         {"scene", fuzz_scene},
      {"sweep_args", fuzz_sweep_args}, {"query_guard", fuzz_query_guard}};
  for (const auto& [name, target] : targets) {
    const std::filesystem::path dir = std::filesystem::path(DEM_SOURCE_DIR) / "fuzz/corpus" / name;
    int inputs = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
      std::ifstream in(e.path(), std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)), {});
      INFO(e.path().string());
      CHECK(target(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()) == 0);
      ++inputs;
    }
    INFO(name);
    CHECK(inputs >= 3);
  }
}
