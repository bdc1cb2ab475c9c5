#include "engine/fields/vtk_writer.hpp"

#include <unistd.h>

#include <atomic>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace dem::fields {

namespace {

static_assert(std::endian::native == std::endian::little, "the binary VTK files say LittleEndian");

// A VTK XML document: markup, data arrays as ASCII (shortest round-trip form, ten numbers to a
// line) or as raw appended binary, FieldData always ASCII.
class Doc {
 public:
  explicit Doc(VtkEncoding encoding) : binary_(encoding == VtkEncoding::binary) {}

  std::string s;

  void raw(std::string_view t) { s.append(t); }
  void num(double v) {
    if (!std::isfinite(v)) v = std::isnan(v) ? 0.0 : std::copysign(1e300, v);  // VTK's ASCII reader rejects nan/inf
    if (in_block_) return put_binary(v);
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    put(buf, r.ptr);
  }
  void num(std::int64_t v) {
    if (in_block_) return put_binary(v);
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    put(buf, r.ptr);
  }
  // A number inside markup (attribute values): no separator, no line count.
  void attr(std::size_t v) {
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    s.append(buf, r.ptr);
  }
  void end_line() {
    if (count_ > 0) s.push_back('\n');
    count_ = 0;
  }

  // <DataArray ...> values </DataArray>, or in binary an empty element pointing into the
  // appended block. FieldData arrays (tuple_count) say how long they are and stay ASCII.
  template <class F>
  void array(const char* type, const char* name, int components, std::size_t tuples, F&& value_of,
             bool tuple_count = false) {
    raw("        <DataArray type=\"");
    raw(type);
    raw("\" Name=\"");
    raw(name);
    raw("\"");
    if (tuple_count) {
      raw(" NumberOfTuples=\"");
      attr(tuples);
      raw("\"");
    }
    if (components != 1) {
      raw(" NumberOfComponents=\"");
      attr(static_cast<std::size_t>(components));
      raw("\"");
    }
    if (binary_ && !tuple_count) {
      raw(" format=\"appended\" offset=\"");
      attr(appended_.size());
      raw("\"/>\n");
      type_ = type_of(type);
      block_.clear();
      in_block_ = true;
      for (std::size_t k = 0; k < tuples; ++k) value_of(k);
      in_block_ = false;
      append_raw(static_cast<std::uint64_t>(block_.size()), appended_);
      appended_.append(block_);
      return;
    }
    raw(" format=\"ascii\">\n");
    count_ = 0;
    for (std::size_t k = 0; k < tuples; ++k) value_of(k);
    end_line();
    raw("        </DataArray>\n");
  }

  // A FieldData string array: each string as its character codes and a terminating 0 (VTK's
  // ASCII form of a vtkStringArray).
  void strings(const char* name, const std::vector<std::string>& values) {
    raw("        <DataArray type=\"String\" Name=\"");
    raw(name);
    raw("\" NumberOfTuples=\"");
    attr(values.size());
    raw("\" format=\"ascii\">\n");
    count_ = 0;
    for (const std::string& v : values) {
      for (unsigned char c : v) num(static_cast<std::int64_t>(c));
      num(std::int64_t{0});
    }
    end_line();
    raw("        </DataArray>\n");
  }

  // `names`: the category names of the file's integer codes (a FieldData string array).
  void header(const VtkStamp& st, const char* names_array = nullptr, const std::vector<std::string>& names = {}) {
    raw("<?xml version=\"1.0\"?>\n"
        "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
        "  <PolyData>\n"
        "    <FieldData>\n");
    array("Float64", "TimeValue", 1, 1, [&](std::size_t) { num(st.time); }, true);
    array("Int64", "Step", 1, 1, [&](std::size_t) { num(st.step); }, true);
    for (const auto& entry : st.values)
      array("Float64", entry.first.c_str(), 1, 1, [&](std::size_t) { num(entry.second); }, true);
    if (names_array) strings(names_array, names);
    raw("    </FieldData>\n");
  }
  void piece(std::size_t points, std::size_t verts, std::size_t lines) {
    raw("    <Piece NumberOfPoints=\"");
    attr(points);
    raw("\" NumberOfVerts=\"");
    attr(verts);
    raw("\" NumberOfLines=\"");
    attr(lines);
    raw("\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n");
  }
  void footer() {
    raw("    </Piece>\n"
        "  </PolyData>\n");
    if (binary_) {
      raw("  <AppendedData encoding=\"raw\">\n   _");
      s.append(appended_);
      raw("\n  </AppendedData>\n");
    }
    raw("</VTKFile>\n");
  }
  // Cells of `n` points each, numbered consecutively.
  void cells(const char* kind, std::size_t cells, int points_per_cell) {
    raw("      <");
    raw(kind);
    raw(">\n");
    array("Int64", "connectivity", 1, cells * points_per_cell, [&](std::size_t k) { num(static_cast<std::int64_t>(k)); });
    array("Int64", "offsets", 1, cells,
          [&](std::size_t k) { num(static_cast<std::int64_t>((k + 1) * points_per_cell)); });
    raw("      </");
    raw(kind);
    raw(">\n");
  }

 private:
  enum class Type { f64, i64, i32, u8 };
  static Type type_of(std::string_view t) {
    if (t == "Float64") return Type::f64;
    if (t == "Int64") return Type::i64;
    if (t == "Int32") return Type::i32;
    if (t == "UInt8") return Type::u8;
    throw std::logic_error("fields: no binary form for VTK type " + std::string(t));
  }
  template <class T>
  static void append_raw(T v, std::string& to) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    to.append(b, sizeof(T));
  }
  template <class V>
  void put_binary(V v) {
    switch (type_) {
      case Type::f64: append_raw(static_cast<double>(v), block_); break;
      case Type::i64: append_raw(static_cast<std::int64_t>(v), block_); break;
      case Type::i32: append_raw(static_cast<std::int32_t>(v), block_); break;
      case Type::u8: append_raw(static_cast<std::uint8_t>(v), block_); break;
    }
  }
  void put(const char* b, const char* e) {
    if (count_ > 0) s.push_back(' ');
    s.append(b, e);
    if (++count_ == 10) end_line();
  }

  bool binary_ = false, in_block_ = false;
  Type type_ = Type::f64;
  std::string block_, appended_;
  int count_ = 0;
};

}  // namespace

std::string particles_vtp(const Particles& p, const std::vector<Tensor2>& stresses,
                          const std::vector<ContactSnapshot>& contacts, const VtkStamp& stamp, VtkEncoding encoding) {
  const std::size_t n = p.size();
  if (!stresses.empty() && stresses.size() != n)
    throw std::invalid_argument("fields: " + std::to_string(stresses.size()) + " stress tensors for " +
                                std::to_string(n) + " particles");
  std::vector<Tensor2> sym(n);
  std::vector<PrincipalStress> pr(n);
  for (std::size_t k = 0; k < n && !stresses.empty(); ++k) {
    sym[k] = stresses[k].symmetric();
    pr[k] = principal(stresses[k]);
  }
  std::vector<std::int64_t> coordination(n, 0);
  for (const ContactSnapshot& c : contacts) {
    if (!(c.overlap > 0 || c.bond == BondState::intact)) continue;
    if (c.i < 0 || c.j < 0 || static_cast<std::size_t>(c.i) >= n || static_cast<std::size_t>(c.j) >= n)
      throw std::invalid_argument("fields: contact refers to a particle index out of range");
    ++coordination[c.i];
    ++coordination[c.j];
  }
  const Tensor2 zero;
  auto stress = [&](std::size_t k) -> const Tensor2& { return stresses.empty() ? zero : stresses[k]; };

  Doc d(encoding);
  d.s.reserve(n * 400 + 1024);
  d.header(stamp, "group_names", {"rock", "joint"});
  d.piece(n, n, 0);
  d.raw("      <PointData Scalars=\"radius\" Vectors=\"velocity\" Tensors=\"stress\">\n");
  d.array("Float64", "radius", 1, n, [&](std::size_t k) { d.num(p.radius[k]); });
  d.array("Float64", "velocity", 3, n, [&](std::size_t k) {
    d.num(p.vx[k]);
    d.num(p.vy[k]);
    d.num(0.0);
  });
  d.array("Float64", "angular_velocity", 1, n, [&](std::size_t k) { d.num(p.omega[k]); });
  d.array("Int32", "id", 1, n, [&](std::size_t k) { d.num(static_cast<std::int64_t>(p.id[k])); });
  d.array("UInt8", "group", 1, n, [&](std::size_t k) { d.num(static_cast<std::int64_t>(p.group[k])); });
  d.array("Int32", "coordination", 1, n, [&](std::size_t k) { d.num(coordination[k]); });
  d.array("Float64", "stress", 9, n, [&](std::size_t k) {
    const Tensor2& s = stress(k);
    for (double v : {s.xx, s.xy, 0.0, s.yx, s.yy, 0.0, 0.0, 0.0, 0.0}) d.num(v);
  });
  d.array("Float64", "stress_xx", 1, n, [&](std::size_t k) { d.num(sym[k].xx); });
  d.array("Float64", "stress_yy", 1, n, [&](std::size_t k) { d.num(sym[k].yy); });
  d.array("Float64", "stress_xy", 1, n, [&](std::size_t k) { d.num(sym[k].xy); });
  d.array("Float64", "stress_major", 1, n, [&](std::size_t k) { d.num(pr[k].major); });
  d.array("Float64", "stress_minor", 1, n, [&](std::size_t k) { d.num(pr[k].minor); });
  d.array("Float64", "stress_mean", 1, n, [&](std::size_t k) { d.num(sym[k].mean()); });
  d.array("Float64", "major_direction", 3, n, [&](std::size_t k) {
    const Vec2 v = pr[k].major_direction();
    d.num(v.x());
    d.num(v.y());
    d.num(0.0);
  });
  d.array("Float64", "minor_direction", 3, n, [&](std::size_t k) {
    const Vec2 v = pr[k].minor_direction();
    d.num(v.x());
    d.num(v.y());
    d.num(0.0);
  });
  d.raw("      </PointData>\n");
  d.raw("      <Points>\n");
  d.array("Float64", "Points", 3, n, [&](std::size_t k) {
    d.num(p.x[k]);
    d.num(p.y[k]);
    d.num(0.0);
  });
  d.raw("      </Points>\n");
  d.cells("Verts", n, 1);
  d.footer();
  return std::move(d.s);
}

std::string contacts_vtp(const Particles& p, const std::vector<ContactSnapshot>& contacts, const VtkStamp& stamp,
                         VtkEncoding encoding) {
  const std::size_t m = contacts.size();
  for (const ContactSnapshot& c : contacts)
    if (c.i < 0 || c.j < 0 || static_cast<std::size_t>(c.i) >= p.size() || static_cast<std::size_t>(c.j) >= p.size())
      throw std::invalid_argument("fields: contact refers to a particle index out of range");
  Doc d(encoding);
  d.s.reserve(m * 300 + 1024);
  d.header(stamp, "bond_state_names", {"none", "intact", "broken"});
  d.piece(2 * m, 0, m);
  d.raw("      <CellData Scalars=\"fn\">\n");
  d.array("Int32", "i", 1, m, [&](std::size_t k) { d.num(static_cast<std::int64_t>(p.id[contacts[k].i])); });
  d.array("Int32", "j", 1, m, [&](std::size_t k) { d.num(static_cast<std::int64_t>(p.id[contacts[k].j])); });
  d.array("Float64", "fn", 1, m, [&](std::size_t k) { d.num(contacts[k].fn); });
  d.array("Float64", "fs", 1, m, [&](std::size_t k) { d.num(contacts[k].fs); });
  d.array("Float64", "m", 1, m, [&](std::size_t k) { d.num(contacts[k].m); });
  d.array("Float64", "fn_bond", 1, m, [&](std::size_t k) { d.num(contacts[k].fn_bond); });
  d.array("Float64", "fs_bond", 1, m, [&](std::size_t k) { d.num(contacts[k].fs_bond); });
  d.array("Float64", "m_bond", 1, m, [&](std::size_t k) { d.num(contacts[k].m_bond); });
  d.array("Float64", "overlap", 1, m, [&](std::size_t k) { d.num(contacts[k].overlap); });
  d.array("UInt8", "bond_state", 1, m, [&](std::size_t k) { d.num(static_cast<std::int64_t>(contacts[k].bond)); });
  d.raw("      </CellData>\n");
  d.raw("      <Points>\n");
  d.array("Float64", "Points", 3, m, [&](std::size_t k) {
    const ContactSnapshot& c = contacts[k];
    const double xi = p.x[c.i], yi = p.y[c.i];
    d.num(xi);
    d.num(yi);
    d.num(0.0);
    d.num(xi - c.branch_x);
    d.num(yi - c.branch_y);
    d.num(0.0);
  });
  d.raw("      </Points>\n");
  d.cells("Lines", m, 2);
  d.footer();
  return std::move(d.s);
}

std::string failures_vtp(const std::vector<BondFailure>& f, const VtkStamp& stamp, VtkEncoding encoding) {
  const std::size_t n = f.size();
  Doc d(encoding);
  d.s.reserve(n * 200 + 1024);
  std::vector<std::string> type_names;
  for (auto t : {BondFailureType::none, BondFailureType::tensile, BondFailureType::compressive, BondFailureType::tst,
                 BondFailureType::cst})
    type_names.emplace_back(to_string(t));
  d.header(stamp, "type_names", type_names);
  d.piece(n, n, 0);
  d.raw("      <PointData Scalars=\"type\">\n");
  d.array("UInt8", "type", 1, n, [&](std::size_t k) { d.num(static_cast<std::int64_t>(f[k].type)); });
  d.array("Float64", "time", 1, n, [&](std::size_t k) { d.num(f[k].time); });
  d.array("Int64", "step", 1, n, [&](std::size_t k) { d.num(f[k].step); });
  d.array("Int32", "id_i", 1, n, [&](std::size_t k) { d.num(static_cast<std::int64_t>(f[k].id_i)); });
  d.array("Int32", "id_j", 1, n, [&](std::size_t k) { d.num(static_cast<std::int64_t>(f[k].id_j)); });
  d.array("Float64", "f", 1, n, [&](std::size_t k) { d.num(f[k].f); });
  d.array("Float64", "fn", 1, n, [&](std::size_t k) { d.num(f[k].fn); });
  d.array("Float64", "fs", 1, n, [&](std::size_t k) { d.num(f[k].fs); });
  d.array("Float64", "m", 1, n, [&](std::size_t k) { d.num(f[k].m); });
  d.raw("      </PointData>\n");
  d.raw("      <Points>\n");
  d.array("Float64", "Points", 3, n, [&](std::size_t k) {
    d.num(f[k].x);
    d.num(f[k].y);
    d.num(0.0);
  });
  d.raw("      </Points>\n");
  d.cells("Verts", n, 1);
  d.footer();
  return std::move(d.s);
}

std::string walls_vtp(const std::vector<Wall>& walls, double thickness, const VtkStamp& stamp, VtkEncoding encoding) {
  const std::size_t n = walls.size();
  std::vector<std::string> names;
  for (const Wall& w : walls) names.push_back(w.name);
  Doc d(encoding);
  d.header(stamp, "wall_names", names);
  d.piece(2 * n, 0, n);
  d.raw("      <CellData Scalars=\"normal_stress\" Vectors=\"velocity\">\n");
  d.array("Int32", "wall", 1, n, [&](std::size_t k) { d.num(static_cast<std::int64_t>(k)); });
  d.array("Float64", "normal_force", 1, n, [&](std::size_t k) { d.num(walls[k].normal_force()); });
  d.array("Float64", "normal_stress", 1, n, [&](std::size_t k) { d.num(walls[k].normal_stress(thickness)); });
  d.array("Float64", "velocity", 3, n, [&](std::size_t k) {
    d.num(walls[k].velocity.x());
    d.num(walls[k].velocity.y());
    d.num(0.0);
  });
  d.array("Float64", "displacement", 3, n, [&](std::size_t k) {
    d.num(walls[k].displacement.x());
    d.num(walls[k].displacement.y());
    d.num(0.0);
  });
  d.array("Int32", "contacts", 1, n, [&](std::size_t k) { d.num(static_cast<std::int64_t>(walls[k].contacts)); });
  d.raw("      </CellData>\n");
  d.raw("      <Points>\n");
  d.array("Float64", "Points", 3, 2 * n, [&](std::size_t k) {
    const Wall& w = walls[k / 2];
    const Vec2& e = k % 2 == 0 ? w.a : w.b;
    d.num(e.x());
    d.num(e.y());
    d.num(0.0);
  });
  d.raw("      </Points>\n");
  d.cells("Lines", n, 2);
  d.footer();
  return std::move(d.s);
}

VtkSnapshotPaths write_snapshot_vtk(const Simulation& sim, const std::string& stem, const VtkOptions& o) {
  const VtkStamp stamp{sim.time(), sim.step(), o.field_values};
  const std::vector<ContactSnapshot> contacts = sim.contacts();
  StressOptions so;
  so.thickness = sim.settings().thickness;
  so.porosity = o.porosity;
  so.domain = &sim.domain();
  const std::vector<ExternalContact> walls =
      o.wall_forces ? wall_normal_contacts(sim.particles(), sim.walls()) : std::vector<ExternalContact>{};
  const std::vector<Tensor2> stresses = particle_stresses(sim.particles(), contacts, so, walls);

  VtkSnapshotPaths out{stem + "_particles.vtp", stem + "_contacts.vtp", stem + "_failures.vtp",
                       sim.walls().empty() ? std::string() : stem + "_walls.vtp"};
  write_file_atomically(out.particles, particles_vtp(sim.particles(), stresses, contacts, stamp, o.encoding));
  write_file_atomically(out.contacts, contacts_vtp(sim.particles(), contacts, stamp, o.encoding));
  write_file_atomically(out.failures, failures_vtp(sim.failures(), stamp, o.encoding));
  if (!out.walls.empty())
    write_file_atomically(out.walls, walls_vtp(sim.walls(), sim.settings().thickness, stamp, o.encoding));
  return out;
}

}  // namespace dem::fields
