// Minimum s-t cuts of small undirected graphs (Dinic's blocking flows), for the boundary search.
#pragma once

#include <vector>

namespace segrefine {

// A graph of `nodes` nodes plus the two terminals (source and sink). Capacities are non-negative.
class MinCut {
 public:
  explicit MinCut(int nodes);
  // An undirected link of capacity c between nodes a and b (c each way).
  void add_link(int a, int b, double c);
  // Cost c of putting node a on the sink side (add_source) or on the source side (add_sink).
  void add_source(int a, double c) { source_[a] += c; }
  void add_sink(int a, double c) { sink_[a] += c; }
  // Solves the cut; returns its cost. Afterwards on_source_side(a) tells a's side (ties go to the sink side:
  // a node is on the source side only when the residual graph reaches it from the source).
  double solve();
  bool on_source_side(int a) const { return side_[a] != 0; }

 private:
  struct Arc {
    int to;
    double residual;
  };
  void add_arc_pair(int a, int b, double forward, double backward);
  bool levels();
  double augment();

  int nodes_;
  std::vector<double> source_, sink_;
  std::vector<Arc> arcs_;
  std::vector<std::vector<int>> out_;  // arc ids per node (terminals last)
  std::vector<int> level_, next_, path_;
  std::vector<char> side_;
};

}  // namespace segrefine
