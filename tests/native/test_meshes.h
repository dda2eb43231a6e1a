// Analytic test meshes shared by the GoogleTest files.
#pragma once

#include <cmath>
#include <functional>
#include <map>
#include <random>

#include "segrefine/types.h"

namespace test_meshes {

struct Mesh {
  segrefine::Vertices V;
  segrefine::Faces F;
};

// Regular nx by ny grid on [0,1]^2 (z = 0), every quad split along the same diagonal (interior valence 6).
inline Mesh grid(int nx, int ny) {
  Mesh m;
  m.V.resize((nx + 1) * (ny + 1), 3);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) m.V.row(j * (nx + 1) + i) << double(i) / nx, double(j) / ny, 0.0;
  m.F.resize(2 * nx * ny, 3);
  int f = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
      m.F.row(f++) << a, b, d;
      m.F.row(f++) << a, d, c;
    }
  return m;
}

// Moves interior grid vertices by up to `amount` of the spacing (boundary vertices stay on the square's edges).
inline void jitter_grid(Mesh& m, int nx, int ny, double amount, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(-amount, amount);
  for (int j = 1; j < ny; ++j)
    for (int i = 1; i < nx; ++i) {
      m.V(j * (nx + 1) + i, 0) += d(rng) / nx;
      m.V(j * (nx + 1) + i, 1) += d(rng) / ny;
    }
}

// Lifts the (x, y) of every vertex to z = height(x, y).
inline void lift(Mesh& m, const std::function<double(double, double)>& height) {
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) m.V(i, 2) = height(m.V(i, 0), m.V(i, 1));
}

// Unit icosphere, outward winding, `level` subdivisions.
inline Mesh icosphere(int level) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<segrefine::Vec3> v = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                                    {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& p : v) p.normalize();
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      return mid[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<std::array<int, 3>> g;
    for (auto& tri : f) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), c = midpoint(tri[2], tri[0]);
      g.push_back({tri[0], a, c});
      g.push_back({tri[1], b, a});
      g.push_back({tri[2], c, b});
      g.push_back({a, b, c});
    }
    f = g;
  }
  Mesh m;
  m.V.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (size_t i = 0; i < v.size(); ++i) m.V.row(i) = v[i];
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (size_t i = 0; i < f.size(); ++i) m.F.row(i) << f[i][0], f[i][1], f[i][2];
  return m;
}

// A parametric (s, t) in [0,1]^2 grid mapped through `map`. With periodic_s the s = 0 and s = 1 columns are glued,
// `twist` reversing t across the seam (Moebius strip / Klein bottle when also periodic_t).
inline Mesh parametric(int ns, int nt, bool periodic_s, bool twist, bool periodic_t,
                       const std::function<segrefine::Vec3(double, double)>& map) {
  const int cols = periodic_s ? ns : ns + 1, rows = periodic_t ? nt : nt + 1;
  Mesh m;
  m.V.resize(cols * rows, 3);
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < cols; ++i) m.V.row(j * cols + i) = map(double(i) / ns, double(j) / nt);
  auto id = [&](int i, int j) {
    if (periodic_t) j = (j % nt + nt) % nt;
    if (periodic_s && i == ns) {
      i = 0;
      if (twist) j = periodic_t ? (nt - j) % nt : nt - j;
    }
    return j * cols + i;
  };
  m.F.resize(2 * ns * nt, 3);
  int f = 0;
  for (int j = 0; j < nt; ++j)
    for (int i = 0; i < ns; ++i) {
      const int a = id(i, j), b = id(i + 1, j), c = id(i, j + 1), d = id(i + 1, j + 1);
      m.F.row(f++) << a, b, d;
      m.F.row(f++) << a, d, c;
    }
  return m;
}

}  // namespace test_meshes
