#include "segrefine/max_flow.h"

#include <algorithm>
#include <cmath>

namespace segrefine {

MinCut::MinCut(int nodes, size_t links) : nodes_(nodes), unreached_(nodes + 1), source_(nodes, 0.0), sink_(nodes, 0.0) {
  head_.reserve(2 * links);
  residual_.reserve(2 * links);
}

void MinCut::add_link(int a, int b, double c) {
  head_.push_back(b);
  head_.push_back(a);
  residual_.push_back(c);
  residual_.push_back(c);
}

// The flow runs the other way round, from the sink's links into the source's: a maximum preflow leaves the nodes
// that still reach the source's links in its residual graph, which are the nodes the source reaches in the
// residual graph of the cut's maximum flow, the source side with ties given to the sink.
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
  excess_.assign(nodes_, 0.0);
  to_source_.assign(nodes_, 0.0);
  for (int v = 0; v < nodes_; ++v) {
    total += std::min(source_[v], sink_[v]);
    (source_[v] > sink_[v] ? to_source_[v] : excess_[v]) = std::abs(source_[v] - sink_[v]);
  }
  height_.assign(nodes_, unreached_);
  current_arc_.resize(nodes_);
  queued_.assign(nodes_, 0);
  // Exact heights again after about as much relabelling work as a search costs, a few times over (Cherkassky and
  // Goldberg's period).
  const long period = 6L * nodes_ + static_cast<long>(arcs) / 2;
  long work = 0;
  global_relabel();
  for (size_t front = 0; front < queue_.size(); ++front) {
    const int v = queue_[front];
    queued_[v] = 0;
    work += discharge(v, total);
    if (work > period) {
      work = 0;
      global_relabel();  // the queue starts again with the active nodes
      front = static_cast<size_t>(-1);
    } else if (front > 4096 && 2 * front > queue_.size()) {  // drop the processed front
      queue_.erase(queue_.begin(), queue_.begin() + static_cast<long>(front) + 1);
      front = static_cast<size_t>(-1);
    }
  }
  global_relabel();  // the source side: the nodes with a height
  return total;
}

// Pushes v's excess down to neighbours one lower, relabelling v when none is left, until the excess is gone or v
// can no longer reach the source's links. Returns the relabelling work.
long MinCut::discharge(int v, double& total) {
  long work = 0;
  while (excess_[v] > 0) {
    if (height_[v] == 1 && to_source_[v] > 0) {
      const double d = std::min(excess_[v], to_source_[v]);
      excess_[v] -= d;
      to_source_[v] -= d;
      total += d;
      continue;
    }
    for (int& k = current_arc_[v]; k < first_[v + 1]; ++k) {
      const int arc = order_[k], w = head_[arc];
      if (residual_[arc] <= 0 || height_[w] != height_[v] - 1) continue;
      const double d = std::min(excess_[v], residual_[arc]);
      residual_[arc] -= d;
      residual_[arc ^ 1] += d;
      excess_[v] -= d;
      excess_[w] += d;
      if (!queued_[w]) {
        queued_[w] = 1;
        queue_.push_back(w);
      }
      if (excess_[v] <= 0) break;  // the arc may have room left: keep it current
    }
    if (excess_[v] <= 0) break;
    int lowest = to_source_[v] > 0 ? 0 : unreached_;
    for (int k = first_[v]; k < first_[v + 1]; ++k)
      if (residual_[order_[k]] > 0) lowest = std::min(lowest, height_[head_[order_[k]]]);
    work += first_[v + 1] - first_[v] + 12;
    height_[v] = std::min(lowest + 1, unreached_);
    current_arc_[v] = first_[v];
    if (height_[v] == unreached_) break;
  }
  return work;
}

// Heights as distances to the source's links in the residual graph (a breadth-first search backwards from them);
// the queue becomes the nodes with excess that still reach them.
void MinCut::global_relabel() {
  std::fill(height_.begin(), height_.end(), unreached_);
  queue_.clear();
  for (int v = 0; v < nodes_; ++v)
    if (to_source_[v] > 0) {
      height_[v] = 1;
      queue_.push_back(v);
    }
  for (size_t i = 0; i < queue_.size(); ++i) {
    const int v = queue_[i];
    for (int k = first_[v]; k < first_[v + 1]; ++k) {
      const int arc = order_[k], w = head_[arc];
      if (height_[w] == unreached_ && residual_[arc ^ 1] > 0) {
        height_[w] = height_[v] + 1;
        queue_.push_back(w);
      }
    }
  }
  queue_.clear();
  for (int v = 0; v < nodes_; ++v) {
    current_arc_[v] = first_[v];
    queued_[v] = excess_[v] > 0 && height_[v] < unreached_;
    if (queued_[v]) queue_.push_back(v);
  }
}

}  // namespace segrefine
