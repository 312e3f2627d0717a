// Synthetic pose graphs for SE2 and SE3, seeded so that a graph is reproducible from its options;
// used by the tests, benchmarks and examples (no data files needed).  Two families:
//
// make_synthetic_graph<G>(SyntheticOptions): the helix of the first benchmarks, a ground-truth
// trajectory with noisy relative measurements (odometry between consecutive poses and loop
// closures between poses one lap apart) and the dead-reckoning initial guess that chains the
// odometry.  Every step moves `step` forward in the body frame, turns by 2 pi / poses_per_lap
// about the body z axis and, in SE3, climbs `climb` (a circle in SE2).  Its random draws are
// frozen: benchmarks compare results across versions for the same options.
//
// make_graph<G>(GeneratorOptions): the shapes of the standard benchmark datasets.
//   Sphere     (SE3, like g2o's sphere2500) rings of poses_per_ring poses on a sphere of
//              `radius`: ring r at polar angle pi (r + 1) / (rings + 1), pose m of a ring at
//              azimuth 2 pi (m + r / 4) / poses_per_ring; body x along the ring (east), body z
//              the outward normal.  Odometry runs along each ring and on to the next; every
//              pose of ring r >= 1 closes a loop to the nearest pose (Euclidean, first index on
//              a tie) of ring r - 1.
//   Torus      (SE3) the same on a torus of major radius `radius` and tube radius
//              `tube_radius`: ring r at tube angle 2 pi r / rings, pose m at angle
//              2 pi (m + r / 4) / poses_per_ring about the z axis; with three rings or more the
//              poses of the last ring also close to the nearest pose of ring 0 (the tube wraps).
//   Grid       (SE2 and SE3, like M3500 / city10000) a random walk on a lattice of `cells` cells
//              per side (spacing cell_size), from the cell ((cells - 1) / 2, ...) heading +x:
//              each pose moves one cell along its body x axis and then turns by 90 degrees with
//              probability turn_probability (SE2: left or right; SE3: yaw or pitch, either
//              sign), so odometry is (cell_size e_x, turn); a heading whose next move would
//              leave the box is replaced by a uniform choice among the turns, and the U-turn,
//              that stay inside.  A pose entering a cell visited before closes a loop to the
//              first pose that visited it.
//   Manhattan  the Grid walk kept in a plane: the same as Grid for SE2; for SE3 the walk stays
//              at z = 0 and turns about the body z axis only.
// Each loop closure is kept with probability loop_closure_probability.  Measurements are
// Z = (X_i^-1 X_j) exp(n), n ~ N(0, diag(sigma^2)) with the odometry or the loop-closure sigmas
// (translation coordinates, then rotation coordinates), and carry information diag(1/sigma^2)
// and sqrt_information diag(1/sigma).  Then round(outlier_fraction * #loop closures) closures,
// chosen uniformly, are replaced by outliers: a uniform rotation and a translation uniform in
// [-extent, extent]^d (extent: the sphere radius, radius + tube_radius, or cells * cell_size),
// redrawn (up to 1000 times) until the whitened error |L log(Z^-1 X_i^-1 X_j)| is at least
// 10 sqrt(Dof), with the information of an inlier closure.  The edges are the num_poses - 1
// odometry edges (k - 1, k) in order, then the loop closures (i, j), i < j, by increasing j
// (the torus's closures of the last ring to ring 0 come last).
// truth holds the trajectory (pose 0 is the identity only for make_synthetic_graph), initial
// chains the odometry from truth[0]; no pose is fixed (the gauge is the caller's choice).
// Two random streams derive from the seed, one for the structure (walk, closures, outliers) and
// one for the noise, so add_noise = false gives the same graph with exact measurements.
// G is SE2 or SE3 over float or double; sphere, torus: SE3 only.  Bad options throw
// std::invalid_argument.  2500 poses take milliseconds.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <stdexcept>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <vector>

#include "../detail/checks.hpp"
#include "../se2.hpp"
#include "../se3.hpp"
#include "../so3.hpp"
#include "graph.hpp"

namespace liekit::posegraph {

struct SyntheticOptions {
  int num_poses = 200;
  int poses_per_lap = 40;
  double step = 1.0;                   // forward motion per pose
  double climb = 0.1;                  // rise per pose (SE3 only)
  double translation_sigma = 0.05;     // per translation coordinate of the noise
  double rotation_sigma = 0.01;        // per rotation coordinate of the noise, radians
  double loop_closure_fraction = 1.0;  // share of the poses with a closure one lap back
  std::uint64_t seed = 1;
};

// G is SE2 or SE3 (or any group whose tangent is [translation (PointDim), rotation]).
template <LieGroupType G>
Graph<G> make_synthetic_graph(const SyntheticOptions& options) {
  using Tangent = typename G::Tangent;
  using S = typename G::Scalar;
  constexpr int kTrans = G::PointDim, kRot = G::Dof - G::PointDim;
  static_assert(kRot >= 1, "make_synthetic_graph needs a rigid-motion group (SE2, SE3)");
  if (options.num_poses < 2 || options.poses_per_lap < 3 || !(options.translation_sigma > 0) ||
      !(options.rotation_sigma > 0) || !(options.loop_closure_fraction >= 0) ||
      !(options.loop_closure_fraction <= 1)) {
    throw std::invalid_argument(
        "make_synthetic_graph: need num_poses >= 2, poses_per_lap >= 3, sigmas > 0 and "
        "loop_closure_fraction in [0, 1]");
  }

  std::mt19937_64 urbg(options.seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  Tangent motion = Tangent::Zero();
  motion(0) = S(options.step);
  if constexpr (kTrans == 3) motion(2) = S(options.climb);
  motion(G::Dof - 1) = S(2 * std::numbers::pi / options.poses_per_lap);

  Tangent sigma;
  sigma.template head<kTrans>().setConstant(S(options.translation_sigma));
  sigma.template tail<kRot>().setConstant(S(options.rotation_sigma));
  const typename G::Jacobian sqrt_information = sigma.cwiseInverse().asDiagonal();
  const typename G::Jacobian information = sqrt_information.transpose() * sqrt_information;

  const auto measure = [&](const G& xi, const G& xj) {
    Tangent n;
    for (int k = 0; k < G::Dof; ++k) n(k) = sigma(k) * S(normal(urbg));
    return xi.between(xj).rplus(n);
  };

  Graph<G> graph;
  const auto n = static_cast<std::size_t>(options.num_poses);
  graph.truth.reserve(n);
  graph.truth.push_back(G::Identity());
  for (std::size_t k = 1; k < n; ++k) graph.truth.push_back(graph.truth.back().rplus(motion));

  graph.initial.push_back(graph.truth.front());
  for (int k = 1; k < options.num_poses; ++k) {
    const std::size_t j = static_cast<std::size_t>(k);
    const G z = measure(graph.truth[j - 1], graph.truth[j]);
    graph.edges.push_back({k - 1, k, z, sqrt_information, information});
    graph.initial.push_back(graph.initial.back() * z);
  }
  for (int k = options.poses_per_lap; k < options.num_poses; ++k) {
    if (unit(urbg) >= options.loop_closure_fraction) continue;
    const int i = k - options.poses_per_lap;
    const G z =
        measure(graph.truth[static_cast<std::size_t>(i)], graph.truth[static_cast<std::size_t>(k)]);
    graph.edges.push_back({i, k, z, sqrt_information, information});
  }
  return graph;
}

// ---- make_graph: sphere, torus, grid, manhattan ---------------------------------------------

enum class Shape { Sphere, Torus, Grid, Manhattan };

constexpr const char* to_string(Shape shape) {
  switch (shape) {
    case Shape::Sphere:
      return "sphere";
    case Shape::Torus:
      return "torus";
    case Shape::Grid:
      return "grid";
    case Shape::Manhattan:
      return "manhattan";
  }
  return "unknown";
}

struct GeneratorOptions {
  Shape shape = Shape::Grid;
  int num_poses = 2500;
  // Sphere and torus: a ring is one lap; rings = ceil(num_poses / poses_per_ring) >= 2.
  int poses_per_ring = 50;
  double radius = 50.0;       // sphere radius; torus: major radius (centre of the tube)
  double tube_radius = 10.0;  // torus only, in (0, radius)
  // Grid and Manhattan: one cell per pose inside a box of cells^d cells.
  int cells = 20;
  double cell_size = 1.0;
  double turn_probability = 0.3;
  // Each candidate loop closure is kept with this probability (sphere, torus: one candidate
  // per pose from the second ring on; grid: one per revisit of a cell).
  double loop_closure_probability = 1.0;
  double odometry_translation_sigma = 0.05;  // per coordinate
  double odometry_rotation_sigma = 0.01;     // per coordinate, radians
  double loop_translation_sigma = 0.1;
  double loop_rotation_sigma = 0.02;
  double outlier_fraction = 0.0;  // share of the loop closures replaced by outliers, in [0, 1]
  bool add_noise = true;          // false: exact measurements, same information
  std::uint64_t seed = 1;
};

template <LieGroupType G>
struct GeneratedGraph {
  Graph<G> graph;
  int num_odometry = 0;       // edges [0, num_odometry) are odometry (k - 1, k), the rest closures
  std::vector<int> outliers;  // indices into graph.edges of the outlier closures, increasing
};

namespace detail {

// A pose of the trajectory in double before the cast to G: world-from-body rotation and position.
struct Frame {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
};

struct Layout {
  std::vector<Frame> frames;
  std::vector<std::pair<int, int>> closures;  // (i, j), i < j
  double extent = 1.0;                        // half-width of the box outliers are drawn in
};

// splitmix64 of (seed, stream): independent generator seeds for the structure and the noise.
constexpr std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// forward and normal are orthonormal: body x = forward, body z = normal, body y = z x x.
inline Frame surface_frame(const Eigen::Vector3d& position, const Eigen::Vector3d& forward,
                           const Eigen::Vector3d& normal) {
  Frame f;
  f.R.col(0) = forward;
  f.R.col(1) = normal.cross(forward);
  f.R.col(2) = normal;
  f.t = position;
  return f;
}

// The pose of [first, first + count) nearest to p (the first one on a tie).
inline int nearest_in_ring(const std::vector<Frame>& frames, int first, int count,
                           const Eigen::Vector3d& p) {
  int best = first;
  double best_d2 = (frames[static_cast<std::size_t>(first)].t - p).squaredNorm();
  for (int k = first + 1; k < first + count; ++k) {
    const double d2 = (frames[static_cast<std::size_t>(k)].t - p).squaredNorm();
    if (d2 < best_d2) {
      best = k;
      best_d2 = d2;
    }
  }
  return best;
}

// Closures of every pose of ring r >= 1 to ring r - 1 and, with wrap, of the last ring to ring 0.
inline void ring_closures(Layout& layout, int per_ring, bool wrap, double probability,
                          std::mt19937_64& urbg) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int n = static_cast<int>(layout.frames.size());
  const int rings = (n + per_ring - 1) / per_ring;
  for (int k = per_ring; k < n; ++k) {
    const int ring = k / per_ring;
    const Eigen::Vector3d p = layout.frames[static_cast<std::size_t>(k)].t;
    if (unit(urbg) < probability) {
      layout.closures.emplace_back(
          nearest_in_ring(layout.frames, (ring - 1) * per_ring, per_ring, p), k);
    }
  }
  if (!wrap || rings < 3) return;
  for (int k = (rings - 1) * per_ring; k < n; ++k) {
    const Eigen::Vector3d p = layout.frames[static_cast<std::size_t>(k)].t;
    if (unit(urbg) < probability) {
      layout.closures.emplace_back(nearest_in_ring(layout.frames, 0, per_ring, p), k);
    }
  }
}

inline Layout sphere_layout(const GeneratorOptions& o, std::mt19937_64& urbg) {
  using std::numbers::pi;
  Layout layout;
  const int per_ring = o.poses_per_ring, rings = (o.num_poses + per_ring - 1) / per_ring;
  for (int k = 0; k < o.num_poses; ++k) {
    const int r = k / per_ring, m = k % per_ring;
    const double theta = pi * (r + 1) / (rings + 1), phi = 2 * pi * (m + 0.25 * r) / per_ring;
    const Eigen::Vector3d normal(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                 std::cos(theta));
    const Eigen::Vector3d east(-std::sin(phi), std::cos(phi), 0.0);
    layout.frames.push_back(surface_frame(o.radius * normal, east, normal));
  }
  ring_closures(layout, per_ring, false, o.loop_closure_probability, urbg);
  layout.extent = o.radius;
  return layout;
}

inline Layout torus_layout(const GeneratorOptions& o, std::mt19937_64& urbg) {
  using std::numbers::pi;
  Layout layout;
  const int per_ring = o.poses_per_ring, rings = (o.num_poses + per_ring - 1) / per_ring;
  for (int k = 0; k < o.num_poses; ++k) {
    const int r = k / per_ring, m = k % per_ring;
    const double v = 2 * pi * r / rings, u = 2 * pi * (m + 0.25 * r) / per_ring;
    const Eigen::Vector3d radial(std::cos(u), std::sin(u), 0.0);
    const Eigen::Vector3d normal = std::cos(v) * radial + std::sin(v) * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d forward(-std::sin(u), std::cos(u), 0.0);
    layout.frames.push_back(
        surface_frame(o.radius * radial + o.tube_radius * normal, forward, normal));
  }
  ring_closures(layout, per_ring, true, o.loop_closure_probability, urbg);
  layout.extent = o.radius + o.tube_radius;
  return layout;
}

// The lattice walk; planar keeps it at z = 0 with yaw turns only.  Rotations are integer
// matrices (exact multiples of 90 degrees), positions integer cells times cell_size.
inline Layout grid_layout(const GeneratorOptions& o, bool planar, std::mt19937_64& urbg) {
  using Mat = Eigen::Matrix3i;
  using Vec = Eigen::Vector3i;
  Mat yaw, pitch;
  yaw << 0, -1, 0, 1, 0, 0, 0, 0, 1;    // Rz(+90 degrees)
  pitch << 0, 0, 1, 0, 1, 0, -1, 0, 0;  // Ry(+90 degrees)
  std::vector<Mat> turns{yaw, yaw.transpose()};
  if (!planar) {
    turns.push_back(pitch);
    turns.push_back(pitch.transpose());
  }
  const Mat u_turn = yaw * yaw;

  const int c = o.cells, dims = planar ? 2 : 3;
  const auto inside = [&](const Vec& cell) {
    for (int a = 0; a < 3; ++a) {
      const int hi = a < dims ? c : 1;
      if (cell(a) < 0 || cell(a) >= hi) return false;
    }
    return true;
  };
  const auto key = [&](const Vec& cell) {
    const auto w = static_cast<std::int64_t>(c);
    return cell(0) + w * (cell(1) + w * cell(2));
  };
  const auto frame = [&](const Mat& R, const Vec& cell) {
    return Frame{R.cast<double>(), o.cell_size * cell.cast<double>()};
  };

  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto pick = [&](std::size_t size) {
    return std::uniform_int_distribution<std::size_t>(0, size - 1)(urbg);
  };
  // the heading for the next move, drawn at the current cell: a turn with turn_probability, and
  // a uniform choice among the turns (and the U-turn) that stay inside when it would leave the
  // box (never empty: the U-turn goes back into the box as cells >= 2)
  const auto choose = [&](const Mat& R, const Vec& cell) {
    Mat next = R;
    if (unit(urbg) < o.turn_probability) next = R * turns[pick(turns.size())];
    if (inside(cell + next.col(0))) return next;
    std::vector<Mat> allowed;
    for (const Mat& turn : turns) {
      if (inside(cell + (R * turn).col(0))) allowed.push_back(R * turn);
    }
    if (inside(cell + (R * u_turn).col(0))) allowed.push_back(R * u_turn);
    return allowed[pick(allowed.size())];
  };
  Layout layout;
  const int start = (c - 1) / 2;  // one move along +x stays inside, for every c >= 2
  Vec cell(start, start, planar ? 0 : start);
  Mat R = Mat::Identity();
  std::unordered_map<std::int64_t, int> first_visit;
  first_visit.emplace(key(cell), 0);
  layout.frames.push_back(frame(R, cell));
  for (int k = 1; k < o.num_poses; ++k) {
    cell += R.col(0);  // move one cell forward, then turn: X_{k-1}^-1 X_k = (cell_size e_x, turn)
    R = choose(R, cell);
    layout.frames.push_back(frame(R, cell));
    const auto [it, fresh] = first_visit.try_emplace(key(cell), k);
    if (!fresh && unit(urbg) < o.loop_closure_probability)
      layout.closures.emplace_back(it->second, k);
  }
  layout.extent = c * o.cell_size;
  return layout;
}

template <LieGroupType G>
G to_group(const Frame& f) {
  using S = typename G::Scalar;
  if constexpr (G::PointDim == 2) {
    return G::from_xy_theta(S(f.t(0)), S(f.t(1)), S(std::atan2(f.R(1, 0), f.R(0, 0))));
  } else {
    const Eigen::Matrix<S, 3, 3> R = f.R.cast<S>();
    const Eigen::Matrix<S, 3, 1> t = f.t.cast<S>();
    return G::from_parts(SO3<S>::from_matrix(R), t);
  }
}

inline bool is_probability(double p) {
  return p >= 0 && p <= 1;
}
inline bool is_positive(double x) {
  return x > 0 && std::isfinite(x);
}

template <LieGroupType G>
void validate(const GeneratorOptions& o) {
  using liekit::detail::require;
  constexpr const char* where = "posegraph::make_graph";
  const bool ring = o.shape == Shape::Sphere || o.shape == Shape::Torus;
  const bool lattice = o.shape == Shape::Grid || o.shape == Shape::Manhattan;
  require(ring || lattice, where, "unknown shape ", static_cast<int>(o.shape));
  require(o.num_poses >= 2, where, "num_poses must be >= 2, got ", o.num_poses);
  require(is_positive(o.odometry_translation_sigma) && is_positive(o.odometry_rotation_sigma) &&
              is_positive(o.loop_translation_sigma) && is_positive(o.loop_rotation_sigma),
          where, "the odometry and loop-closure sigmas must be finite and > 0, got ",
          "odometry_translation_sigma = ", o.odometry_translation_sigma,
          ", odometry_rotation_sigma = ", o.odometry_rotation_sigma,
          ", loop_translation_sigma = ", o.loop_translation_sigma,
          ", loop_rotation_sigma = ", o.loop_rotation_sigma);
  require(is_probability(o.loop_closure_probability), where,
          "loop_closure_probability must be in [0, 1], got ", o.loop_closure_probability);
  require(is_probability(o.outlier_fraction), where, "outlier_fraction must be in [0, 1], got ",
          o.outlier_fraction);
  if (ring) {
    require(G::PointDim == 3, where, to_string(o.shape), " graphs are SE3 only");
    require(o.poses_per_ring >= 3, where, "poses_per_ring must be >= 3, got ", o.poses_per_ring);
    require(o.num_poses > o.poses_per_ring, where, "num_poses (", o.num_poses,
            ") must exceed poses_per_ring (", o.poses_per_ring, "): two rings at least");
    require(is_positive(o.radius), where, "radius must be finite and > 0, got ", o.radius);
  }
  if (o.shape == Shape::Torus) {
    require(is_positive(o.tube_radius) && o.tube_radius < o.radius, where,
            "tube_radius must be in (0, radius), got ", o.tube_radius);
  }
  if (lattice) {
    require(o.cells >= 2 && o.cells <= (1 << 20), where, "cells must be in [2, 2^20], got ",
            o.cells);
    require(is_positive(o.cell_size), where, "cell_size must be finite and > 0, got ", o.cell_size);
    require(is_probability(o.turn_probability), where, "turn_probability must be in [0, 1], got ",
            o.turn_probability);
  }
}

// The noise of one kind of measurement: sigma per tangent coordinate, translation then rotation.
template <class G>
struct NoiseModel {
  typename G::Tangent sigma;
  typename G::Jacobian sqrt_information, information;
};

template <class G>
NoiseModel<G> noise_model(double translation_sigma, double rotation_sigma) {
  using S = typename G::Scalar;
  constexpr int kTrans = G::PointDim, kRot = G::Dof - G::PointDim;
  NoiseModel<G> m;
  m.sigma.template head<kTrans>().setConstant(S(translation_sigma));
  m.sigma.template tail<kRot>().setConstant(S(rotation_sigma));
  m.sqrt_information = m.sigma.cwiseInverse().asDiagonal();
  m.information = m.sqrt_information.transpose() * m.sqrt_information;
  return m;
}

template <class G>
Layout layout_of(const GeneratorOptions& options, std::mt19937_64& structure) {
  if (options.shape == Shape::Sphere) return sphere_layout(options, structure);
  if (options.shape == Shape::Torus) return torus_layout(options, structure);
  const bool planar = G::PointDim == 2 || options.shape == Shape::Manhattan;
  return grid_layout(options, planar, structure);
}

// The odometry edges (k - 1, k), then the closures, each Z = (X_i^-1 X_j) exp(n) with n drawn
// from noise (drawn even when add_noise is false).
template <class G>
void add_measurements(Graph<G>& graph, const Layout& layout, const GeneratorOptions& options,
                      std::mt19937_64& noise) {
  using S = typename G::Scalar;
  const NoiseModel<G> odometry =
      noise_model<G>(options.odometry_translation_sigma, options.odometry_rotation_sigma);
  const NoiseModel<G> loop =
      noise_model<G>(options.loop_translation_sigma, options.loop_rotation_sigma);
  std::normal_distribution<double> normal;
  const auto add_edge = [&](int i, int j, const NoiseModel<G>& m) {
    const G truth =
        graph.truth[static_cast<std::size_t>(i)].between(graph.truth[static_cast<std::size_t>(j)]);
    typename G::Tangent n;
    for (int k = 0; k < G::Dof; ++k) n(k) = m.sigma(k) * S(normal(noise));
    const G z = options.add_noise ? truth.rplus(n) : truth;
    graph.edges.push_back({i, j, z, m.sqrt_information, m.information});
  };
  const int num_poses = options.num_poses;
  graph.edges.reserve(static_cast<std::size_t>(num_poses - 1) + layout.closures.size());
  for (int k = 1; k < num_poses; ++k) add_edge(k - 1, k, odometry);
  for (const auto& [i, j] : layout.closures) add_edge(i, j, loop);
}

// initial: truth[0], then the odometry edges 0 .. n - 2 chained.
template <class G>
void chain_odometry(Graph<G>& graph) {
  const std::size_t n = graph.truth.size();
  graph.initial.reserve(n);
  graph.initial.push_back(graph.truth.front());
  for (std::size_t k = 1; k < n; ++k) {
    graph.initial.push_back(graph.initial.back() * graph.edges[k - 1].measurement);
  }
}

// count of the indices 0 .. size - 1, a uniform sample (partial Fisher-Yates), increasing.
inline std::vector<int> uniform_sample(int size, int count, std::mt19937_64& urbg) {
  std::vector<int> order(static_cast<std::size_t>(size));
  for (int k = 0; k < size; ++k) order[static_cast<std::size_t>(k)] = k;
  for (int k = 0; k < count; ++k) {
    std::uniform_int_distribution<int> draw(k, size - 1);
    std::swap(order[static_cast<std::size_t>(k)], order[static_cast<std::size_t>(draw(urbg))]);
  }
  std::vector<int> sample(order.begin(), order.begin() + count);
  std::sort(sample.begin(), sample.end());
  return sample;
}

// A random element far from the truth of edge in its whitened metric: redrawn until the error
// reaches 10 sqrt(Dof), at most 1000 draws, the farthest kept.
template <class G>
G outlier_measurement(const Edge<G>& edge, const std::vector<G>& truth, double extent,
                      std::mt19937_64& urbg) {
  using S = typename G::Scalar;
  const G truth_inverse =
      truth[static_cast<std::size_t>(edge.j)].inverse() * truth[static_cast<std::size_t>(edge.i)];
  const double far = 10.0 * std::sqrt(static_cast<double>(G::Dof));
  G best = edge.measurement;
  double best_error = -1.0;
  for (int attempt = 0; attempt < 1000 && best_error < far; ++attempt) {
    G z = G::Random(urbg);
    z.translation() *= S(extent);
    const double error =
        static_cast<double>((edge.sqrt_information * (truth_inverse * z).log()).norm());
    if (error > best_error) {
      best = z;
      best_error = error;
    }
  }
  return best;
}

}  // namespace detail

// The graph of options.shape (see the top of the file).  G is SE2 or SE3 over float or double.
template <LieGroupType G>
GeneratedGraph<G> make_graph(const GeneratorOptions& options) {
  using S = typename G::Scalar;
  static_assert(std::is_same_v<typename G::Kernel, SE2Kernel<S>> ||
                    std::is_same_v<typename G::Kernel, SE3Kernel<S>>,
                "make_graph generates SE2 and SE3 graphs");
  detail::validate<G>(options);
  std::mt19937_64 structure(detail::stream_seed(options.seed, 0));
  std::mt19937_64 noise(detail::stream_seed(options.seed, 1));

  const detail::Layout layout = detail::layout_of<G>(options, structure);
  GeneratedGraph<G> result;
  Graph<G>& graph = result.graph;
  graph.truth.reserve(layout.frames.size());
  for (const auto& f : layout.frames) graph.truth.push_back(detail::to_group<G>(f));
  detail::add_measurements(graph, layout, options, noise);
  result.num_odometry = options.num_poses - 1;
  detail::chain_odometry(graph);

  const int num_closures = static_cast<int>(layout.closures.size());
  const int num_outliers =
      static_cast<int>(std::lround(options.outlier_fraction * static_cast<double>(num_closures)));
  result.outliers = detail::uniform_sample(num_closures, num_outliers, structure);
  for (int& e : result.outliers) {
    e += result.num_odometry;
    Edge<G>& edge = graph.edges[static_cast<std::size_t>(e)];
    edge.measurement = detail::outlier_measurement(edge, graph.truth, layout.extent, structure);
  }
  return result;
}

}  // namespace liekit::posegraph
