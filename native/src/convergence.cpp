#include "segrefine/convergence.h"

#include <algorithm>
#include <cmath>

namespace segrefine {
namespace {

// J is stationary when it stays within this fraction of convergence_tolerance (relative) over three periods.
constexpr double kEnergyWindow = 0.05;
// The window over which a front's net motion is measured: long enough in flow time for a front that oscillates
// about its stationary place (a balloon against a narrow colour edge, a vertex flipping at a junction) to come
// back, at most this many periods.
constexpr int kWindowPeriods = 10;

}  // namespace

std::vector<ConvergenceMonitor::Crossing> ConvergenceMonitor::crossings(const ZeroLevelSet& z) {
  std::vector<Crossing> out;
  for (const auto& c : z.curves) {
    const int front = front_index_.emplace(std::make_pair(c.label_a, c.label_b), front_index_.size()).first->second;
    for (const auto& p : c.points)
      if (p.edge >= 0) out.push_back({p.edge, p.edge_t, front});
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Displacement of a crossing between two extractions (both ways): a crossing on an edge crossed before moved along
// it; one on a newly crossed edge moved from the nearest old crossing on an edge sharing a vertex with it (a curve
// passing through a vertex hops between its edges without moving), else by the whole edge.
ConvergenceMonitor::Motion ConvergenceMonitor::motion(const std::vector<Crossing>& before,
                                                      const std::vector<Crossing>& after) const {
  auto point = [&](int e, double u) -> Vec3 { return (1 - u) * V_.row(t_.edges(e, 0)) + u * V_.row(t_.edges(e, 1)); };
  const size_t fronts = front_index_.size();
  auto one_way = [&](const std::vector<Crossing>& from, const std::vector<Crossing>& to) {
    auto find = [&](int e) {
      auto it = std::lower_bound(to.begin(), to.end(), Crossing{e, -1.0, 0});
      return (it != to.end() && it->edge == e) ? it : to.end();
    };
    Motion m;
    std::vector<double> front_sum(fronts, 0.0);
    std::vector<int> front_count(fronts, 0);
    for (const auto& c : from) {
      const Vec3 p = point(c.edge, c.t);
      double best = (V_.row(t_.edges(c.edge, 0)) - V_.row(t_.edges(c.edge, 1))).norm();
      auto same = find(c.edge);
      if (same != to.end()) {
        best = std::min(best, (point(c.edge, same->t) - p).norm());
      } else {
        for (int k = 0; k < 2; ++k)
          for (int f : t_.vertex_faces[t_.edges(c.edge, k)])
            for (int j = 0; j < 3; ++j) {
              auto other = find(t_.face_edges(f, j));
              if (other != to.end()) best = std::min(best, (point(other->edge, other->t) - p).norm());
            }
      }
      m.max = std::max(m.max, best);
      m.mean += best / static_cast<double>(from.size());
      front_sum[c.front] += best;
      ++front_count[c.front];
    }
    for (size_t k = 0; k < fronts; ++k)
      if (front_count[k] > 0) m.front_mean = std::max(m.front_mean, front_sum[k] / front_count[k]);
    return m;
  };
  const Motion a = one_way(after, before), b = one_way(before, after);
  return {std::max(a.max, b.max), std::max(a.mean, b.mean), std::max(a.front_mean, b.front_mean)};
}

std::vector<std::pair<int, int>> ConvergenceMonitor::band_phases(const LevelSetFlow& flow) {
  std::vector<std::pair<int, int>> out;
  out.reserve(flow.band_vertices().size());
  for (int v : flow.band_vertices()) out.emplace_back(v, flow.vertex_phases()(v));
  std::sort(out.begin(), out.end());
  return out;
}

int ConvergenceMonitor::phase_changes(const std::vector<std::pair<int, int>>& before,
                                      const std::vector<std::pair<int, int>>& after) {
  int changed = 0;
  for (size_t i = 0, j = 0; i < before.size() && j < after.size();) {
    if (before[i].first < after[j].first) {
      ++i;
    } else if (after[j].first < before[i].first) {
      ++j;
    } else {
      changed += before[i++].second != after[j++].second;
    }
  }
  return changed;
}

ConvergenceMonitor::ConvergenceMonitor(const Vertices& V, const MeshTopology& t, const FlowOptions& options,
                                       const ZeroLevelSet& initial, double initial_energy, double mean_edge)
    : V_(V), t_(t), options_(options), mean_edge_(mean_edge), energies_{initial_energy} {
  crossings_ = crossings(initial);
  window_.push_back({crossings_, {}, 0.0, initial_energy});
}

bool ConvergenceMonitor::end_period(const ZeroLevelSet& curves, double energy, double flow_time,
                                    const LevelSetFlow& flow) {
  const double h = mean_edge_;
  const double tolerance = options_.convergence_tolerance * h;
  // Motion is compared with the tolerance scaled by the flow time it took, relative to reinit_interval steps of
  // h^2, so the small explicit steps are not mistaken for convergence.
  const double reference_time = options_.reinit_interval * h * h;
  const double scale = std::min(1.0, flow_time / reference_time);
  time_ += flow_time;
  const auto now = crossings(curves);
  const Motion moved = motion(crossings_, now);
  crossings_ = now;
  if (tolerance * scale > 0) {
    const double ratio = moved.mean / (tolerance * scale);
    if (first_ratio_ < 0) first_ratio_ = ratio;
    const double done = ratio <= 1 || first_ratio_ <= 1 ? 1.0 : std::log(first_ratio_ / ratio) / std::log(first_ratio_);
    progress_ = std::max(progress_, std::clamp(done, 0.0, 1.0));
  }
  // Net motion over the window (the oldest snapshot that is at most a reference time old, or kWindowPeriods
  // periods): each front's mean displacement must stay below the tolerance scaled to the window's flow time. A
  // front oscillating in place passes, one drifting does not, however the others behave.
  while (window_.size() > 1 && (time_ - window_[1].time >= reference_time || window_.size() > kWindowPeriods))
    window_.pop_front();
  const Snapshot& oldest = window_.front();
  const bool full_window = time_ - oldest.time >= reference_time || window_.size() == kWindowPeriods;
  const double window_scale = std::min(1.0, (time_ - oldest.time) / reference_time);
  const bool settled_in_window = full_window && motion(oldest.crossings, now).front_mean < tolerance * window_scale;
  // The labels stay: over the window J did not fall and the vertices that changed phase are at most the tolerance
  // times the crossings, per kWindowPeriods periods (a front moving d mean edges flips about d of its crossed
  // edges' ends). Where faces are many edges long, reinitialisation slides crossings along them by a fraction of
  // their length and the flow slides them back, so the crossings jitter by more than the tolerance while the
  // labels hold. Counted per period, not per flow time: the jitter comes with each reinitialisation.
  auto phases = band_phases(flow);
  const bool labels_stay = full_window && !oldest.phases.empty() &&
                           oldest.energy - energy <= kEnergyWindow * options_.convergence_tolerance * energy &&
                           phase_changes(oldest.phases, phases) <=
                               options_.convergence_tolerance * now.size() * window_.size() / kWindowPeriods;
  window_.push_back({now, std::move(phases), time_, energy});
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
  const bool quiet = moved.max < tolerance * scale || settled_in_window || labels_stay ||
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
