// Minimum s-t cuts of undirected graphs with terminal links, for the boundary search: Goldberg and Tarjan's
// push-relabel, first-in first-out, with global relabelling by a breadth-first search (Cherkassky and Goldberg, "On
// implementing the push-relabel method for the maximum flow problem", Algorithmica 1997). On the search's tube
// graphs every face has a terminal link (its fidelity, small against a link), so the flow that crosses the cut
// gathers from faces tens of rings deep: augmenting paths carry one face's share at a time over that depth, where
// pushes merge the shares on their way (docs/design.md, "Refinement energy").
#pragma once

#include <cstddef>
#include <vector>

namespace segrefine {

// A graph of `nodes` nodes plus the two terminals (source and sink). Capacities are non-negative.
class MinCut {
 public:
  // `links`: how many add_link calls to reserve room for (a hint).
  explicit MinCut(int nodes, size_t links = 0);
  // An undirected link of capacity c between nodes a and b (c each way).
  void add_link(int a, int b, double c);
  // Cost c of putting node a on the sink side (add_source) or on the source side (add_sink).
  void add_source(int a, double c) { source_[a] += c; }
  void add_sink(int a, double c) { sink_[a] += c; }
  // Solves the cut; returns its cost. Afterwards on_source_side(a) tells a's side (ties go to the sink side:
  // a node is on the source side only when the residual graph reaches it from the source).
  double solve();
  bool on_source_side(int a) const { return height_[a] < unreached_; }

 private:
  long discharge(int v, double& total);
  void global_relabel();

  int nodes_, unreached_;  // heights run from 1 (next to the source) to #nodes; unreached_ is #nodes + 1
  std::vector<double> source_, sink_;
  // Arcs in pairs (2k and 2k + 1 are each other's reverse), grouped by tail: arcs of node v are
  // order_[first_[v]] .. order_[first_[v + 1] - 1].
  std::vector<int> head_, first_, order_;
  std::vector<double> residual_;
  std::vector<double> excess_, to_source_;  // the flow runs from the sink's links to the source's
  std::vector<int> height_, current_arc_, queue_;
  std::vector<char> queued_;
};

}  // namespace segrefine
