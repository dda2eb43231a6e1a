#include "segrefine/max_flow.h"

#include <algorithm>
#include <limits>

namespace segrefine {

MinCut::MinCut(int nodes, size_t links) : nodes_(nodes), source_(nodes, 0.0), sink_(nodes, 0.0) {
  head_.reserve(2 * links);
  residual_.reserve(2 * links);
}

void MinCut::add_link(int a, int b, double c) {
  head_.push_back(b);
  head_.push_back(a);
  residual_.push_back(c);
  residual_.push_back(c);
}

// Grows node's tree by one layer; returns true with the arc of an s-t path's bridge (from the S tree to the T
// tree) when it meets the other tree.
bool MinCut::grow(int v, int& bridge) {
  const bool sink = sink_tree_[v];
  for (int k = first_[v]; k < first_[v + 1]; ++k) {
    const int arc = order_[k], w = head(arc);
    // Flow runs toward the sink: out of v in the S tree, into v in the T tree.
    if (residual_[sink ? arc ^ 1 : arc] <= 0) continue;
    if (parent_[w] == kFree) {
      sink_tree_[w] = sink;
      parent_[w] = arc ^ 1;
      stamp_[w] = stamp_[v];
      distance_[w] = distance_[v] + 1;
      if (!active_[w]) {
        active_[w] = 1;
        queue_.push_back(w);
      }
    } else if (sink_tree_[w] != sink) {
      bridge = sink ? arc ^ 1 : arc;
      return true;
    } else if (stamp_[w] <= stamp_[v] && distance_[w] > distance_[v]) {
      // Keep the trees shallow: w hangs off the closer of its two possible parents.
      parent_[w] = arc ^ 1;
      stamp_[w] = stamp_[v];
      distance_[w] = distance_[v] + 1;
    }
  }
  return false;
}

double MinCut::augment(int bridge) {
  // The bottleneck: the bridge, the S side up to the source, the T side down to the sink.
  double flow = residual_[bridge];
  int v = head(bridge ^ 1);
  for (; parent_[v] != kTerminal; v = head(parent_[v])) flow = std::min(flow, residual_[parent_[v] ^ 1]);
  flow = std::min(flow, terminal_[v]);
  v = head(bridge);
  for (; parent_[v] != kTerminal; v = head(parent_[v])) flow = std::min(flow, residual_[parent_[v]]);
  flow = std::min(flow, -terminal_[v]);
  // Push it; a node whose parent arc (or terminal link) saturates becomes an orphan.
  residual_[bridge] -= flow;
  residual_[bridge ^ 1] += flow;
  for (v = head(bridge ^ 1); parent_[v] != kTerminal;) {
    const int arc = parent_[v], up = head(arc);
    residual_[arc ^ 1] -= flow;
    residual_[arc] += flow;
    if (residual_[arc ^ 1] <= 0) {
      parent_[v] = kOrphan;
      orphans_.push_back(v);
    }
    v = up;
  }
  terminal_[v] -= flow;
  if (terminal_[v] <= 0) {
    parent_[v] = kOrphan;
    orphans_.push_back(v);
  }
  for (v = head(bridge); parent_[v] != kTerminal;) {
    const int arc = parent_[v], down = head(arc);
    residual_[arc] -= flow;
    residual_[arc ^ 1] += flow;
    if (residual_[arc] <= 0) {
      parent_[v] = kOrphan;
      orphans_.push_back(v);
    }
    v = down;
  }
  terminal_[v] += flow;
  if (terminal_[v] >= 0) {
    parent_[v] = kOrphan;
    orphans_.push_back(v);
  }
  return flow;
}

int MinCut::origin_distance(int v) {
  int d = 0;
  for (int w = v;; w = head(parent_[w])) {
    if (stamp_[w] == time_) return d + distance_[w];
    ++d;
    if (parent_[w] == kTerminal) {
      stamp_[w] = time_;
      distance_[w] = 1;
      return d;
    }
    if (parent_[w] < 0) return -1;  // free or orphan: no origin
  }
}

void MinCut::adopt() {
  while (!orphans_.empty()) {
    const int v = orphans_.back();
    orphans_.pop_back();
    const bool sink = sink_tree_[v];
    // A new parent: a node of the same tree with residual capacity toward v's side of the flow, rooted at the
    // terminal, the closest one.
    int best = -1, best_distance = std::numeric_limits<int>::max();
    for (int k = first_[v]; k < first_[v + 1]; ++k) {
      const int arc = order_[k], w = head(arc);
      if (parent_[w] == kFree || sink_tree_[w] != sink || residual_[sink ? arc : arc ^ 1] <= 0) continue;
      const int d = origin_distance(w);
      if (d < 0) continue;
      if (d < best_distance) {
        best = arc;
        best_distance = d;
      }
      // Cache the distances along w's path for the next candidates.
      for (int u = w, du = d; stamp_[u] != time_; u = head(parent_[u]), --du) {
        stamp_[u] = time_;
        distance_[u] = du;
      }
    }
    if (best >= 0) {
      parent_[v] = best;
      stamp_[v] = time_;
      distance_[v] = best_distance + 1;
      continue;
    }
    // None: v leaves its tree; its neighbours in the tree may grow into its place again, its children are orphans.
    for (int k = first_[v]; k < first_[v + 1]; ++k) {
      const int arc = order_[k], w = head(arc);
      if (parent_[w] < 0 && parent_[w] != kTerminal) continue;  // free or orphan
      if (sink_tree_[w] != sink) continue;
      if (residual_[sink ? arc : arc ^ 1] > 0 && !active_[w]) {
        active_[w] = 1;
        queue_.push_back(w);
      }
      if (parent_[w] >= 0 && head(parent_[w]) == v) {
        parent_[w] = kOrphan;
        orphans_.push_back(w);
      }
    }
    parent_[v] = kFree;
  }
}

double MinCut::solve() {
  // Arcs grouped by tail (counting sort); arc 2k + 1's head is arc 2k's tail.
  const size_t arcs = head_.size();
  first_.assign(nodes_ + 1, 0);
  for (size_t arc = 0; arc < arcs; ++arc) ++first_[head_[arc ^ 1] + 1];
  for (int v = 0; v < nodes_; ++v) first_[v + 1] += first_[v];
  order_.resize(arcs);
  std::vector<int> fill(first_.begin(), first_.end() - 1);
  for (size_t arc = 0; arc < arcs; ++arc) order_[fill[head_[arc ^ 1]]++] = static_cast<int>(arc);

  // A node linked to both terminals first sends the smaller capacity straight through.
  double total = 0;
  terminal_.resize(nodes_);
  for (int v = 0; v < nodes_; ++v) {
    total += std::min(source_[v], sink_[v]);
    terminal_[v] = source_[v] - sink_[v];
  }
  parent_.assign(nodes_, kFree);
  sink_tree_.assign(nodes_, 0);
  active_.assign(nodes_, 0);
  stamp_.assign(nodes_, 0);
  distance_.assign(nodes_, 0);
  queue_.clear();
  for (int v = 0; v < nodes_; ++v)
    if (terminal_[v] != 0) {
      parent_[v] = kTerminal;
      sink_tree_[v] = terminal_[v] < 0;
      distance_[v] = 1;
      active_[v] = 1;
      queue_.push_back(v);
    }
  for (size_t front = 0; front < queue_.size();) {
    const int v = queue_[front];
    int bridge = -1;
    if (parent_[v] != kFree && grow(v, bridge)) {
      ++time_;
      total += augment(bridge);
      adopt();
      continue;  // v may still grow
    }
    active_[v] = 0;
    ++front;
    if (front > 4096 && 2 * front > queue_.size()) {  // drop the processed front
      queue_.erase(queue_.begin(), queue_.begin() + static_cast<long>(front));
      front = 0;
    }
  }
  return total;
}

}  // namespace segrefine
