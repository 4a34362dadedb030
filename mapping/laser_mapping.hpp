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
  // Each key: one line of why; the evidence (worlds, numbers, before/after) is in docs/mapping_settings.md, by key.
  double line_leaf = 0.4;   // m; voxel leaf of the current less-sharp cloud and the map's edge points
  // The settings below are for a step of one frame; for_step() gives them for a step of D frames (the
  // frame delta: sp_odom --skip), continuous in D (docs/mapping_settings.md#step-time).
  double plane_leaf = 0.8;  // m; A-LOAM's KITTI value; the StickyPillars paper uses 1.0
  // m; beyond A-LOAM: the map's plane voxels take the scan's planar points at this leaf while the scan's
  // residuals keep plane_leaf (0: plane_leaf, A-LOAM): a denser map for less than a finer scan costs.
  double map_plane_leaf = 0.5;
  // m; at a step of D frames both plane leaves shrink as 1 / D, down to this: a step of D frames leaves the
  // mapping D frames' time, and a map of D times fewer scans needs more of each; one frame's leaf is what the
  // rate at 10 Hz allows. At least plane_leaf: A-LOAM's leaf at every delta (docs/mapping_settings.md#step-time).
  double min_plane_leaf = 0.3;
  int rounds = 2;           // association rounds, each followed by a Ceres solve
  // Beyond A-LOAM: this many more rounds a skipped frame, as the guess of a longer step lies farther from
  // the truth (the rounds end early once converged). 0: A-LOAM's rounds at every delta.
  int rounds_per_skipped_frame = 1;
  // Beyond A-LOAM: the rounds end once one moved the pose less than both (the next would repeat it); a
  // tenth of the range noise averaged over a scan. 0: every round runs (A-LOAM).
  double converged_translation = 0.001;  // m
  double converged_rotation_deg = 0.01;
  // m; beyond A-LOAM: a point that moved less than this since its association keeps it in the next fine
  // round (its neighbours are the same); a few times the convergence tolerance. 0: re-associate all (A-LOAM).
  double reassociate_distance = 0.003;
  int neighbours = 5;       // map points fitted a line or plane
  double max_neighbour_dist_sq = 1.0;  // m^2; the farthest of the neighbours must be closer
  double edge_eigen_ratio = 3.0;       // a line when the largest eigenvalue > ratio x the middle one
  double edge_half_length = 0.1;       // m; the line residual uses centroid +- this x direction
  // deg; beyond A-LOAM: a map line flatter than this is no edge. A ring's trace on any surface lies on the
  // laser's cone, so it rises at most as steeply as the laser's elevation (the HDL-64E's lowest: -24.9 deg),
  // and the sensor's points along it move with the sensor; a steeper line (a pole, a corner, a post) is the
  // scene's; 30: the lowest laser and a few degrees of the car's pitch. 0: every line (A-LOAM).
  double edge_min_slope_deg = 30.0;
  // m; any neighbour farther from the fitted plane rejects it. A-LOAM: 0.2, which takes a neighbourhood across
  // a step (a kerb, the foot of a wall or a car) for a plane, tilted towards the step; such planes bias the
  // pitch, most where the map holds few scans (large steps). 0.05: 2.5 x the HDL-64E's 2 cm range noise
  // (as solver.huber_delta), above what noise alone leaves around a true plane's 5-point fit.
  double plane_max_deviation = 0.05;
  // Beyond A-LOAM: neighbours nearly on one line (a far ring's row) fit any plane through it, tilted by
  // noise; rejected when the covariance's middle eigenvalue is below this x the largest (0: no test).
  double plane_min_spread = 0.05;
  // Beyond A-LOAM: a map plane is matched only where every neighbour was seen from the side of it the scan
  // sees it from, and a map line only where each neighbour was seen from the scan's half about the line
  // (grid.voxel_update "first", whose points keep their viewpoint). Driving forward, an object passed shows
  // the map faces it had seen only from behind (a sign's back, a post's or a crown's far side): matched to
  // the near face, each pulls the scan back by the object's thickness, and every step comes out short.
  // Where the planes passing this test and the next leave a direction unobserved (min_observability) every
  // match counts, in that frame and until the passing planes observe every direction again.
  bool same_side = true;
  // deg; beyond A-LOAM: a map plane is matched only where the scan's own planar points about the point
  // (its map_plane_leaf points, the same neighbours and tests as the map's) lie on a plane within this of
  // the map's, or make none. A true surface is the same plane from any viewpoint; the neighbourhoods of an
  // object's faces sampled from elsewhere (across a parked car's edge) are not. 20: more than two noisy fits
  // of one plane differ, less than such a chord leans from either face. With same_side's exception. 0: no test.
  double plane_max_normal_angle_deg = 20.0;
  // deg; beyond A-LOAM: LeGO-LOAM's two-step optimisation (Shan & Englot 2018) in each fine round. First the
  // tilt (the rotation about the sensor's two horizontal axes) and the height from the planes whose normal
  // lies within this of the sensor's up axis (the ground, mostly), then the heading and the horizontal
  // position from every match, the tilt and height held. The faces of objects that the map saw from other
  // viewpoints (a parked car's body, a fence, a crown) lean a little, and in one 6-DoF solve each pulls the
  // pose's tilt; the ground is the same plane from any viewpoint. 10: the road's grade and crown beside the
  // car's own pitch. Where those planes do not observe the tilt and height, or all the round's planes leave
  // a direction unobserved (min_observability), the round solves all six at once. 0: one 6-DoF solve (A-LOAM).
  double two_step_ground_deg = 10.0;
  int min_map_edges = 10;              // matching only with more map edge points than this
  int min_map_planes = 50;             // ... and more map plane points than this
  // Degeneracy (LOAM's mapping, Zhang, Kaess & Singh 2016; A-LOAM dropped it): an eigenvalue of the planes'
  // J'J / rows (rotation columns / observability_lever, so both halves are unitless) below
  // min_observability is an unobserved direction (a tunnel's axis): counted and warned, never remapped.
  double observability_lever = 10.0;   // m
  double min_observability = 0.02;
  // A final round matching fewer than min_fit_ratio x the recent matched fraction (an exponential average,
  // weight fit_smoothing) fits poorly: a wrong guess or a changed scene; counted, warned, rescued.
  double min_fit_ratio = 0.5;
  double fit_smoothing = 0.1;
  // Truncation of the cost that ranks two initial guesses (MappingResult::score); A-LOAM's Huber scale.
  double score_truncation = 0.1;  // m
  int threads = 2;  // the guesses, or one guess's associations, in parallel (1: one after the other; same result)
  // Several guesses: each scored where its fine rounds start (widened: after the basin), only the best
  // refined on, its association reused. false: every guess refined in full and the best kept.
  bool preselect_guesses = true;
  // The wider basin (beyond A-LOAM, whose association converges from about a metre): an uncertain guess
  // first runs basin_rounds coarse rounds whose squared radius shrinks geometrically from
  // basin_max_neighbour_dist_sq to max_neighbour_dist_sq (ICP with a decreasing threshold).
  int basin_rounds = 6;
  // m; the coarse rounds' points at this leaf where coarser than line_leaf / plane_leaf (0: theirs): they
  // only bring the guess into the fine rounds' basin, and their searches within metres cost per point.
  double basin_leaf = 0.8;
  // Beyond A-LOAM: where plane_leaf is finer than basin_leaf, every refinement runs on the basin_leaf points
  // first, then on the fine ones, which then start centimetres from their optimum. false: fine rounds only.
  bool coarse_to_fine = true;
  // Those coarse rounds hand over once one moved the pose less than these: the fine rounds converge from
  // decimetres, and the two optima lie centimetres apart.
  double coarse_converged_translation = 0.01;  // m
  double coarse_converged_rotation_deg = 0.1;
  double basin_max_neighbour_dist_sq = 25.0;  // m^2: a 5 m radius first
  // m; the coarse rounds' Huber scale, A-LOAM's: their residuals are mostly large, and a smaller scale
  // pulls them with less weight, so the basin stops short.
  double basin_huber_delta = 0.1;
  // Not A-LOAM's Huber scale of 0.1 m: 0.05 m, 2.5 x the HDL-64E's 2 cm range noise, so that points on the
  // wrong surface pull half as hard against the true surfaces' residuals.
  SolverConfig solver{4, 0.05};
  CubeGridConfig grid;

  template <class V>
  void visit(V& v) {
    v("line_leaf", line_leaf, {0, 10});
    v("plane_leaf", plane_leaf, {0, 10});
    v("map_plane_leaf", map_plane_leaf, {0, 10});
    v("min_plane_leaf", min_plane_leaf, {0, 10});
    v("rounds", rounds, {1, kMaxRounds});
    v("rounds_per_skipped_frame", rounds_per_skipped_frame, {0, kMaxRounds});
    v("converged_translation", converged_translation, {0, 10});
    v("converged_rotation_deg", converged_rotation_deg, {0, 180});
    v("reassociate_distance", reassociate_distance, {0, 10});
    v("neighbours", neighbours, {3, kMaxNeighbours});
    v("max_neighbour_dist_sq", max_neighbour_dist_sq, {0, 1e6});
    v("edge_eigen_ratio", edge_eigen_ratio, {1, 1e6});
    v("edge_half_length", edge_half_length, {1e-3, 100});
    v("edge_min_slope_deg", edge_min_slope_deg, {0, 90});
    v("plane_max_deviation", plane_max_deviation, {0, 100});
    v("plane_min_spread", plane_min_spread, {0, 1});
    v("same_side", same_side);
    v("plane_max_normal_angle_deg", plane_max_normal_angle_deg, {0, 90});
    v("two_step_ground_deg", two_step_ground_deg, {0, 90});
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

// The fine rounds' basin: a guess farther off than the neighbour radius (sqrt(max_neighbour_dist_sq)), or
// turned by more than that radius at observability_lever, finds its points' own surfaces out of reach.
PoseGap fine_basin(const MappingConfig& cfg);

// The settings for a step of `frames` frames (at least 1): plane_leaf and map_plane_leaf over frames,
// neither below min_plane_leaf (nor above its one-frame value), and rounds_per_skipped_frame more rounds a
// skipped frame (at most kMaxRounds). A step of one frame returns cfg unchanged.
MappingConfig for_step(const MappingConfig& cfg, double frames);

// J'J of a round's point-to-plane residuals in the 6-vector (dt, dtheta / lever) of a world-frame
// perturbation x = exp(dtheta) R p + t + dt: a plane with normal n at R p contributes J = [n', (Rp x n)' / lever].
// Edges are left out: where the world has no edges (a tunnel) A-LOAM's edge points are the rings' arcs on
// the walls, which move with the sensor and would make the tunnel's axis look observed
// (docs/mapping_settings.md#observability).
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
  // (0: none dropped); the hypotheses' duplicate gap (pipeline/motion_gate.hpp).
  double merge_gap_m = 0, merge_gap_deg = 0;
  // The guesses are ranked two by two on the feature points both match, not by their truncated costs over
  // all points: a shorter motion along a road keeps more of the scan within what the map has seen (with one
  // scan in the map, the first motion, most of all), and a cost that counts each unmatched point at the
  // truncation prefers it.
  bool on_common_points = false;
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
  bool any_side = false;           // refined on every match: those passing the viewpoint tests left a direction unobserved
  bool two_step = false;           // the last round took the tilt and height from the ground (two_step_ground_deg)
  int rounds = 0;                  // association rounds the kept guess ran (MappingConfig::converged_*)
  int merged_guesses = 0;          // widened guesses dropped in the basin (MappingGuesses::merge_gap_*)
  NormalEquations normal_equations;  // of the last round
  NormalEquations strict_equations;  // ... of its planes passing the viewpoint tests (same_side, plane_max_normal_angle_deg)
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
    // strict: the plane passes the viewpoint tests (its points seen from the scan's side, MappingConfig::same_side;
    // the plane the scan's own points make there, plane_max_normal_angle_deg).
    struct Plane { Eigen::Vector3d p, n; double d; bool strict = true; };
    std::vector<Line> lines;    // the matched corners' lines, in the points' order
    std::vector<Plane> planes;  // the matched planar points' planes, in the points' order
    std::vector<Line> line_of;    // per corner
    std::vector<Plane> plane_of;  // per planar point
    std::vector<char> matched;    // per point, corners first
    std::vector<Eigen::Vector3f> world;  // per point: T_w_curr p when associated
  };
  // The map's line or plane of one feature point at T_w_curr (false: none within the radius, or no fit).
  bool edge_of(const Eigen::Vector3d& p, const Pose& T_w_curr, double max_dist_sq, Associations::Line& line) const;
  // `normal`: the scan's own plane normal at p in the scan frame (zero: none; MappingConfig::plane_max_normal_angle_deg).
  bool plane_of(const Eigen::Vector3d& p, const Pose& T_w_curr, double max_dist_sq, Associations::Plane& plane,
                const Eigen::Vector3f& normal = Eigen::Vector3f::Zero()) const;
  // One round's associations of every feature point, in the points' order; added to a problem in that order.
  // With `previous` (the last round's, of the same points and radius), a point that has moved less than
  // MappingConfig::reassociate_distance since it was associated keeps its association.
  Associations associate(const PointCloud& corners, const PointCloud& surfs, const Pose& T_w_curr,
                         double max_dist_sq, const Associations* previous = nullptr,
                         const std::vector<Eigen::Vector3f>* surf_normals = nullptr) const;
  static void add_to(PoseProblem& problem, const Associations& found);
  // A matched point's squared distance to its line or plane at T_w_curr.
  static double squared_residual(const Associations::Line& line, const Pose& T_w_curr);
  static double squared_residual(const Associations::Plane& plane, const Pose& T_w_curr);
  // The truncated cost of associations at T_w_curr over `points` feature points (MappingResult::score).
  double truncated_cost(const Associations& found, const Pose& T_w_curr, std::size_t points) const;
  // A scan's feature points as the rounds use them: the fine rounds' and the wider basin's (basin_leaf;
  // empty: the fine ones).
  struct ScanPoints {
    PointCloud corners, surfs, coarse_corners, coarse_surfs;
    std::vector<Eigen::Vector3f> surf_normals;  // of surfs (empty: no test; MappingConfig::plane_max_normal_angle_deg)
  };
  // The scan's own plane normal at each of `surfs` from its points `around` (zero where they make no plane).
  std::vector<Eigen::Vector3f> own_normals(const PointCloud& surfs, const PointCloud& around) const;
  // `first`: the first round's associations at T_w_guess (the coarse round's with coarse_to_fine), when
  // already found (preselection).
  MappingResult refine(const ScanPoints& scan, const Pose& T_w_guess, bool matchable, bool wide,
                       const Associations* first = nullptr) const;
  // Refines every guess (in parallel) and returns the lowest score's, its index in MappingResult::hypothesis;
  // with preselect_guesses, scores each where its fine rounds start and refines the best alone (ranked on
  // common points with `on_common_points`, MappingGuesses).
  MappingResult decide(const ScanPoints& scan, const std::vector<Pose>& guesses, bool matchable, bool wide,
                       const PoseGap& merge_gap = {}, bool on_common_points = false) const;
  // The best of the kept guesses, each at its start with its associations, ranked two by two on the points
  // both match (the earlier on a tie).
  int best_on_common_points(const std::vector<Associations>& found, const std::vector<Pose>& starts,
                            const std::vector<char>& kept, std::size_t corners) const;
  std::vector<Pose> basin_merged(const ScanPoints& scan, const std::vector<Pose>& guesses, const PoseGap& merge_gap,
                                 std::vector<char>& kept, std::vector<int>& rounds) const;
  bool basin_round(const ScanPoints& scan, int round, Pose& T_w_curr) const;
  // MappingConfig::coarse_to_fine applies to this scan (it has coarse points).
  bool coarse_to_fine(const ScanPoints& scan) const;
  // A-LOAM's rounds on these points from T_w_start until one moves the pose less than `tolerance`;
  // `found`: the last round's associations, `first`: the first's when already found; `rounds` counts them.
  // `two_step`: each round solves as MappingConfig::two_step_ground_deg says (the fine rounds); whether the
  // last round did.
  Pose rounds_on(const PointCloud& corners, const PointCloud& surfs, const Pose& T_w_start,
                 const Associations* first, const PoseGap& tolerance, Associations& found, int& rounds,
                 const std::vector<Eigen::Vector3f>* surf_normals = nullptr, bool* two_step = nullptr) const;
  // One round's solve of q, t on `found`: in two steps (MappingConfig::two_step_ground_deg) when asked, the
  // ground planes observe the tilt and height and all its planes observe every direction, then true; else
  // at once.
  bool solve_round(const Associations& found, Eigen::Quaterniond& q, Eigen::Vector3d& t, bool two_step) const;
  // The wider basin's coarse rounds from T_w_guess: the pose they end at; `rounds` counts them.
  Pose basin(const ScanPoints& scan, const Pose& T_w_guess, int& rounds) const;
  // A round moved the pose less than MappingConfig::converged_* (or the tolerance; 0 m: never converged).
  bool converged(const Pose& before, const Pose& after) const;
  static bool converged(const Pose& before, const Pose& after, const PoseGap& tolerance);
  // h's smallest eigenvalue (MappingResult::observability) and its directions below min_observability
  // (MappingResult::degenerate_directions; 6 when h has no rows).
  struct Observability {
    double smallest = 0;
    int unobserved = 6;
  };
  Observability observability_of(const NormalEquations& h) const;

  MappingConfig cfg_;
  CubeMap map_;
  double min_edge_sine_ = 0;  // sin(cfg_.edge_min_slope_deg)
  double min_normal_cosine_ = 0;  // cos(cfg_.plane_max_normal_angle_deg)
  double min_ground_cosine_ = 0;  // cos(cfg_.two_step_ground_deg)
  Pose T_wmap_wodom_ = Pose::Identity();
  double fit_average_ = 0;  // recent fit_fraction (0: none yet)
  // Whether this refinement applies the viewpoint tests (MappingConfig::same_side, plane_max_normal_angle_deg),
  // and whether the last frame's planes passing them left a direction unobserved (then this frame starts
  // on every match).
  bool strict_ = true, any_side_next_ = false;
  std::size_t map_edges_ = 0, map_planes_ = 0;  // points of the selected neighbourhood
};

}  // namespace sp
