#include "mapping/laser_mapping.hpp"

#include <Eigen/Dense>
#include <omp.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "common/kdtree.hpp"
#include "odometry/voxel_filter.hpp"

namespace sp {
namespace {

Pose pose_from(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) {
  Pose T = Pose::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = t;
  return T;
}

// At most kMaxK rows on the stack: the association runs for every feature point in every round, and heap
// matrices there cost a malloc and a free each (measured: 4 % of sp_odom's CPU with 0.4 m plane leaves).
using Neighbours = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::ColMajor, int(CubeMap::kMaxK), 3>;

// A-LOAM's plane through the neighbours: the least-squares n' with n' x = -1 (column-pivoting QR), whose
// length is 1/d. For A-LOAM's 5 neighbours on a fixed-size matrix: Eigen's dynamic-size QR of the same
// 5 x 3 system spent most of its time on the sizes.
Eigen::Vector3d plane_normal_times_d(const Neighbours& nb) {
  if (nb.rows() == 5) {
    const Eigen::Matrix<double, 5, 3> a = nb;
    return a.colPivHouseholderQr().solve(-Eigen::Matrix<double, 5, 1>::Ones());
  }
  const Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, int(CubeMap::kMaxK), 1> minus_ones =
      -Eigen::VectorXd::Ones(nb.rows());
  return nb.colPivHouseholderQr().solve(minus_ones);
}

// The k nearest map points of x, when the farthest of them is within the limit; with `viewpoints`, the
// sensor position each was seen from (false: some point's is not known).
bool close_neighbours(const CubeMap& map, CubeMap::Layer layer, const Eigen::Vector3d& x, int k, double max_dist_sq,
                      Neighbours& points, Neighbours* viewpoints, bool& viewpoints_known) {
  Eigen::Vector3f nearest[CubeMap::kMaxK];
  float d2[CubeMap::kMaxK];
  std::uint32_t views[CubeMap::kMaxK];
  const std::size_t want = std::min(std::size_t(k), CubeMap::kMaxK);
  if (map.knn_within(layer, x.cast<float>(), want, max_dist_sq, nearest, d2, viewpoints ? views : nullptr) != want)
    return false;
  points.resize(Eigen::Index(want), 3);
  for (std::size_t i = 0; i < want; ++i) points.row(Eigen::Index(i)) = nearest[i].cast<double>().transpose();
  viewpoints_known = viewpoints != nullptr;
  if (viewpoints) {
    viewpoints->resize(Eigen::Index(want), 3);
    Eigen::Vector3d o;
    for (std::size_t i = 0; i < want && viewpoints_known; ++i) {
      viewpoints_known = map.viewpoint(views[i], o);
      viewpoints->row(Eigen::Index(i)) = o.transpose();
    }
  }
  return true;
}

// A-LOAM's plane through the neighbours, n' x + d = 0 with |n| = 1; false when they are nearly collinear
// (MappingConfig::plane_min_spread) or one lies farther than plane_max_deviation from it.
bool fit_plane(const Neighbours& nb, const MappingConfig& cfg, Eigen::Vector3d& n, double& d) {
  if (cfg.plane_min_spread > 0) {
    const Neighbours centred = nb.rowwise() - nb.colwise().mean();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    eig.computeDirect(centred.transpose() * centred, Eigen::EigenvaluesOnly);
    if (eig.eigenvalues()[1] < cfg.plane_min_spread * eig.eigenvalues()[2]) return false;  // ascending
  }
  n = plane_normal_times_d(nb);
  const double norm = n.norm();
  if (!(norm > 0.0)) return false;
  d = 1.0 / norm;
  n /= norm;
  return ((nb * n).array() + d).abs().maxCoeff() <= cfg.plane_max_deviation;
}

const std::vector<Eigen::Vector3f>* normals_of_points(const std::vector<Eigen::Vector3f>& normals) {
  return normals.empty() ? nullptr : &normals;
}

}  // namespace

void NormalEquations::add(const Eigen::Vector3d& Rp, const Eigen::Vector3d& u) {
  Eigen::Matrix<double, 6, 1> J;
  J << u, Rp.cross(u) / lever;
  JtJ.noalias() += J * J.transpose();
  ++rows;
}

LaserMapping::LaserMapping(const MappingConfig& cfg)
    : cfg_(cfg),
      map_(cfg.grid),
      min_edge_sine_(std::sin(cfg.edge_min_slope_deg * M_PI / 180.0)),
      min_normal_cosine_(std::cos(cfg.plane_max_normal_angle_deg * M_PI / 180.0)),
      min_ground_cosine_(std::cos(cfg.two_step_ground_deg * M_PI / 180.0)) {}

std::vector<Eigen::Vector3f> LaserMapping::own_normals(const PointCloud& surfs, const PointCloud& around) const {
  std::vector<Eigen::Vector3f> normals(surfs.size(), Eigen::Vector3f::Zero());
  KdTree tree;
  tree.build(around);
  const std::size_t want = std::min(std::size_t(cfg_.neighbours), CubeMap::kMaxK);
#pragma omp parallel for num_threads(cfg_.threads) schedule(dynamic, 64) if (cfg_.threads > 1 && !omp_in_parallel())
  for (int i = 0; i < int(surfs.size()); ++i) {
    std::size_t idx[CubeMap::kMaxK];
    float d2[CubeMap::kMaxK];
    const PointXYZI& s = surfs[std::size_t(i)];
    if (tree.knn_within(Eigen::Vector3f(s.x, s.y, s.z), want, cfg_.max_neighbour_dist_sq, idx, d2) != want) continue;
    Neighbours nb(Eigen::Index(want), 3);
    for (std::size_t j = 0; j < want; ++j) nb.row(Eigen::Index(j)) = around[idx[j]].xyzd().transpose();
    Eigen::Vector3d n;
    double d = 0;
    if (fit_plane(nb, cfg_, n, d)) normals[std::size_t(i)] = n.cast<float>();
  }
  return normals;
}

// Edges (section 3): a line when the neighbours' covariance has one dominant eigenvalue; the residual
// uses two points on the line around the centroid.
bool LaserMapping::edge_of(const Eigen::Vector3d& p, const Pose& T_w_curr, double max_dist_sq,
                           Associations::Line& line) const {
  Neighbours nb, seen_from;
  bool seen_known = false;
  const Eigen::Vector3d x = T_w_curr * p;
  if (!close_neighbours(map_, CubeMap::Layer::edges, x, cfg_.neighbours, max_dist_sq, nb,
                        strict_ && cfg_.same_side ? &seen_from : nullptr, seen_known))
    return false;
  const Eigen::Vector3d centre = nb.colwise().mean().transpose();
  const Neighbours centred = nb.rowwise() - centre.transpose();
  const Eigen::Matrix3d covariance = centred.transpose() * centred / double(nb.rows());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(covariance);  // closed form (3 x 3), eigenvalues ascending
  if (eig.eigenvalues()[2] <= cfg_.edge_eigen_ratio * eig.eigenvalues()[1]) return false;
  const Eigen::Vector3d direction = eig.eigenvectors().col(2);
  if (std::abs(direction.z()) < min_edge_sine_) return false;  // a ring's trace (MappingConfig::edge_min_slope_deg)
  if (seen_known) {  // MappingConfig::same_side: each neighbour seen from the scan's half about the line
    const auto across = [&](const Eigen::Vector3d& v) { return Eigen::Vector3d(v - direction * direction.dot(v)); };
    const Eigen::Vector3d now = across(T_w_curr.translation() - x);
    for (Eigen::Index j = 0; j < nb.rows(); ++j)
      if (now.dot(across(seen_from.row(j).transpose() - nb.row(j).transpose())) <= 0) return false;
  }
  line = {p, centre + cfg_.edge_half_length * direction, centre - cfg_.edge_half_length * direction};
  return true;
}

// Planes (section 3): least squares n' x = -1 over the neighbours (QR), d = 1/|n'|, n = n'/|n'|;
// rejected when a neighbour lies farther than plane_max_deviation from it, and (beyond A-LOAM) when the
// neighbours are nearly collinear (see MappingConfig::plane_min_spread), and when the scan's own points
// there make another plane (MappingConfig::plane_max_normal_angle_deg).
bool LaserMapping::plane_of(const Eigen::Vector3d& p, const Pose& T_w_curr, double max_dist_sq,
                            Associations::Plane& plane, const Eigen::Vector3f& normal) const {
  Neighbours nb, seen_from;
  bool seen_known = false;
  if (!close_neighbours(map_, CubeMap::Layer::planes, T_w_curr * p, cfg_.neighbours, max_dist_sq, nb,
                        cfg_.same_side ? &seen_from : nullptr, seen_known))
    return false;
  Eigen::Vector3d n;
  double d = 0;
  if (!fit_plane(nb, cfg_, n, d)) return false;
  // MappingConfig::same_side: every neighbour seen from the side of the plane the scan sees it from.
  const bool same_side =
      !seen_known || (((seen_from * n).array() + d) * (n.dot(T_w_curr.translation()) + d)).minCoeff() > 0;
  // MappingConfig::plane_max_normal_angle_deg: the plane the scan's own points make there, if they make one.
  const bool same_plane = normal.squaredNorm() == 0 ||
                          std::abs(n.dot(T_w_curr.linear() * normal.cast<double>())) >= min_normal_cosine_;
  if (strict_ && !(same_side && same_plane)) return false;
  plane = {p, n, d, same_side && same_plane};
  return true;
}

// Each point's association is independent of the others: they are found side by side (a second core when
// the guesses do not already take both) and kept in the points' order, so that the problem, and the
// solution, are the same on any number of threads.
LaserMapping::Associations LaserMapping::associate(const PointCloud& corners, const PointCloud& surfs,
                                                   const Pose& T_w_curr, double max_dist_sq,
                                                   const Associations* previous,
                                                   const std::vector<Eigen::Vector3f>* surf_normals) const {
  const int nc = int(corners.size()), n = nc + int(surfs.size());
  Associations found;
  found.line_of.resize(corners.size());
  found.plane_of.resize(surfs.size());
  found.matched.assign(std::size_t(n), 0);
  found.world.resize(std::size_t(n));
  const bool reuse = previous != nullptr && cfg_.reassociate_distance > 0 && previous->world.size() == std::size_t(n);
  const float reuse_sq = float(cfg_.reassociate_distance * cfg_.reassociate_distance);
#pragma omp parallel for num_threads(cfg_.threads) schedule(dynamic, 64) if (cfg_.threads > 1 && !omp_in_parallel())
  for (int i = 0; i < n; ++i) {
    const std::size_t k = std::size_t(i);
    const Eigen::Vector3d p = i < nc ? corners[k].xyzd() : surfs[k - std::size_t(nc)].xyzd();
    const Eigen::Vector3f x = (T_w_curr * p).cast<float>();
    if (reuse && (x - previous->world[k]).squaredNorm() < reuse_sq) {
      found.world[k] = previous->world[k];  // from where it was associated: small moves add up
      found.matched[k] = previous->matched[k];
      if (i < nc) found.line_of[k] = previous->line_of[k];
      else found.plane_of[k - std::size_t(nc)] = previous->plane_of[k - std::size_t(nc)];
      continue;
    }
    found.world[k] = x;
    found.matched[k] = i < nc ? edge_of(p, T_w_curr, max_dist_sq, found.line_of[k])
                              : plane_of(p, T_w_curr, max_dist_sq, found.plane_of[k - std::size_t(nc)],
                                         surf_normals ? (*surf_normals)[k - std::size_t(nc)] : Eigen::Vector3f::Zero());
  }
  for (int i = 0; i < nc; ++i)
    if (found.matched[std::size_t(i)]) found.lines.push_back(found.line_of[std::size_t(i)]);
  for (int i = nc; i < n; ++i)
    if (found.matched[std::size_t(i)]) found.planes.push_back(found.plane_of[std::size_t(i - nc)]);
  return found;
}

void LaserMapping::add_to(PoseProblem& problem, const Associations& found) {
  for (const Associations::Line& l : found.lines) problem.add_point_to_line(l.p, l.a, l.b);
  for (const Associations::Plane& pl : found.planes) problem.add_point_to_plane(pl.p, pl.n, pl.d);
}

double LaserMapping::squared_residual(const Associations::Line& line, const Pose& T_w_curr) {
  const Eigen::Vector3d x = T_w_curr * line.p;
  return ((x - line.a).cross(x - line.b)).squaredNorm() / (line.a - line.b).squaredNorm();
}

double LaserMapping::squared_residual(const Associations::Plane& plane, const Pose& T_w_curr) {
  return std::pow(plane.n.dot(T_w_curr * plane.p) + plane.d, 2);
}

// MSAC-like: each residual counts min(r^2, c^2), each unmatched point c^2.
double LaserMapping::truncated_cost(const Associations& found, const Pose& T_w_curr, std::size_t points) const {
  const double c2 = cfg_.score_truncation * cfg_.score_truncation;
  double cost = double(points - found.planes.size() - found.lines.size()) * c2;
  for (const auto& pl : found.planes) cost += std::min(c2, squared_residual(pl, T_w_curr));
  for (const auto& ln : found.lines) cost += std::min(c2, squared_residual(ln, T_w_curr));
  return cost;
}

int LaserMapping::best_on_common_points(const std::vector<Associations>& found, const std::vector<Pose>& starts,
                                        const std::vector<char>& kept, std::size_t corners) const {
  const double c2 = cfg_.score_truncation * cfg_.score_truncation;
  // A point's truncated squared residual under one guess (corners first, as associate() keeps them).
  const auto residual = [&](std::size_t guess, std::size_t k) {
    return std::min(c2, k < corners ? squared_residual(found[guess].line_of[k], starts[guess])
                                    : squared_residual(found[guess].plane_of[k - corners], starts[guess]));
  };
  std::size_t best = 0;
  while (best < kept.size() && !kept[best]) ++best;
  for (std::size_t k = best + 1; k < kept.size(); ++k) {
    if (!kept[k]) continue;
    double cost_best = 0, cost_k = 0;
    for (std::size_t p = 0; p < found[best].matched.size(); ++p)
      if (found[best].matched[p] && found[k].matched[p]) cost_best += residual(best, p), cost_k += residual(k, p);
    if (cost_k < cost_best) best = k;
  }
  return int(best);
}

// The smallest eigenvalue of J'J / rows and the number of eigenvalues below min_observability.
LaserMapping::Observability LaserMapping::observability_of(const NormalEquations& h) const {
  if (h.rows == 0) return {0, 6};
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(h.JtJ / double(h.rows));  // ascending
  Observability o{eig.eigenvalues()[0], 0};
  while (o.unobserved < 6 && eig.eigenvalues()[o.unobserved] < cfg_.min_observability) ++o.unobserved;
  return o;
}

PoseGap fine_basin(const MappingConfig& cfg) {
  const double radius = std::sqrt(cfg.max_neighbour_dist_sq);
  return {radius, radius / cfg.observability_lever * 180.0 / M_PI};
}

MappingConfig for_step(const MappingConfig& cfg, double frames) {
  MappingConfig out = cfg;
  if (frames <= 1) return out;
  const auto shrunk = [&](double leaf) { return std::min(leaf, std::max(cfg.min_plane_leaf, leaf / frames)); };
  out.map_plane_leaf = shrunk(cfg.map_plane_leaf > 0 ? cfg.map_plane_leaf : cfg.plane_leaf);
  out.plane_leaf = shrunk(cfg.plane_leaf);
  const double rounds = cfg.rounds + cfg.rounds_per_skipped_frame * (frames - 1);
  out.rounds = int(std::min<double>(MappingConfig::kMaxRounds, std::round(rounds)));
  return out;
}

MappingResult LaserMapping::process(const Features& features, const Pose& T_wodom_curr, const Pose* T_w_second) {
  MappingGuesses g;
  if (T_w_second != nullptr) g.others.push_back(*T_w_second);
  return process(features, T_wodom_curr, g);
}

// The widened guesses through the basin's coarse rounds side by side, round by round; after each round a
// guess within merge_gap of an earlier kept one is dropped (from there on both would follow one path to one
// pose). Returns where each ended; `kept` marks the guesses still refined, `rounds` counts each one's.
std::vector<Pose> LaserMapping::basin_merged(const ScanPoints& scan, const std::vector<Pose>& guesses,
                                             const PoseGap& merge_gap, std::vector<char>& kept,
                                             std::vector<int>& rounds) const {
  const int n = int(guesses.size());
  std::vector<Pose> at = guesses;
  std::vector<char> moving(guesses.size(), 1);
  for (int round = 0; round < cfg_.basin_rounds; ++round) {
#pragma omp parallel for num_threads(cfg_.threads) schedule(dynamic, 1) if (cfg_.threads > 1)
    for (int k = 0; k < n; ++k) {
      const std::size_t i = std::size_t(k);
      if (!kept[i] || !moving[i]) continue;
      ++rounds[i];
      if (basin_round(scan, round, at[i])) moving[i] = 0;
    }
    if (merge_gap.metres > 0 || merge_gap.degrees > 0)
      for (std::size_t i = 1; i < at.size(); ++i)
        for (std::size_t j = 0; j < i && kept[i]; ++j)
          if (kept[j] && !pose_gap(at[i], at[j]).exceeds(merge_gap.metres, merge_gap.degrees)) kept[i] = 0;
  }
  return at;
}

MappingResult LaserMapping::decide(const ScanPoints& scan, const std::vector<Pose>& guesses, bool matchable,
                                   bool wide, const PoseGap& merge_gap, bool on_common_points) const {
  const PointCloud& corners = scan.corners;
  const PointCloud& surfs = scan.surfs;
  const int n = int(guesses.size());
  if (n > 1 && matchable && cfg_.preselect_guesses) {
    // Each guess (widened: through the basin's coarse rounds first) associated and scored where it starts
    // the fine rounds (side by side); the best alone is refined.
    std::vector<int> rounds(guesses.size(), 0);
    std::vector<Associations> found(guesses.size());
    std::vector<double> cost(guesses.size(), std::numeric_limits<double>::infinity());  // dropped: never best
    // The points of the first round the best guess goes on with: the coarse ones when it starts coarse.
    const bool coarse_first = coarse_to_fine(scan);
    const PointCloud& first_corners =
        coarse_first && !scan.coarse_corners.empty() ? scan.coarse_corners : corners;
    const PointCloud& first_surfs = coarse_first ? scan.coarse_surfs : surfs;
    const std::size_t points = first_corners.size() + first_surfs.size();
    const bool widen = wide && cfg_.basin_rounds > 0;
    std::vector<char> kept(guesses.size(), 1);  // 0: merged in the basin
    const std::vector<Pose> starts = widen ? basin_merged(scan, guesses, merge_gap, kept, rounds) : guesses;
#pragma omp parallel for num_threads(cfg_.threads) schedule(static, 1) if (cfg_.threads > 1)
    for (int k = 0; k < n; ++k) {
      const std::size_t i = std::size_t(k);
      if (!kept[i]) continue;
      found[i] = associate(first_corners, first_surfs, starts[i], cfg_.max_neighbour_dist_sq, nullptr,
                           coarse_first ? nullptr : normals_of_points(scan.surf_normals));
      cost[i] = truncated_cost(found[i], starts[i], points);
    }
    const int best = on_common_points ? best_on_common_points(found, starts, kept, first_corners.size())
                                      : int(std::min_element(cost.begin(), cost.end()) - cost.begin());  // ties: the earlier
    MappingResult r = refine(scan, starts[std::size_t(best)], matchable, false, &found[std::size_t(best)]);
    r.widened = widen;
    r.merged_guesses = int(std::count(kept.begin(), kept.end(), 0));
    r.rounds += rounds[std::size_t(best)];
    r.hypothesis = best;
    r.second_guess_kept = best > 0;
    return r;
  }
  std::vector<MappingResult> refined(guesses.size());
#pragma omp parallel for num_threads(cfg_.threads) schedule(static, 1) if (n > 1 && cfg_.threads > 1)
  for (int k = 0; k < n; ++k)
    refined[std::size_t(k)] = refine(scan, guesses[std::size_t(k)], matchable, wide);
  MappingResult r = refined[0];
  for (int k = 1; k < n; ++k)
    if (refined[std::size_t(k)].score < r.score) {
      r = refined[std::size_t(k)];
      r.hypothesis = k;
      r.second_guess_kept = true;
    }
  return r;
}

MappingResult LaserMapping::process(const Features& features, const Pose& T_wodom_curr, const MappingGuesses& g) {
  Stopwatch stage;
  const Pose T_w_guess = guess(T_wodom_curr);
  map_.recentre(T_w_guess.translation());
  const std::array<std::size_t, 2> neighbourhood = map_.select(T_w_guess.translation());
  map_edges_ = neighbourhood[0];
  map_planes_ = neighbourhood[1];
  ScanPoints scan;
  scan.corners = voxel_downsample(features.less_sharp, cfg_.line_leaf);
  scan.surfs = voxel_downsample(features.less_flat, cfg_.plane_leaf);
  // The coarse rounds' points, only where they run (coarse_to_fine, the wider basin, a rescue) and differ
  // from the fine ones.
  bool coarse_done = false;
  const bool basin = cfg_.basin_rounds > 0;
  const auto with_coarse_points = [&] {
    if (coarse_done) return;
    coarse_done = true;
    if (cfg_.basin_leaf > cfg_.line_leaf) scan.coarse_corners = voxel_downsample(features.less_sharp, cfg_.basin_leaf);
    if (cfg_.basin_leaf > cfg_.plane_leaf) scan.coarse_surfs = voxel_downsample(features.less_flat, cfg_.basin_leaf);
  };
  if ((cfg_.coarse_to_fine && cfg_.basin_leaf > cfg_.plane_leaf) || (g.wide && basin)) with_coarse_points();
  const PointCloud& corners = scan.corners;
  const PointCloud& surfs = scan.surfs;
  // The map's own plane leaf (MappingConfig::map_plane_leaf): the scan's planar points at that leaf.
  const double map_leaf = cfg_.map_plane_leaf > 0 ? cfg_.map_plane_leaf : cfg_.plane_leaf;
  const bool own_leaf = map_leaf != cfg_.plane_leaf;
  const PointCloud finer = own_leaf ? voxel_downsample(features.less_flat, map_leaf) : PointCloud{};
  const bool matchable = map_edges_ > std::size_t(cfg_.min_map_edges) && map_planes_ > std::size_t(cfg_.min_map_planes);
  // Only a scan that is matched compares its own planes with the map's.
  if (matchable && cfg_.plane_max_normal_angle_deg > 0) scan.surf_normals = own_normals(surfs, own_leaf ? finer : surfs);
  const double ms_gather = stage.elapsed_ms();
  stage.reset();
  // With other guesses the map decides (the same neighbourhood: the guesses lie within its cubes): all are
  // refined and the refinement with the lower truncated cost is kept.
  std::vector<Pose> guesses{T_w_guess};
  if (matchable) guesses.insert(guesses.end(), g.others.begin(), g.others.end());
  const PoseGap merge_gap{g.merge_gap_m, g.merge_gap_deg};
  const auto solve = [&] {
    MappingResult r = decide(scan, guesses, matchable, g.wide, merge_gap, g.on_common_points);
    if (matchable && r.poor_fit && !g.wide && !g.rescue.empty()) {
      std::vector<Pose> with_rescue = guesses;
      with_rescue.insert(with_rescue.end(), g.rescue.begin(), g.rescue.end());
      if (basin) with_coarse_points();
      const MappingResult widened = decide(scan, with_rescue, matchable, true, merge_gap);
      if (widened.score < r.score) r = widened;
      r.rescued = true;
    }
    if (r.matched && !r.poor_fit) {
      const Observability o = observability_of(r.normal_equations);
      r.observability = o.smallest;
      r.degenerate_directions = o.unobserved;
    }
    return r;
  };
  // The viewpoint tests (MappingConfig::same_side, plane_max_normal_angle_deg), unless the matches that pass
  // them leave a direction unobserved: then every match counts (a measurement biased by centimetres
  // against none, along a highway), in this frame and the next ones until the passing planes among them
  // observe every direction again.
  const bool viewpoint_tests = cfg_.same_side || cfg_.plane_max_normal_angle_deg > 0;
  strict_ = viewpoint_tests && !any_side_next_;
  MappingResult r = solve();
  if (strict_ && r.degenerate_directions > 0) {
    strict_ = false;
    r = solve();
  }
  r.any_side = viewpoint_tests && !strict_;
  if (viewpoint_tests && r.matched && !r.poor_fit) any_side_next_ = observability_of(r.strict_equations).unobserved > 0;
  r.ms_gather = ms_gather;
  r.ms_refine = stage.elapsed_ms();
  stage.reset();
  if (r.matched && !r.poor_fit) {
    fit_average_ = fit_average_ > 0 ? (1 - cfg_.fit_smoothing) * fit_average_ + cfg_.fit_smoothing * r.fit_fraction
                                    : r.fit_fraction;
  }
  T_wmap_wodom_ = r.T_w_curr * T_wodom_curr.inverse();
  map_.insert(transformed(corners, r.T_w_curr), transformed(own_leaf ? finer : surfs, r.T_w_curr), cfg_.line_leaf,
              map_leaf, r.T_w_curr.translation());
  r.ms_insert = stage.elapsed_ms();
  return r;
}

// The wider basin's coarse rounds (beyond A-LOAM): the squared radius falls geometrically from the
// basin's to the fine one (basin_rounds = 6, 25 -> 1 m^2: 25, 14.6, 8.5, 5.0, 2.9, 1.7), on the coarse
// planes, until a round converges. Returns the pose they end at, a start for the fine rounds.
Pose LaserMapping::basin(const ScanPoints& scan, const Pose& T_w_guess, int& rounds) const {
  Pose T_w_curr = T_w_guess;
  for (int round = 0; round < cfg_.basin_rounds; ++round) {
    ++rounds;
    if (basin_round(scan, round, T_w_curr)) break;
  }
  return T_w_curr;
}

// Coarse round `round` of the wider basin from T_w_curr (updated); true when it converged.
bool LaserMapping::basin_round(const ScanPoints& scan, int round, Pose& T_w_curr) const {
  const int coarse = cfg_.basin_rounds;
  const double shrink = coarse > 0 ? std::pow(cfg_.max_neighbour_dist_sq / cfg_.basin_max_neighbour_dist_sq,
                                              1.0 / double(coarse))
                                   : 1.0;
  const PointCloud& corners = scan.coarse_corners.empty() ? scan.corners : scan.coarse_corners;
  const PointCloud& surfs = scan.coarse_surfs.empty() ? scan.surfs : scan.coarse_surfs;
  SolverConfig solver = cfg_.solver;
  solver.huber_delta = cfg_.basin_huber_delta;
  Eigen::Quaterniond q_w_curr(T_w_curr.rotation());
  Eigen::Vector3d t_w_curr = T_w_curr.translation();
  PoseProblem problem(q_w_curr, t_w_curr, solver);
  add_to(problem, associate(corners, surfs, T_w_curr,
                            cfg_.basin_max_neighbour_dist_sq * std::pow(shrink, double(round))));
  problem.solve();
  const Pose before = T_w_curr;
  T_w_curr = pose_from(q_w_curr, t_w_curr);
  return converged(before, T_w_curr);
}

bool LaserMapping::converged(const Pose& before, const Pose& after) const {
  return converged(before, after, {cfg_.converged_translation, cfg_.converged_rotation_deg});
}

bool LaserMapping::converged(const Pose& before, const Pose& after, const PoseGap& tolerance) {
  return tolerance.metres > 0 && !pose_gap(before, after).exceeds(tolerance.metres, tolerance.degrees);
}

bool LaserMapping::coarse_to_fine(const ScanPoints& scan) const {
  return cfg_.coarse_to_fine && !scan.coarse_surfs.empty();
}

// Rounds of association + Ceres solve on these points from T_w_start (A-LOAM's radius and solver) until one
// converges or cfg_.rounds ran; `found` ends as the last round's associations, `first` (when given) is the
// first round's at T_w_start.
Pose LaserMapping::rounds_on(const PointCloud& corners, const PointCloud& surfs, const Pose& T_w_start,
                             const Associations* first, const PoseGap& tolerance, Associations& found,
                             int& rounds, const std::vector<Eigen::Vector3f>* surf_normals, bool* two_step) const {
  Eigen::Quaterniond q_w_curr(T_w_start.rotation());
  Eigen::Vector3d t_w_curr = T_w_start.translation();
  for (int round = 0; round < cfg_.rounds; ++round) {
    const Pose T_w_curr = pose_from(q_w_curr, t_w_curr);
    // After the first round, the associations of the points that barely moved are reused.
    found = round == 0 && first != nullptr
                ? *first
                : associate(corners, surfs, T_w_curr, cfg_.max_neighbour_dist_sq, round > 0 ? &found : nullptr,
                            surf_normals);
    const bool in_two_steps = solve_round(found, q_w_curr, t_w_curr, two_step != nullptr);
    if (two_step != nullptr) *two_step = in_two_steps;
    ++rounds;
    if (converged(T_w_curr, pose_from(q_w_curr, t_w_curr), tolerance)) break;
  }
  return pose_from(q_w_curr, t_w_curr);
}

bool LaserMapping::solve_round(const Associations& found, Eigen::Quaterniond& q, Eigen::Vector3d& t,
                               bool two_step) const {
  if (two_step && cfg_.two_step_ground_deg > 0) {
    // 1. The tilt and height from the ground: the planes about the sensor's up axis, when they observe them
    // (their normal equations on the tilt's three directions, as observability_of judges all six), and
    // when the round's planes together observe every direction. Where they leave one unobserved (along a
    // bare highway), the ground's own slight hold on it (its grade, its undulations) is most of what the
    // map has there, and a tilt step taken first would spend it on the tilt and height.
    const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
    const MotionSubspace tilt = MotionSubspace::tilt(R);
    std::vector<const Associations::Plane*> ground_planes;
    NormalEquations h, every;
    h.lever = every.lever = cfg_.observability_lever;
    for (const Associations::Plane& pl : found.planes) {
      every.add(R * pl.p, pl.n);
      if (std::abs(pl.n.dot(R.col(2))) >= min_ground_cosine_) {
        ground_planes.push_back(&pl);
        h.add(R * pl.p, pl.n);
      }
    }
    Eigen::Matrix<double, 6, 3> P = Eigen::Matrix<double, 6, 3>::Zero();  // (height, tilt) in (t, rotation / lever)
    P.block<3, 1>(0, 0) = tilt.translation;
    P.block<3, 2>(3, 1) = tilt.rotation;
    const bool observed =
        h.rows > 0 && observability_of(every).unobserved == 0 &&
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(P.transpose() * h.JtJ * P / double(h.rows)).eigenvalues()[0] >=
            cfg_.min_observability;
    if (observed) {
      // Built only once the ground is known to observe the tilt: a round that solves at once builds one problem.
      PoseProblem ground(q, t, cfg_.solver, &tilt);
      for (const Associations::Plane* pl : ground_planes) ground.add_point_to_plane(pl->p, pl->n, pl->d);
      ground.solve();
      // 2. The heading and horizontal position from every match, about the up axis the ground left.
      const MotionSubspace level = MotionSubspace::level(q.normalized().toRotationMatrix());
      PoseProblem rest(q, t, cfg_.solver, &level);
      add_to(rest, found);
      rest.solve();
      return true;
    }
  }
  PoseProblem problem(q, t, cfg_.solver);
  add_to(problem, found);
  problem.solve();
  return false;
}

// A-LOAM's rounds of association + Ceres solve from T_w_guess (after the wider basin's coarse rounds when
// `wide`) against the gathered neighbourhood; changes nothing but the result.
MappingResult LaserMapping::refine(const ScanPoints& scan, const Pose& T_w_guess, bool matchable, bool wide,
                                   const Associations* first) const {
  const PointCloud& corners = scan.corners;
  const PointCloud& surfs = scan.surfs;
  MappingResult r;
  r.T_w_curr = T_w_guess;
  r.map_edges = map_edges_;
  r.map_planes = map_planes_;
  if (!matchable) return r;
  r.widened = wide && cfg_.basin_rounds > 0;
  Pose start = r.widened ? basin(scan, T_w_guess, r.rounds) : T_w_guess;
  const bool coarse_first = coarse_to_fine(scan);
  Associations found;
  if (coarse_first) {
    start = rounds_on(scan.coarse_corners.empty() ? corners : scan.coarse_corners, scan.coarse_surfs, start, first,
                      {cfg_.coarse_converged_translation, cfg_.coarse_converged_rotation_deg}, found, r.rounds);
    first = nullptr;
  }
  r.T_w_curr = rounds_on(corners, surfs, start, first, {cfg_.converged_translation, cfg_.converged_rotation_deg},
                         found, r.rounds, normals_of_points(scan.surf_normals), &r.two_step);
  r.edge_matches = int(found.lines.size());
  r.plane_matches = int(found.planes.size());
  r.matched = true;
  // The last round's planes at the final pose: the normal equations of the degeneracy test (Rp = x - t,
  // the lever of a rotation about the sensor), and with the lines the truncated cost that ranks two guesses
  // (truncated_cost).
  r.normal_equations.lever = cfg_.observability_lever;
  const std::size_t points = corners.size() + surfs.size();
  r.strict_equations.lever = cfg_.observability_lever;
  for (const auto& pl : found.planes) {
    r.normal_equations.add(r.T_w_curr.linear() * pl.p, pl.n);
    if (pl.strict) r.strict_equations.add(r.T_w_curr.linear() * pl.p, pl.n);
  }
  r.score = truncated_cost(found, r.T_w_curr, points);
  // The last round's association judges the scan: relative to the recent fit (the matched fraction
  // depends on the leaves and the scene), few matches mean a wrong guess, and unobserved directions then
  // say nothing about the scene; otherwise they are a degenerate scene.
  r.fit_fraction = points > 0 ? double(r.edge_matches + r.plane_matches) / double(points) : 0.0;
  r.poor_fit = fit_average_ > 0 && r.fit_fraction < cfg_.min_fit_ratio * fit_average_;
  return r;
}

}  // namespace sp
