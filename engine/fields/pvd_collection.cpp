#include "engine/fields/pvd_collection.hpp"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "common/atomic_file.hpp"
#include "engine/fields/vtk_writer.hpp"

namespace dem::fields {

namespace {

std::string xml_escaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string xml_unescaped(const std::string& s) {
  std::string out;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (s[k] != '&') {
      out += s[k];
      continue;
    }
    bool known = false;
    for (const auto& [entity, c] : {std::pair<const char*, char>{"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}})
      if (s.compare(k, std::strlen(entity), entity) == 0) {
        out += c;
        k += std::strlen(entity) - 1;
        known = true;
        break;
      }
    if (!known) throw std::runtime_error("an unknown XML entity in '" + s + "'");
  }
  return out;
}

// The value of attribute `name` in an element's text.
std::string attribute(const std::string& element, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const auto at = element.find(key);
  if (at == std::string::npos) throw std::runtime_error("a DataSet without " + name);
  const auto begin = at + key.size(), end = element.find('"', begin);
  if (end == std::string::npos) throw std::runtime_error("a DataSet with an unterminated " + name);
  return xml_unescaped(element.substr(begin, end - begin));
}

std::string number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

std::string pvd_document(const std::vector<PvdDataSet>& datasets) {
  std::vector<std::string> parts;
  for (const auto& d : datasets)
    if (std::find(parts.begin(), parts.end(), d.part) == parts.end()) parts.push_back(d.part);
  std::vector<PvdDataSet> sorted = datasets;
  std::stable_sort(sorted.begin(), sorted.end(), [](const PvdDataSet& a, const PvdDataSet& b) { return a.time < b.time; });
  std::string s =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
      "  <Collection>\n";
  for (const auto& d : sorted) {
    const auto part = std::find(parts.begin(), parts.end(), d.part) - parts.begin();
    s += "    <DataSet timestep=\"" + number(d.time) + "\" group=\"\" part=\"" + std::to_string(part) + "\" name=\"" +
         xml_escaped(d.part) + "\" file=\"" + xml_escaped(d.file) + "\"/>\n";
  }
  s += "  </Collection>\n</VTKFile>\n";
  return s;
}

std::vector<PvdDataSet> read_pvd_document(const std::string& text) {
  if (text.find("<VTKFile type=\"Collection\"") == std::string::npos) throw std::runtime_error("not a ParaView collection");
  std::vector<PvdDataSet> out;
  for (std::size_t at = text.find("<DataSet "); at != std::string::npos; at = text.find("<DataSet ", at + 1)) {
    const auto end = text.find("/>", at);
    if (end == std::string::npos) throw std::runtime_error("an unterminated DataSet");
    const std::string element = text.substr(at, end - at);
    PvdDataSet d;
    const std::string time = attribute(element, "timestep");
    const auto parsed = std::from_chars(time.data(), time.data() + time.size(), d.time);
    if (parsed.ec != std::errc() || parsed.ptr != time.data() + time.size())
      throw std::runtime_error("a DataSet with timestep '" + time + "'");
    d.part = attribute(element, "name");
    d.file = attribute(element, "file");
    out.push_back(std::move(d));
  }
  return out;
}

PvdCollection PvdCollection::resumed(std::string path) {
  PvdCollection c(std::move(path));
  std::error_code ec;
  if (!std::filesystem::exists(c.path_, ec)) return c;
  const std::optional<std::string> text = read_whole_file(c.path_);
  try {
    if (!text) throw std::runtime_error("cannot be read");
    c.datasets_ = read_pvd_document(*text);
  } catch (const std::exception& e) {
    throw std::runtime_error(c.path_ + ": " + e.what());
  }
  return c;
}

void PvdCollection::add(double time, const std::vector<std::string>& files) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::path(path_).parent_path();
  for (const auto& f : files) {
    const std::string stem = fs::path(f).stem().string();
    const auto underscore = stem.rfind('_');
    PvdDataSet d;
    d.time = time;
    d.part = underscore == std::string::npos ? stem : stem.substr(underscore + 1);
    d.file = (folder.empty() ? fs::path(f) : fs::path(f).lexically_relative(folder)).generic_string();
    std::erase_if(datasets_, [&](const PvdDataSet& e) { return e.file == d.file; });
    datasets_.push_back(d);
  }
  write_file_atomically(path_, pvd_document(datasets_));
}

}  // namespace dem::fields
