#include "engine/fields/pvd_collection.hpp"

#include <algorithm>
#include <charconv>
#include <filesystem>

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
    datasets_.push_back(d);
  }
  write_file_atomically(path_, pvd_document(datasets_));
}

}  // namespace dem::fields
