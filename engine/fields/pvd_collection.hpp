#pragma once
// A ParaView data collection (.pvd) of a run's field snapshots: one <DataSet> per snapshot file,
// with the snapshot's time (the study uses the shear displacement in m, so ParaView's time slider
// walks along the shear) and its part (particles, contacts, failures, walls: each part one block
// across all times). The file is rewritten whole and atomically after every snapshot, so a run
// cut short still leaves a collection of what it wrote.
#include <string>
#include <vector>

namespace dem::fields {

struct PvdDataSet {
  double time = 0;
  std::string part;  // block name, e.g. "particles"
  std::string file;  // relative to the .pvd's folder
};

// The document (no I/O): parts numbered in order of first appearance, entries by time (stable).
std::string pvd_document(const std::vector<PvdDataSet>& datasets);

// The datasets of a document pvd_document wrote (a resumed run goes on with its collection);
// std::runtime_error for anything else.
std::vector<PvdDataSet> read_pvd_document(const std::string& text);

class PvdCollection {
 public:
  explicit PvdCollection(std::string path) : path_(std::move(path)) {}
  // The collection a run resumed from a checkpoint had begun: the datasets of the file at `path`
  // if there is one (std::runtime_error naming it if it is not a collection).
  static PvdCollection resumed(std::string path);

  // Adds the files of one snapshot at `time`; each file's part is the end of its name after the
  // last '_' without the extension ("peak_particles.vtp": "particles"). Paths are stored
  // relative to the .pvd's folder; a file already listed is listed again only once, at the new
  // time. Then rewrites the file. Throws std::runtime_error naming it.
  void add(double time, const std::vector<std::string>& files);

  const std::string& path() const { return path_; }
  const std::vector<PvdDataSet>& datasets() const { return datasets_; }

 private:
  std::string path_;
  std::vector<PvdDataSet> datasets_;
};

}  // namespace dem::fields
