#include "store/run_result_codec.hpp"

#include "common/byte_codec.hpp"

#include <cstdint>
#include <stdexcept>

namespace dem::store {

namespace {

constexpr std::uint32_t kMagic = 0x52524431;  // "RRD1"

}  // namespace

std::string encode_run_result(const RunResult& r) {
  ByteWriter w;
  w.put(kMagic);
  w.put(r.wall_s);
  w.put(r.particles);
  w.put(r.steps);
  w.put(static_cast<std::int64_t>(r.threads));
  w.put(static_cast<std::uint64_t>(r.outcomes.size()));
  for (const auto& [name, value] : r.outcomes) {
    w.put_text(name);
    w.put(value);
  }
  w.put(static_cast<std::uint64_t>(r.series.size()));
  for (const SeriesData& s : r.series) {
    if (s.x.size() != s.y.size())
      throw std::runtime_error("run result: series '" + s.name + "' has " + std::to_string(s.x.size()) +
                               " x values but " + std::to_string(s.y.size()) + " y values");
    w.put_text(s.name);
    w.put(static_cast<std::uint64_t>(s.x.size()));
    for (double v : s.x) w.put(v);
    for (double v : s.y) w.put(v);
  }
  w.put(static_cast<std::uint64_t>(r.events.size()));
  for (const EventRow& e : r.events) {
    w.put(e.step);
    for (double v : {e.time, e.displacement, e.x, e.y, e.f, e.fn, e.fs, e.m}) w.put(v);
    w.put(e.particle_i);
    w.put(e.particle_j);
    w.put_text(e.type);
  }
  w.put(static_cast<std::uint64_t>(r.artifacts.size()));
  for (const ArtifactRow& a : r.artifacts) {
    w.put_text(a.label);
    w.put_text(a.kind);
    w.put_text(a.path);
  }
  return w.take();
}

RunResult decode_run_result(std::string_view bytes) {
  ByteReader in(bytes, "run result");
  if (in.get<std::uint32_t>("the header") != kMagic)
    throw std::runtime_error("run result: not an encoded run result (wrong header)");
  RunResult r;
  r.wall_s = in.get<double>("wall_s");
  r.particles = in.get<std::int64_t>("particles");
  r.steps = in.get<std::int64_t>("steps");
  r.threads = static_cast<int>(in.get<std::int64_t>("threads"));
  for (auto n = in.get_count("outcome", 16); n > 0; --n) {
    std::string name = in.get_text("an outcome name");
    r.outcomes[std::move(name)] = in.get<double>("an outcome value");
  }
  for (auto n = in.get_count("series", 16); n > 0; --n) {
    SeriesData s;
    s.name = in.get_text("a series name");
    const auto points = in.get_count("series point", 16);
    s.x.resize(points);
    s.y.resize(points);
    for (auto& v : s.x) v = in.get<double>("series x");
    for (auto& v : s.y) v = in.get<double>("series y");
    r.series.push_back(std::move(s));
  }
  for (auto n = in.get_count("event", 88); n > 0; --n) {
    EventRow e;
    e.step = in.get<std::int64_t>("an event");
    for (double* v : {&e.time, &e.displacement, &e.x, &e.y, &e.f, &e.fn, &e.fs, &e.m}) *v = in.get<double>("an event");
    e.particle_i = in.get<std::int32_t>("an event");
    e.particle_j = in.get<std::int32_t>("an event");
    e.type = in.get_text("an event type");
    r.events.push_back(std::move(e));
  }
  for (auto n = in.get_count("artifact", 24); n > 0; --n) {
    ArtifactRow a;
    a.label = in.get_text("an artifact");
    a.kind = in.get_text("an artifact");
    a.path = in.get_text("an artifact");
    r.artifacts.push_back(std::move(a));
  }
  if (!in.done()) throw std::runtime_error("run result: bytes left over after the last artifact");
  return r;
}

}  // namespace dem::store
