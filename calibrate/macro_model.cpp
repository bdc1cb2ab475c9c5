#include "calibrate/macro_model.hpp"

namespace dem::calibrate {

const char* scene_name(LabTest t) { return t == LabTest::uniaxial ? "uniaxial" : "brazilian"; }

}  // namespace dem::calibrate
