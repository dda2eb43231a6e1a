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

// One augmenting path in the level graph from the source, found depth first with an explicit stack (a path may be
// as long as the graph is deep, too deep for recursion on a thread's stack); next_ keeps each node's first arc not
// yet known to be blocked, so a phase scans every arc once. Returns the flow pushed, 0 when the sink is cut off.
double MinCut::augment() {
  const int s = nodes_, t = nodes_ + 1;
  path_.clear();  // arc ids from the source
  int v = s;
  while (true) {
    if (v == t) {
      double pushed = std::numeric_limits<double>::infinity();
      for (int id : path_) pushed = std::min(pushed, arcs_[id].residual);
      for (int id : path_) {
        arcs_[id].residual -= pushed;
        arcs_[id ^ 1].residual += pushed;
      }
      return pushed;
    }
    int& i = next_[v];
    while (i < static_cast<int>(out_[v].size())) {
      const Arc& arc = arcs_[out_[v][i]];
      if (arc.residual > 0 && level_[arc.to] == level_[v] + 1) break;
      ++i;
    }
    if (i < static_cast<int>(out_[v].size())) {
      path_.push_back(out_[v][i]);
      v = arcs_[out_[v][i]].to;
      continue;
    }
    // v is blocked: drop it from the level graph and retreat one arc.
    level_[v] = -1;
    if (path_.empty()) return 0;
    const int id = path_.back();
    path_.pop_back();
    v = arcs_[id ^ 1].to;
    ++next_[v];
  }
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
  while (levels()) {
    next_.assign(nodes_ + 2, 0);
    for (double f; (f = augment()) > 0;) total += f;
  }
  // The last BFS found the sink unreachable: the nodes it reached are the source side of a minimum cut.
  side_.assign(nodes_, 0);
  for (int a = 0; a < nodes_; ++a) side_[a] = level_[a] >= 0;
  return total;
}

}  // namespace segrefine
