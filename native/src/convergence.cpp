#include "segrefine/convergence.h"

#include <algorithm>
#include <cmath>

namespace segrefine {
namespace {

// J is stationary when it stays within this fraction of convergence_tolerance (relative) over three periods.
constexpr double kEnergyWindow = 0.05;

// (edge, position along it) of every edge crossing of the curves, sorted by edge.
std::vector<std::pair<int, double>> crossings(const ZeroLevelSet& z) {
  std::vector<std::pair<int, double>> out;
  for (const auto& c : z.curves)
    for (const auto& p : c.points)
      if (p.edge >= 0) out.emplace_back(p.edge, p.edge_t);
  std::sort(out.begin(), out.end());
  return out;
}

// Largest displacement of a crossing between two extractions (both ways): a crossing on an edge crossed before
// moved along it; one on a newly crossed edge moved from the nearest old crossing on an edge sharing a vertex with
// it (a curve passing through a vertex hops between its edges without moving), else by the whole edge.
struct Motion {
  double max = 0, mean = 0;
};
Motion crossing_motion(const std::vector<std::pair<int, double>>& before,
                       const std::vector<std::pair<int, double>>& after, const Vertices& V, const MeshTopology& t) {
  auto point = [&](int e, double u) -> Vec3 { return (1 - u) * V.row(t.edges(e, 0)) + u * V.row(t.edges(e, 1)); };
  auto one_way = [&](const std::vector<std::pair<int, double>>& from, const std::vector<std::pair<int, double>>& to) {
    auto find = [&](int e) {
      auto it = std::lower_bound(to.begin(), to.end(), std::make_pair(e, -1.0));
      return (it != to.end() && it->first == e) ? it : to.end();
    };
    Motion motion;
    for (const auto& [e, u] : from) {
      const Vec3 p = point(e, u);
      double best = (V.row(t.edges(e, 0)) - V.row(t.edges(e, 1))).norm();
      auto same = find(e);
      if (same != to.end()) {
        best = std::min(best, (point(e, same->second) - p).norm());
      } else {
        for (int k = 0; k < 2; ++k)
          for (int f : t.vertex_faces[t.edges(e, k)])
            for (int c = 0; c < 3; ++c) {
              auto other = find(t.face_edges(f, c));
              if (other != to.end()) best = std::min(best, (point(other->first, other->second) - p).norm());
            }
      }
      motion.max = std::max(motion.max, best);
      motion.mean += best / static_cast<double>(from.size());
    }
    return motion;
  };
  const Motion a = one_way(after, before), b = one_way(before, after);
  return {std::max(a.max, b.max), std::max(a.mean, b.mean)};
}

}  // namespace

ConvergenceMonitor::ConvergenceMonitor(const Vertices& V, const MeshTopology& t, const FlowOptions& options,
                                       const ZeroLevelSet& initial, double initial_energy, double mean_edge)
    : V_(V),
      t_(t),
      options_(options),
      mean_edge_(mean_edge),
      crossings_(crossings(initial)),
      energies_{initial_energy} {}

bool ConvergenceMonitor::end_period(const ZeroLevelSet& curves, double energy, double flow_time) {
  const double h = mean_edge_;
  const double tolerance = options_.convergence_tolerance * h;
  // The crossings' motion is compared with the tolerance scaled by the period's duration, relative to
  // reinit_interval steps of h^2, so the small explicit steps are not mistaken for convergence.
  const double scale = std::min(1.0, flow_time / (options_.reinit_interval * h * h));
  const auto now = crossings(curves);
  const Motion moved = crossing_motion(crossings_, now, V_, t_);
  crossings_ = now;
  const double decrease = energies_.back() - energy;
  // A front settling onto its stationary state moves less each period, geometrically: it is stationary too when
  // the motion still to come, extrapolated from the last two periods (m r / (1 - r), r the ratio of their
  // motions), is below the tolerance; so small steps on fine or graded meshes need not crawl the whole way.
  auto settling = [](double value, double before, double limit) {
    if (!(value >= 0) || !(before > 0)) return false;
    const double r = value / before;
    return r < 0.9 && value <= limit && value * r / (1 - r) <= limit;
  };
  // Reinitialisation and curves crossing vertices make J jitter by about 1e-4 J from period to period, so J
  // counts as stationary when it stayed within kEnergyWindow of itself over the last three periods. J alone can
  // stall while fronts still move (a loop sliding past a sphere's equator keeps its length), so the window counts
  // only when the crossings moved little on average (a curve through a vertex hops between its edges: a few
  // crossings jump, most must not).
  const size_t periods = energies_.size() - 1;  // periods before this one
  double low = energy, high = energy;
  for (size_t k = periods >= 2 ? energies_.size() - 2 : 1; k < energies_.size(); ++k) {
    low = std::min(low, energies_[k]);
    high = std::max(high, energies_[k]);
  }
  const bool quiet = moved.max < tolerance * scale ||
                     (periods >= 2 && moved.mean < tolerance * scale &&
                      high - low <= kEnergyWindow * options_.convergence_tolerance * energy) ||
                     settling(moved.max, previous_motion_, tolerance) ||
                     settling(decrease, previous_decrease_, 0.01 * options_.convergence_tolerance * energy);
  previous_motion_ = moved.max;
  previous_decrease_ = decrease;
  energies_.push_back(energy);
  quiet_periods_ = quiet ? quiet_periods_ + 1 : 0;
  return quiet_periods_ >= options_.convergence_periods;
}

}  // namespace segrefine
