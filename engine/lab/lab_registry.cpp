#include "engine/lab/lab_registry.hpp"

#include "engine/lab/brazilian.hpp"
#include "engine/lab/direct_shear.hpp"
#include "engine/lab/uniaxial.hpp"

namespace dem::lab {

const std::vector<LabTestType>& lab_tests() {
  static const std::vector<LabTestType> tests = {ucs_lab_test(), brazilian_lab_test(), direct_shear_lab_test()};
  return tests;
}

std::vector<std::string> lab_test_names() {
  std::vector<std::string> names;
  for (const auto& t : lab_tests()) names.push_back(t.name);
  return names;
}

const LabTestType* find_lab_test(std::string_view name) {
  for (const auto& t : lab_tests())
    if (t.name == name) return &t;
  return nullptr;
}

const LabTestType& lab_test(std::string_view name, std::string_view where) {
  if (const LabTestType* t = find_lab_test(name)) return *t;
  throw_unknown(where, "lab test", name, lab_test_names());
}

}  // namespace dem::lab
