// Minimum s-t cuts of undirected graphs with terminal links, for the boundary search: Boykov and Kolmogorov's
// augmenting paths on two search trees that are kept between augmentations ("An experimental comparison of
// min-cut/max-flow algorithms for energy minimization in vision", PAMI 2004). On the search's tube graphs (faces
// as nodes, the tube tens to hundreds of faces deep) it grows close to linearly with the graph, where blocking
// flows (Dinic) need a phase per BFS level: docs/design.md, "Refinement energy".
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
  bool on_source_side(int a) const { return parent_[a] != kFree && !sink_tree_[a]; }

 private:
  static constexpr int kFree = -1, kTerminal = -2, kOrphan = -3;
  int head(int arc) const { return head_[arc]; }
  bool grow(int node, int& bridge);
  double augment(int bridge);
  void adopt();
  // The distance of node v from its tree's terminal through parents, or -1 if it hangs off an orphan.
  int origin_distance(int v);

  int nodes_;
  std::vector<double> source_, sink_;
  std::vector<double> terminal_;  // > 0: residual capacity from the source; < 0: to the sink
  // Arcs in pairs (2k and 2k + 1 are each other's reverse), grouped by tail: arcs of node v are
  // order_[first_[v]] .. order_[first_[v + 1] - 1].
  std::vector<int> head_, first_, order_;
  std::vector<double> residual_;
  std::vector<int> parent_;  // arc from the node to its parent, or kFree / kTerminal / kOrphan
  std::vector<char> sink_tree_, active_;
  std::vector<int> queue_, orphans_;
  std::vector<long> stamp_;  // the distance cache of the adoption (Boykov and Kolmogorov's TS / DIST)
  std::vector<int> distance_;
  long time_ = 0;
};

}  // namespace segrefine
