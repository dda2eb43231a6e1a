// When the flow has reached its stationary state (docs/design.md, "Convergence"): judged once per reinitialisation
// period from how far the curves' edge crossings moved and how J changed.
#pragma once

#include <utility>
#include <vector>

#include "segrefine/level_set_flow.h"
#include "segrefine/zero_level_set.h"

namespace segrefine {

class ConvergenceMonitor {
 public:
  //   initial         the curves the flow starts from, and their J
  //   mean_edge       the length the tolerance is measured in (FlowOptions::convergence_tolerance edges)
  ConvergenceMonitor(const Vertices& V, const MeshTopology& t, const FlowOptions& options, const ZeroLevelSet& initial,
                     double initial_energy, double mean_edge);
  // The curves and their J at the end of a period of `flow_time` (steps times dt); true once
  // FlowOptions::convergence_periods periods in a row were quiet.
  bool end_period(const ZeroLevelSet& curves, double energy, double flow_time);

 private:
  const Vertices& V_;
  const MeshTopology& t_;
  FlowOptions options_;
  double mean_edge_;
  std::vector<std::pair<int, double>> crossings_;  // (edge, position along it) at the end of the last period
  std::vector<double> energies_;                   // J at the end of every period, the start first
  double previous_motion_ = -1, previous_decrease_ = -1;
  int quiet_periods_ = 0;
};

}  // namespace segrefine
