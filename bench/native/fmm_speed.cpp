// Speed of the narrow-band reinitialisation (distance_to_zero_set) as the engine runs it: the distance to a curve,
// marched over an 8-ring band around it, on meshes of 5K-100K vertices. The label of each row is a checksum of the
// distances, so two builds (before and after a change) can be compared for equal results as well as for speed.
//   segrefine_bench [--benchmark_repetitions=N ...]   (SEGREFINE_PSB_MESH=path overrides the real mesh's location)
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <memory>
#include <string>

#include "segrefine/fast_marching.h"
#include "segrefine/mesh_io.h"
#include "test_meshes.h"

using namespace segrefine;

namespace {

constexpr int kBandRings = 8;

// One reinitialisation problem: phi's zero set, the crossed faces and the band around them.
struct Case {
  test_meshes::Mesh mesh;
  MeshTopology t;
  Vector phi;
  std::vector<int> crossed;
  std::vector<char> active;
  int band_size = 0;
};

std::unique_ptr<Case> make_case(test_meshes::Mesh mesh, const std::function<double(const Vec3&)>& phi_at) {
  auto c = std::make_unique<Case>();
  c->mesh = std::move(mesh);
  c->t = build_topology(c->mesh.V, c->mesh.F);
  c->phi.resize(c->t.num_vertices);
  for (int v = 0; v < c->t.num_vertices; ++v) c->phi[v] = phi_at(c->mesh.V.row(v));
  std::vector<int> seeds;
  for (int f = 0; f < c->t.num_faces; ++f) {
    bool negative = false, positive = false;
    for (int k = 0; k < 3; ++k) (c->phi[c->mesh.F(f, k)] < 0 ? negative : positive) = true;
    if (!(negative && positive)) continue;
    c->crossed.push_back(f);
    for (int k = 0; k < 3; ++k) seeds.push_back(c->mesh.F(f, k));
  }
  const std::vector<int> band = k_ring(c->t, seeds, kBandRings);
  c->active.assign(c->t.num_vertices, 0);
  for (int v : band) c->active[v] = 1;
  c->band_size = static_cast<int>(band.size());
  return c;
}

void run(benchmark::State& state, const Case& c) {
  Vector distance = Vector::Constant(c.t.num_vertices, INFINITY);
  std::vector<int> touched;
  FastMarchingWorkspace workspace;
  auto reinitialise = [&] {
    distance_to_zero_set(c.mesh.V, c.mesh.F, c.t, c.phi, &c.crossed, INFINITY, &c.active, distance, touched, workspace);
  };
  for (auto _ : state) {
    reinitialise();
    for (int v : touched) distance[v] = INFINITY;  // as the engine does between calls
  }
  reinitialise();
  double checksum = 0;
  for (int v : touched) checksum += distance[v];
  state.counters["band"] = c.band_size;
  state.counters["per_vertex"] = benchmark::Counter(
      static_cast<double>(touched.size()), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  char label[64];
  std::snprintf(label, sizeof label, "checksum %.17g", checksum);
  state.SetLabel(label);
}

double circle(const Vec3& x) { return (x - Vec3(0.5, 0.5, 0)).norm() - 0.3; }

double wavy_latitude(const Vec3& x) { return x.z() - 0.2 - 0.15 * std::sin(3 * std::atan2(x.y(), x.x())); }

void register_grid(int n) {
  auto mesh = test_meshes::grid(n, n);
  test_meshes::jitter_grid(mesh, n, n, 0.3, 11);
  std::shared_ptr<Case> c = make_case(std::move(mesh), circle);
  benchmark::RegisterBenchmark(("jittered_grid/" + std::to_string(c->t.num_vertices)).c_str(),
                               [c](benchmark::State& s) { run(s, *c); });
}

void register_sphere(int level) {
  std::shared_ptr<Case> c = make_case(test_meshes::icosphere(level), wavy_latitude);
  benchmark::RegisterBenchmark(("icosphere/" + std::to_string(c->t.num_vertices)).c_str(),
                               [c](benchmark::State& s) { run(s, *c); });
}

// A real scanned mesh (irregular, with obtuse triangles), cut by a plane through its centroid; skipped if absent.
void register_psb() {
  const char* env = std::getenv("SEGREFINE_PSB_MESH");
  const std::string path = env ? env : SEGREFINE_SOURCE_DIR "/../shared/data/psb/off/102.off";
  if (!std::ifstream(path)) return;
  test_meshes::Mesh mesh;
  read_mesh(path, mesh.V, mesh.F);
  const Vec3 centre = mesh.V.colwise().mean();
  std::shared_ptr<Case> c =
      make_case(std::move(mesh), [centre](const Vec3& x) { return (x - centre).dot(Vec3(0.6, 0.8, 0)); });
  benchmark::RegisterBenchmark(("psb_102/" + std::to_string(c->t.num_vertices)).c_str(),
                               [c](benchmark::State& s) { run(s, *c); });
}

}  // namespace

int main(int argc, char** argv) {
  for (int n : {70, 141, 316}) register_grid(n);
  for (int level : {5, 6}) register_sphere(level);
  register_psb();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
