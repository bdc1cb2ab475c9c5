#pragma once
// The loading loop shared by the uniaxial and Brazilian tests: two rigid platens close on the
// specimen at a constant speed; the stress is sampled every few steps; the test stops once
// the stress has fallen after the peak to a share of it (or at a strain limit).
#include <functional>
#include <vector>

#include "core/simulation.hpp"
#include "lab/lab_test.hpp"
#include "lab/macro_tests.hpp"

namespace dem::lab {

struct PlatenScene {
  std::size_t top = 0, bottom = 0;  // wall indices
  double gauge = 0;                 // initial platen distance (m): strain = closure / gauge
  // Stress from the mean platen force F (N): UCS F/(W L), Brazilian 2F/(pi D L).
  std::function<double(double force)> stress;
  // Optional extra measurement per point (UCS lateral strain).
  std::function<double()> lateral_strain;
};

// Adds two horizontal platens at y_bottom and y_top spanning [x0, x1] (frictionless, the
// particle normal stiffness).
PlatenScene add_platens(Simulation& sim, double x0, double x1, double y_bottom, double y_top, double kn);

// Runs the test to its stop and fills curve, failures, peak, crack initiation, final stress.
void run_platen_loading(Simulation& sim, const PlatenScene& scene, const LabSettings& s, LabOutcome& out);

FailureCounts failure_counts(const Simulation& sim);

}  // namespace dem::lab
