// When the flow has reached its stationary state (docs/design.md, "Convergence"): judged once per reinitialisation
// period from how far the curves' edge crossings moved, how J changed and how many vertices changed phase.
#pragma once

#include <deque>
#include <map>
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
  // The curves, their J and the flow's phases at the end of a period of `flow_time` (steps times dt); true once
  // FlowOptions::convergence_periods periods in a row were quiet.
  bool end_period(const ZeroLevelSet& curves, double energy, double flow_time, const LevelSetFlow& flow);
  // How far the run has come toward its stationary state, in [0, 1], never decreasing: the crossings' mean motion
  // in a period over its quiet threshold, on a log scale from the first period's ratio (1 at the threshold). The
  // step cap is a safety net, so steps over the cap say little about when a run ends.
  double progress() const { return progress_; }

 private:
  // (edge, position along it, front) of every edge crossing, sorted by edge; a front is a pair of phases.
  struct Crossing {
    int edge;
    double t;
    int front;
    bool operator<(const Crossing& o) const { return edge < o.edge || (edge == o.edge && t < o.t); }
  };
  struct Snapshot {
    std::vector<Crossing> crossings;
    std::vector<std::pair<int, int>> phases;  // (vertex, phase) of the vertices in some band, sorted
    double time;                              // flow time at its extraction
    double energy;                            // J of its curves
  };
  static std::vector<std::pair<int, int>> band_phases(const LevelSetFlow& flow);
  // Vertices in both snapshots whose phase differs.
  static int phase_changes(const std::vector<std::pair<int, int>>& before,
                           const std::vector<std::pair<int, int>>& after);
  std::vector<Crossing> crossings(const ZeroLevelSet& z);  // numbers new fronts as it meets them
  // Largest and mean displacement of the crossings between two extractions, and the largest over fronts of a
  // front's mean displacement.
  struct Motion {
    double max = 0, mean = 0, front_mean = 0;
  };
  Motion motion(const std::vector<Crossing>& before, const std::vector<Crossing>& after) const;

  const Vertices& V_;
  const MeshTopology& t_;
  FlowOptions options_;
  double mean_edge_;
  std::vector<Crossing> crossings_;                 // at the end of the last period
  std::deque<Snapshot> window_;                     // the ends of the last periods (kWindowPeriods at most)
  std::map<std::pair<int, int>, int> front_index_;  // (label_a, label_b) of a curve -> its front
  double time_ = 0;
  std::vector<double> energies_;  // J at the end of every period, the start first
  double previous_motion_ = -1, previous_decrease_ = -1;
  int quiet_periods_ = 0;
  double first_ratio_ = -1, progress_ = 0;
};

}  // namespace segrefine
