#include "segrefine/max_flow.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace segrefine {

MinCut::MinCut(int nodes) : nodes_(nodes), source_(nodes, 0.0), sink_(nodes, 0.0), out_(nodes + 2) {}

void MinCut::add_arc_pair(int a, int b, double forward, double backward) {
  out_[a].push_back(static_cast<int>(arcs_.size()));
  arcs_.push_back({b, forward});
  out_[b].push_back(static_cast<int>(arcs_.size()));
  arcs_.push_back({a, backward});
}

void MinCut::add_link(int a, int b, double c) { add_arc_pair(a, b, c, c); }

bool MinCut::levels() {
  const int s = nodes_;
  level_.assign(nodes_ + 2, -1);
  std::vector<int> queue = {s};
  level_[s] = 0;
  for (size_t head = 0; head < queue.size(); ++head) {
    const int v = queue[head];
    for (int id : out_[v]) {
      const Arc& arc = arcs_[id];
      if (arc.residual > 0 && level_[arc.to] < 0) {
        level_[arc.to] = level_[v] + 1;
        queue.push_back(arc.to);
      }
    }
  }
  return level_[nodes_ + 1] >= 0;
}

double MinCut::push(int v, double limit) {
  if (v == nodes_ + 1) return limit;
  for (int& i = next_[v]; i < static_cast<int>(out_[v].size()); ++i) {
    const int id = out_[v][i];
    Arc& arc = arcs_[id];
    if (arc.residual <= 0 || level_[arc.to] != level_[v] + 1) continue;
    const double pushed = push(arc.to, std::min(limit, arc.residual));
    if (pushed > 0) {
      arc.residual -= pushed;
      arcs_[id ^ 1].residual += pushed;
      return pushed;
    }
  }
  return 0;
}

double MinCut::solve() {
  // Terminal links as arcs; a node linked to both terminals first sends what it can straight through.
  double total = 0;
  const int s = nodes_, t = nodes_ + 1;
  for (int a = 0; a < nodes_; ++a) {
    const double direct = std::min(source_[a], sink_[a]);
    total += direct;
    if (source_[a] - direct > 0) add_arc_pair(s, a, source_[a] - direct, 0);
    if (sink_[a] - direct > 0) add_arc_pair(a, t, sink_[a] - direct, 0);
  }
  // Augmenting paths are found depth first: the recursion is as deep as the level graph, at most the node count.
  // Tube graphs are a few rings across, so the levels stay shallow.
  while (levels()) {
    next_.assign(nodes_ + 2, 0);
    for (double f; (f = push(s, std::numeric_limits<double>::infinity())) > 0;) total += f;
  }
  side_.assign(nodes_, 0);
  for (int a = 0; a < nodes_; ++a) side_[a] = level_[a] >= 0;
  return total;
}

}  // namespace segrefine
