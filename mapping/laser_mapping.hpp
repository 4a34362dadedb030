#pragma once
// A-LOAM scan-to-map refinement (laserMapping, ../shared/reference/aloam.md section 3): the odometry pose
// corrected by T_wmap_wodom, refined against the cube map's edge and plane points, then the scan is added
// to the map. Every frame is mapped, in order (no frame dropping as in ROS).
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "common/config.hpp"
#include "common/pose.hpp"
#include "common/timing.hpp"
#include "mapping/cube_map.hpp"
#include "odometry/feature_extraction.hpp"
#include "odometry/pose_problem.hpp"

namespace sp {

struct MappingConfig {
  static constexpr int kMaxNeighbours = int(CubeMap::kMaxK);  // bound of `neighbours` (the searches' buffers)
  static constexpr int kMaxRounds = 100;     // bound of `rounds`
  double line_leaf = 0.4;   // m; voxel leaf of the current less-sharp cloud and the map's edge points
  double plane_leaf = 0.8;  // m; A-LOAM's KITTI value; the StickyPillars paper uses 1.0
  // m; beyond A-LOAM: the map's plane voxels, which take the scan's planar points downsampled at this leaf,
  // while the scan's residuals keep plane_leaf (0: plane_leaf, A-LOAM). A map of fewer scans' points fits
  // each step shorter (docs/pipeline_robustness.md); a 0.5 m map under a 0.8 m scan keeps more of every
  // scan for 4-7 % of the rate, where a finer plane_leaf costs about 40 % of it (more residuals).
  double map_plane_leaf = 0.0;
  int rounds = 2;           // association rounds, each followed by a Ceres solve
  // Beyond A-LOAM: the rounds end early once one moved the pose less than both of these (converged: a
  // round that moves it less re-associates nearly every point with the same neighbours, so the next solve
  // repeats this one), and the wider basin's coarse rounds (basin_rounds) hand over to the fine ones.
  // 1 mm and 0.01 deg (0.2 mm at the 1 m lever, 1.7 mm at 10 m) are a tenth of the 2 cm range noise
  // averaged over a scan. 0: every round runs (A-LOAM). Evidence: docs/pipeline_robustness.md#rate.
  double converged_translation = 0.001;  // m
  double converged_rotation_deg = 0.01;
  // m; beyond A-LOAM: in a fine round a feature point that moved less than this since its last association
  // keeps it (its neighbours, decimetres apart at the map's leaves, are nearly always the same ones), so
  // that the late rounds of a slowly converging fit re-associate only the points that moved. A kept
  // association is stale by up to this much, and the fit may settle that far short: a few times the
  // convergence tolerance above, no more (evidence: docs/pipeline_robustness.md#rate). 0: every point
  // every round (A-LOAM).
  double reassociate_distance = 0.003;
  int neighbours = 5;       // map points fitted a line or plane
  double max_neighbour_dist_sq = 1.0;  // m^2; the farthest of the neighbours must be closer
  double edge_eigen_ratio = 3.0;       // a line when the largest eigenvalue > ratio x the middle one
  double edge_half_length = 0.1;       // m; the line residual uses centroid +- this x direction
  double plane_max_deviation = 0.2;    // m; any neighbour farther from the fitted plane rejects it
  // Beyond A-LOAM: neighbours along one line (a far ring's row of points) fit any plane through that line,
  // and the least-squares one tilts with the points' noise. Such a plane is rejected: the middle eigenvalue
  // of the neighbours' covariance must reach plane_min_spread x the largest (0: no test). Measured in the
  // simulated featureless tunnel (tests/test_reliability.cpp): a map that keeps its first points (grid
  // voxel_update first) gave tilted row planes an apparent observability of the tunnel's axis (0.02-0.025 in
  // 6 of 19 frames); with 0.02-0.1 all 19 stay below 0.01. Neutral on sequence 21 (t_rel 0.07 / 0.10 %).
  double plane_min_spread = 0.05;
  int min_map_edges = 10;              // matching only with more map edge points than this
  int min_map_planes = 50;             // ... and more map plane points than this
  // Degeneracy (LOAM's mapping, after Zhang, Kaess & Singh 2016; A-LOAM dropped it): the eigenvalues of
  // the normal equations J'J / rows of a round's point-to-plane residuals, the rotation columns divided by
  // observability_lever (a typical range, so that both halves are unitless). A direction whose eigenvalue
  // is below min_observability is not observed (a tunnel's axis, a lone wall's length): the frame is
  // counted as geometry-degenerate and warned. Measured (docs/reliability.md): in a featureless tunnel
  // <= 0.015; on 4000 simulated urban frames >= 0.058 (A-LOAM's 0.8 m plane leaf) and >= 0.021
  // (the paper's 1.0 m leaf: fewer planes across the road). LOAM's solution remapping (keeping the guess
  // along such directions) was tried and left out: with a wrong guess the few matches of the first round
  // look degenerate too, and remapping then keeps the wrong guess (a 100-frame standstill drifted 1.5 m).
  double observability_lever = 10.0;   // m
  double min_observability = 0.02;
  // A scan whose final round matched fewer than min_fit_ratio x the recent matched fraction of its
  // (downsampled) feature points fits the map poorly: a wrong initial guess (a sudden large yaw: 0.32-0.34)
  // or a changed scene; counted and warned. Normal driving, sequence 07: >= 0.75. The recent fraction is an
  // exponential average with weight fit_smoothing over the frames that fit.
  double min_fit_ratio = 0.5;
  double fit_smoothing = 0.1;
  // Truncation of the cost that ranks two initial guesses (MappingResult::score); A-LOAM's Huber scale.
  double score_truncation = 0.1;  // m
  int threads = 2;  // the guesses, or one guess's associations, in parallel (1: one after the other; same result)
  // Several guesses (StickyPillars' second guess beside the constant-velocity prediction, 0.1-0.6 m apart
  // at delta 1; an uncertain frame's widened guesses): each is associated and scored (score_truncation)
  // where its fine rounds start (widened: after the basin's coarse rounds, which decide the basin; the fine
  // rounds then move it by centimetres), and only the best is refined, its association reused as the first
  // round's. false: every guess is refined in full and the best refinement kept.
  bool preselect_guesses = true;
  // The wider basin (beyond A-LOAM): A-LOAM's association (5 neighbours within 1 m) converges
  // from about a metre, so a guess farther off (a refused matcher at a turn, frames skipped) is never
  // pulled back. An uncertain guess (process() with wide = true) is first refined with basin_rounds coarse
  // rounds whose squared neighbour radius shrinks geometrically from basin_max_neighbour_dist_sq to
  // max_neighbour_dist_sq (coarse to fine, like ICP with a decreasing threshold), then with the usual
  // fine rounds; the score is the fine rounds' and so comparable with an unwidened guess's.
  // Measured on two simulated scans 3.6 m apart (tests/test_loam_mapping.cpp): from 2 m / 8 deg off, 3 rounds
  // from 4 m end 1.0 m off, 5 from 4 m 0.07 m, 6 from 5 m within 0.05 m / 0.1 deg.
  int basin_rounds = 6;
  // m; the coarse rounds' edge and planar points at this leaf where it is coarser than line_leaf and
  // plane_leaf (0: theirs): they only bring the guess into the fine rounds' basin, for which the scan's
  // shape at A-LOAM's 0.8 m plane leaf serves, and each of their searches within metres costs the more
  // the more points ask.
  double basin_leaf = 0.8;
  // Beyond A-LOAM: where plane_leaf is finer than basin_leaf (the finer leaves at large frame deltas), the
  // rounds run on the basin_leaf points until they converge, then on the fine points. The fine rounds then
  // start centimetres from their optimum and converge in about two, and a coarse round costs a fraction of
  // a fine one (its searches and residuals); the guesses are scored (preselect_guesses) on the points of
  // the rounds they start. false: only fine rounds. Evidence: docs/pipeline_robustness.md#large-steps.
  bool coarse_to_fine = true;
  // The coarse rounds of coarse_to_fine hand over once one moved the pose less than these: the fine rounds
  // converge from decimetres, and the coarse and the fine points' optima lie centimetres apart, so
  // polishing the coarse fit to the fine tolerance (converged_*) buys nothing the fine rounds do not redo.
  double coarse_converged_translation = 0.01;  // m
  double coarse_converged_rotation_deg = 0.1;
  double basin_max_neighbour_dist_sq = 25.0;  // m^2: a 5 m radius first
  // The coarse rounds' Huber scale (m): A-LOAM's 0.1, not solver.huber_delta's 0.05. Their guess is metres
  // off and most residuals large; at 0.05 they pull with half the weight and the basin stops short (real
  // drive 82 at delta 10, the first step from rest: 1.13 m off against 0.72 m).
  double basin_huber_delta = 0.1;
  // Not A-LOAM's Huber scale of 0.1 m: 0.05 m, 2.5 x the HDL-64E's 2 cm range noise. A residual beyond the
  // scale pulls with the scale's weight, so points on the wrong surface (a plane fitted across an edge) pull
  // half as hard against the true surfaces' residuals; they biased the step (simulated 22 at delta 1: 0.8 mm
  // a step short; t_rel 0.23 -> 0.15 %, KISS-ICP 0.16 %; docs/pipeline_robustness.md). 0.03 m measured a
  // little better on the simulator, no different on the real drives: 0.05 keeps a margin for real noise.
  SolverConfig solver{4, 0.05};
  CubeGridConfig grid;

  template <class V>
  void visit(V& v) {
    v("line_leaf", line_leaf, {0, 10});
    v("plane_leaf", plane_leaf, {0, 10});
    v("map_plane_leaf", map_plane_leaf, {0, 10});
    v("rounds", rounds, {1, kMaxRounds});
    v("converged_translation", converged_translation, {0, 10});
    v("converged_rotation_deg", converged_rotation_deg, {0, 180});
    v("reassociate_distance", reassociate_distance, {0, 10});
    v("neighbours", neighbours, {3, kMaxNeighbours});
    v("max_neighbour_dist_sq", max_neighbour_dist_sq, {0, 1e6});
    v("edge_eigen_ratio", edge_eigen_ratio, {1, 1e6});
    v("edge_half_length", edge_half_length, {1e-3, 100});
    v("plane_max_deviation", plane_max_deviation, {0, 100});
    v("plane_min_spread", plane_min_spread, {0, 1});
    v("min_map_edges", min_map_edges, {0, 1000000});
    v("min_map_planes", min_map_planes, {0, 1000000});
    v("observability_lever", observability_lever, {1e-3, 1e4});
    v("min_observability", min_observability, {0, 1});
    v("min_fit_ratio", min_fit_ratio, {0, 1});
    v("fit_smoothing", fit_smoothing, {1e-3, 1});
    v("score_truncation", score_truncation, {1e-4, 100});
    v("threads", threads, {1, 2});
    v("preselect_guesses", preselect_guesses);
    v("basin_rounds", basin_rounds, {0, kMaxRounds});
    v("basin_leaf", basin_leaf, {0, 10});
    v("coarse_to_fine", coarse_to_fine);
    v("coarse_converged_translation", coarse_converged_translation, {0, 10});
    v("coarse_converged_rotation_deg", coarse_converged_rotation_deg, {0, 180});
    v("basin_max_neighbour_dist_sq", basin_max_neighbour_dist_sq, {0, 1e6});
    v("basin_huber_delta", basin_huber_delta, {1e-6, 100});
    v.section("solver", solver);
    v.section("grid", grid);
  }
};

// J'J of a round's point-to-plane residuals in the 6-vector (dt, dtheta / lever) of a world-frame
// perturbation x = exp(dtheta) R p + t + dt: a plane with normal n at R p contributes J = [n', (Rp x n)' / lever].
// Edges are left out: where the world has no edges (a tunnel) A-LOAM's edge points are the rings' arcs on
// the walls, which move with the sensor; measured in the simulated tunnel they give its axis an eigenvalue
// of 0.2, as much as a street, while the planes alone give 0.01 (docs/reliability.md).
struct NormalEquations {
  Eigen::Matrix<double, 6, 6> JtJ = Eigen::Matrix<double, 6, 6>::Zero();
  int rows = 0;
  double lever = 1;
  void add(const Eigen::Vector3d& Rp, const Eigen::Vector3d& n);
};

// World-pose guesses beside the corrected odometry pose (guess 0), for the map to decide among.
struct MappingGuesses {
  std::vector<Pose> others;  // refined beside guess 0
  bool wide = false;         // every guess refined with the wider basin (MappingConfig::basin_rounds)
  // When the kept refinement (not wide) fits the map poorly (MappingResult::poor_fit): guess 0, `others`
  // and these are refined again, widened, and the best of all is kept (a wrong guess the gates let through).
  std::vector<Pose> rescue;
  // Widened guesses whose coarse rounds bring them within these of an earlier guess's are dropped there
  // (0: none dropped); the gating's duplicate gap (pipeline/gating.hpp).
  double merge_gap_m = 0, merge_gap_deg = 0;
};

struct MappingResult {
  Pose T_w_curr = Pose::Identity();
  bool matched = false;  // false: the map was too small, the corrected odometry pose is kept
  int edge_matches = 0, plane_matches = 0;
  std::size_t map_edges = 0, map_planes = 0;  // in the matching neighbourhood
  // The smallest eigenvalue of the last round's normalised normal equations (see MappingConfig) and the
  // number of directions below min_observability (0 when the scan was not matched or fit poorly).
  double observability = 0;
  int degenerate_directions = 0;
  double fit_fraction = 0;  // matched / downsampled feature points in the last round
  bool poor_fit = false;    // matched with fit_fraction < min_fit_ratio x the recent average
  double score = 0;  // truncated cost of the last round's associations at T_w_curr (lower: better fit)
  bool second_guess_kept = false;  // process() with several guesses: one but the first was kept
  int hypothesis = 0;              // index of the guess kept (0: the corrected odometry pose)
  bool widened = false;            // refined with the wider basin (MappingConfig::basin_rounds)
  bool rescued = false;            // refined again, widened, after a poor fit (MappingGuesses::rescue)
  int rounds = 0;                  // association rounds the kept guess ran (MappingConfig::converged_*)
  int merged_guesses = 0;          // widened guesses dropped in the basin (MappingGuesses::merge_gap_*)
  NormalEquations normal_equations;  // of the last round
  // Where process() spent its time: selecting the neighbourhood (and downsampling the scan), refining the
  // guesses, adding the scan to the map and its search cells.
  double ms_gather = 0, ms_refine = 0, ms_insert = 0;
};

class LaserMapping {
 public:
  explicit LaserMapping(const MappingConfig& cfg);

  // Refines the scan with odometry pose T_wodom_curr against the map, updates T_wmap_wodom and adds the
  // scan's features to the map. With T_w_second (a world pose close to the corrected odometry pose, such as
  // the constant-velocity prediction) the refinement is also run from there and the one with the lower
  // truncated cost (MappingResult::score) is kept.
  MappingResult process(const Features& features, const Pose& T_wodom_curr, const Pose* T_w_second = nullptr);
  // The same with any number of guesses (MappingGuesses): the map decides among the corrected odometry pose
  // and these (the lowest score; ties keep the earlier one).
  MappingResult process(const Features& features, const Pose& T_wodom_curr, const MappingGuesses& guesses);

  const Pose& T_wmap_wodom() const { return T_wmap_wodom_; }
  // The initial guess of process(): the odometry pose corrected by the latest map-vs-odometry offset.
  Pose guess(const Pose& T_wodom_curr) const { return T_wmap_wodom_ * T_wodom_curr; }
  const CubeMap& map() const { return map_; }

 private:
  // A round's associations, kept to evaluate them at the solved pose, and each feature point's own (corners,
  // then planes), with where it stood in the world when it was associated, for the next round to reuse.
  struct Associations {
    struct Line { Eigen::Vector3d p, a, b; };
    struct Plane { Eigen::Vector3d p, n; double d; };
    std::vector<Line> lines;    // the matched corners' lines, in the points' order
    std::vector<Plane> planes;  // the matched planar points' planes, in the points' order
    std::vector<Line> line_of;    // per corner
    std::vector<Plane> plane_of;  // per planar point
    std::vector<char> matched;    // per point, corners first
    std::vector<Eigen::Vector3f> world;  // per point: T_w_curr p when associated
  };
  // The map's line or plane of one feature point at T_w_curr (false: none within the radius, or no fit).
  bool edge_of(const Eigen::Vector3d& p, const Pose& T_w_curr, double max_dist_sq, Associations::Line& line) const;
  bool plane_of(const Eigen::Vector3d& p, const Pose& T_w_curr, double max_dist_sq, Associations::Plane& plane) const;
  // One round's associations of every feature point, in the points' order; added to a problem in that order.
  // With `previous` (the last round's, of the same points and radius), a point that has moved less than
  // MappingConfig::reassociate_distance since it was associated keeps its association.
  Associations associate(const PointCloud& corners, const PointCloud& surfs, const Pose& T_w_curr,
                         double max_dist_sq, const Associations* previous = nullptr) const;
  static void add_to(PoseProblem& problem, const Associations& found);
  // The truncated cost of associations at T_w_curr over `points` feature points (MappingResult::score).
  double truncated_cost(const Associations& found, const Pose& T_w_curr, std::size_t points) const;
  // A scan's feature points as the rounds use them: the fine rounds' and the wider basin's (basin_leaf;
  // empty: the fine ones).
  struct ScanPoints {
    PointCloud corners, surfs, coarse_corners, coarse_surfs;
  };
  // `first`: the first round's associations at T_w_guess (the coarse round's with coarse_to_fine), when
  // already found (preselection).
  MappingResult refine(const ScanPoints& scan, const Pose& T_w_guess, bool matchable, bool wide,
                       const Associations* first = nullptr) const;
  // Refines every guess (in parallel) and returns the lowest score's, its index in MappingResult::hypothesis;
  // with preselect_guesses, scores each where its fine rounds start and refines the best alone.
  MappingResult decide(const ScanPoints& scan, const std::vector<Pose>& guesses, bool matchable, bool wide,
                       const PoseGap& merge_gap = {}) const;
  std::vector<Pose> basin_merged(const ScanPoints& scan, const std::vector<Pose>& guesses, const PoseGap& merge_gap,
                                 std::vector<char>& kept, std::vector<int>& rounds) const;
  bool basin_round(const ScanPoints& scan, int round, Pose& T_w_curr) const;
  // MappingConfig::coarse_to_fine applies to this scan (it has coarse points).
  bool coarse_to_fine(const ScanPoints& scan) const;
  // A-LOAM's rounds on these points from T_w_start until one moves the pose less than `tolerance`;
  // `found`: the last round's associations, `first`: the first's when already found; `rounds` counts them.
  Pose rounds_on(const PointCloud& corners, const PointCloud& surfs, const Pose& T_w_start,
                 const Associations* first, const PoseGap& tolerance, Associations& found, int& rounds) const;
  // The wider basin's coarse rounds from T_w_guess: the pose they end at; `rounds` counts them.
  Pose basin(const ScanPoints& scan, const Pose& T_w_guess, int& rounds) const;
  // A round moved the pose less than MappingConfig::converged_* (or the tolerance; 0 m: never converged).
  bool converged(const Pose& before, const Pose& after) const;
  static bool converged(const Pose& before, const Pose& after, const PoseGap& tolerance);
  void measure_observability(const NormalEquations& h, MappingResult& r) const;

  MappingConfig cfg_;
  CubeMap map_;
  Pose T_wmap_wodom_ = Pose::Identity();
  double fit_average_ = 0;  // recent fit_fraction (0: none yet)
  std::size_t map_edges_ = 0, map_planes_ = 0;  // points of the selected neighbourhood
};

}  // namespace sp
