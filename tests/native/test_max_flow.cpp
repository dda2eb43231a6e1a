// MinCut (max_flow.h): the cut's cost against exhaustive search on small random graphs, the sides it returns, and
// two grids whose minimum cuts are known (terminals at the ends; a terminal link on every node).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "segrefine/max_flow.h"

using namespace segrefine;

namespace {

struct Graph {
  int n;
  std::vector<std::tuple<int, int, double>> links;
  std::vector<double> source, sink;
};

// Cost of a labelling: links across it, source links of sink-side nodes, sink links of source-side nodes.
double cost(const Graph& g, const std::vector<char>& source_side) {
  double c = 0;
  for (const auto& [a, b, w] : g.links) c += source_side[a] != source_side[b] ? w : 0.0;
  for (int v = 0; v < g.n; ++v) c += source_side[v] ? g.sink[v] : g.source[v];
  return c;
}

// Unit links between the neighbours of a grid of rows x columns nodes, node r * columns + c at (r, c).
void add_grid_links(MinCut& cut, int rows, int columns) {
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < columns; ++c) {
      if (c + 1 < columns) cut.add_link(r * columns + c, r * columns + c + 1, 1.0);
      if (r + 1 < rows) cut.add_link(r * columns + c, (r + 1) * columns + c, 1.0);
    }
}

}  // namespace

TEST(MinCut, MatchesExhaustiveSearchOnRandomGraphs) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> capacity(0.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    Graph g;
    g.n = 1 + trial % 11;
    g.source.assign(g.n, 0.0);
    g.sink.assign(g.n, 0.0);
    for (int a = 0; a < g.n; ++a)
      for (int b = a + 1; b < g.n; ++b)
        if (capacity(rng) < 0.45) g.links.emplace_back(a, b, capacity(rng));
    for (int v = 0; v < g.n; ++v) {
      const double r = capacity(rng);
      if (r < 0.3)
        g.source[v] = capacity(rng);
      else if (r < 0.6)
        g.sink[v] = capacity(rng);
      else if (r < 0.7)
        g.source[v] = capacity(rng), g.sink[v] = capacity(rng);  // both: partly straight through
    }
    MinCut cut(g.n);
    for (const auto& [a, b, w] : g.links) cut.add_link(a, b, w);
    for (int v = 0; v < g.n; ++v) {
      if (g.source[v] > 0) cut.add_source(v, g.source[v]);
      if (g.sink[v] > 0) cut.add_sink(v, g.sink[v]);
    }
    const double value = cut.solve();
    double best = INFINITY;
    std::vector<char> side(g.n);
    for (int mask = 0; mask < (1 << g.n); ++mask) {
      for (int v = 0; v < g.n; ++v) side[v] = (mask >> v) & 1;
      best = std::min(best, cost(g, side));
    }
    ASSERT_NEAR(value, best, 1e-12) << "trial " << trial;
    for (int v = 0; v < g.n; ++v) side[v] = cut.on_source_side(v);
    ASSERT_NEAR(cost(g, side), best, 1e-12) << "the sides returned make a minimum cut, trial " << trial;
  }
}

TEST(MinCut, GridCutAcrossItsNarrowDirection) {
  // rows x columns nodes, unit links; the left column tied to the source, the right one to the sink: the minimum
  // cuts one horizontal link per row; every path from source to sink is at least 300 nodes long.
  const int rows = 120, columns = 300;
  MinCut cut(rows * columns);
  auto id = [&](int r, int c) { return r * columns + c; };
  add_grid_links(cut, rows, columns);
  for (int r = 0; r < rows; ++r) {
    cut.add_source(id(r, 0), 1e6);
    cut.add_sink(id(r, columns - 1), 1e6);
  }
  EXPECT_NEAR(cut.solve(), rows, 1e-9);
  // Ties go to the sink side: only the source column is reachable once every row's first link is saturated.
  int source_side = 0;
  for (int v = 0; v < rows * columns; ++v) source_side += cut.on_source_side(v);
  EXPECT_EQ(source_side, rows);
}

TEST(MinCut, FidelityOnEveryNodeGathersAcrossTheStrip) {
  // The search's regime: every node has a terminal link, small against a link. A strip of rows x columns nodes,
  // unit links, the left half tied to the source and the right half to the sink by eps each: a cut between columns
  // c and c + 1 costs rows + eps rows |c + 1 - columns / 2|, so the minimum is the middle one, of cost rows, and the
  // flow that crosses it comes from nodes up to half the strip away (eps columns / 2 = 2 per row).
  const int rows = 40, columns = 400;
  const double eps = 4.0 / columns;
  MinCut cut(rows * columns);
  auto id = [&](int r, int c) { return r * columns + c; };
  add_grid_links(cut, rows, columns);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < columns; ++c) {
      if (c < columns / 2)
        cut.add_source(id(r, c), eps);
      else
        cut.add_sink(id(r, c), eps);
    }
  EXPECT_NEAR(cut.solve(), rows, 1e-9);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < columns; ++c) ASSERT_EQ(cut.on_source_side(id(r, c)), c < columns / 2) << r << ", " << c;
}
