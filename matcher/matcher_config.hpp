#pragma once
// Every number of the StickyPillars pipeline (configs/matcher.yaml lists them with their defaults). Each
// key: one line of why; what was measured for it (worlds, pairs, before/after) is in
// docs/matcher_settings.md, by key.
// The network's own dimensions are NOT here: they live in the weight file's metadata (matcher/model.hpp),
// so larger and smaller models load without code or config changes.
#include <string>

#include "common/config.hpp"

namespace sp {

// The "structure" key-point selector (matcher/structure_keypoints.hpp): x-y centres of vertical
// structures (poles, trunks, corners, wall ends) found by mean shift over the points of tall columns, at a
// fixed height above the fitted ground. Such a centre is a property of the object, not of where the rings
// happen to hit it, so it is found again from a viewpoint 15 m away; a raw ring point picked by smoothness
// (Eq. 1) is not (ring spacing ~0.1 m at 15 m range).
struct StructureKeypointConfig {
  double cell = 0.2;             // m, x-y grid cell of the column statistics (half the mean-shift radius)
  double ground_cell = 2.0;      // m, cells whose lowest point samples the ground for the plane fit
  double ground_clearance = 0.3; // m above the fitted ground: lower points are ground, curbs, road paint
  double ground_inlier = 0.25;   // m; cells farther from the plane are dropped between the fit's rounds
                                 // (cars and walls fill whole cells and have no ground in them)
  double min_height_span = 0.6;  // m of z spanned by the off-ground points around a cell (3 x 3 cells, about
                                 // 0.3 m): a vertical structure
  double shift_radius = 0.4;     // m, x-y radius of the mean-shift window: a trunk or pole fits in it, so
                                 // the mode is the structure's centre whatever side the rings sampled
  int shift_steps = 5;           // mean-shift iterations (prototype: converged after ~3 at 0.4 m)
  double min_support = 8;        // column points within shift_radius of a mode: fewer are noise
  double suppression = 0.25;     // m, x-y; modes closer than this are one structure; above 2 x the 0.1 m
                                 // label radius, so that the training labels stay unambiguous
  double height = 1.0;           // m above the fitted ground: the key-point's z. A structure taller than
                                 // min_height_span spans it, and a fixed height does not depend on which
                                 // rings reached the structure from this viewpoint
  bool quadratic_ground = true;  // the height is above a quadratic through the plane fit's cells (three rounds
                                 // within ground_inlier, from the plane) instead of the plane: a road's crest,
                                 // sag and cross slope, which one plane takes differently from every viewpoint
  // m; > 0: the height is above a smooth height field through the same cells instead (matcher/ground.hpp
  // GroundGrid: nodes this far apart, bilinear, started from the quadratic, or from the plane when
  // quadratic_ground is false): rolling country bends more than one quadratic over 80 m. 0: the quadratic
  // (or the plane).
  double ground_grid_spacing = 12.0;
  double ground_grid_smoothing = 3.0;  // weight of the grid's second differences against one cell's height
  bool local_ground = false;     // z above the local ground instead of above the plane: the median offset
                                 // from the plane of the 1 m ground heights (matcher/ground.hpp) within
                                 // local_ground_reach cells (structure_keypoints.cpp, step 5)
  int local_ground_reach = 3;    // cells a side (7 x 7 m)
  double local_ground_cell = 1.0;   // m
  double local_ground_band = 0.2;   // m about the plane: ground points
  int local_ground_min_points = 3;  // a cell's ground points for a height (as pose.ground.min_points)
  int azimuth_sectors = 16;      // when more modes than n: first up to n / sectors from each sector, so that
                                 // a near cluttered side does not take all n (strongest support first)
  bool fill_with_smoothness = true;  // the rest of the n from the paper's selector (Eq. 1), away from the
                                     // structure key-points: the network sees n key-points as trained
  bool fill_off_ground = true;   // the fill takes no pick below plane + ground_clearance: a ring on the
                                 // ground is a circle about the sensor, the same from every viewpoint, so its
                                 // picks agree with no motion at all (fewer than n where a scan lacks them)

  template <class V>
  void visit(V& v) {
    v("cell", cell, {0.01, 10});
    v("ground_cell", ground_cell, {0.1, 100});
    v("ground_clearance", ground_clearance, {0, 10});
    v("ground_inlier", ground_inlier, {0.01, 10});
    v("min_height_span", min_height_span, {0, 100});
    v("shift_radius", shift_radius, {0.01, 10});
    v("shift_steps", shift_steps, {0, 100});
    v("min_support", min_support, {1, 1e6});
    v("suppression", suppression, {0, 100});
    v("height", height, {-10, 10});
    v("quadratic_ground", quadratic_ground);
    v("ground_grid_spacing", ground_grid_spacing, {0, 1000});
    v("ground_grid_smoothing", ground_grid_smoothing, {0, 1e6});
    v("local_ground", local_ground);
    v("local_ground_reach", local_ground_reach, {0, 100});
    v("local_ground_cell", local_ground_cell, {0.05, 20});
    v("local_ground_band", local_ground_band, {0.01, 10});
    v("local_ground_min_points", local_ground_min_points, {1, 100000});
    v("azimuth_sectors", azimuth_sectors, {1, 3600});
    v("fill_with_smoothness", fill_with_smoothness);
    v("fill_off_ground", fill_off_ground);
  }
};

// Key-point selection: by the smoothness term c (paper Eq. 1) on each point's ring neighbourhood
// (selector "smoothness", the paper's), or centres of vertical structures ("structure").
struct KeypointConfig {
  // "auto": the selector the weights were trained on (their metadata keypoint_selector; files without it
  // were trained on smoothness), and smoothness where no weights are involved (training from scratch,
  // key-point statistics); "smoothness" (paper Eq. 1) or "structure" (StructureKeypointConfig) force one.
  std::string selector = "auto";
  int count = 500;               // n = m = 500 key-points a scan (paper, model configuration)
  int half_window = 5;           // |S| = 2 * half_window ring neighbours around each point
  double min_range = 3.0;        // m; closer points are the car or noise
  double max_range = 40.0;       // m; beyond, rings are too sparse for a key-point to be found again within
                                 // 0.1 m
  double max_neighbour_gap = 0.5;  // relative range jump between ring neighbours that marks an occlusion
                                   // border: c there measures the gap, not the surface, so it is unusable
  double sharp_fraction = 0.9;   // share of the n key-points taken from the sharp end (c > c_max); sharp
                                 // points repeat more often than planar ones
  double suppression_radius = 0.1;  // m; non-maximum suppression against exact duplicates along one edge
  double radius_shrink = 0.5;    // when too few survive suppression, the radius shrinks by this factor
  int shrink_steps = 3;          // ... at most this often, then the rest is filled without suppression
  double candidate_factor = 6;   // candidates kept a side before sorting: candidate_factor * n
  StructureKeypointConfig structure;  // selector "structure" only

  template <class V>
  void visit(V& v) {
    v("selector", selector);
    v("count", count, {1, 100000});
    v("half_window", half_window, {1, 50});
    v("min_range", min_range, {0, 1000});
    v("max_range", max_range, {0, 1000});
    v("max_neighbour_gap", max_neighbour_gap, {0, 100});
    v("sharp_fraction", sharp_fraction, {0, 1});
    v("suppression_radius", suppression_radius, {0, 100});
    v("radius_shrink", radius_shrink, {0, 0.99});
    v("shrink_steps", shrink_steps, {0, 20});
    v("candidate_factor", candidate_factor, {1, 1000});
    v.section("structure", structure);
  }
};

// Pillars (paper Sec. 3.1, Eq. 2-3): up to z nearest points within d in the x-y plane.
struct PillarConfig {
  double radius = 0.5;    // d, m

  template <class V>
  void visit(V& v) {
    v("radius", radius, {0.01, 100});
  }
};

// Optimal transport (paper Sec. 3.3).
struct SinkhornConfig {
  int iterations = 100;           // T = 100 (paper): the most iterations
  // Beyond the paper: the scaling iteration stops once every row of P sums to its marginal within this
  // relative error (the columns do after each iteration by construction). 0: always T.
  double tolerance = 1e-4;
  double max_scaling_range = 80;  // max Z - min Z above which exp(Z - max) underflows float: log domain
  bool force_log_domain = false;  // for comparisons and tests

  template <class V>
  void visit(V& v) {
    v("iterations", iterations, {1, 100000});
    v("tolerance", tolerance, {0, 1});
    v("max_scaling_range", max_scaling_range, {1, 85});
    v("force_log_domain", force_log_domain);
  }
};

// Matches: mutual argmax over the inner block of P, kept at P >= min_confidence.
struct MatchingConfig {
  // The paper keeps P >= 0.6; the shipped weights spread their probability wider, and RANSAC removes the
  // wrong matches that a lower bound lets in.
  double min_confidence = 0.1;

  template <class V>
  void visit(V& v) { v("min_confidence", min_confidence, {0, 1}); }
};

// The compatibility-graph estimator (matcher/consensus.hpp), pose.estimator consensus.
struct ConsensusConfig {
  int candidates = 3;           // partners a key-point, from each side: the right one is among the best
                                // three in log P for 3-5x as many key-points as the argmax at 10-16 m
  double compatibility = 0.3;   // m; two candidates agree when their distances in A and in B differ by less.
                                // Structure centres repeat to ~0.1 m, so two right ones differ by < 0.2-0.3 m
  int seeds = 80;               // cliques grown, each from the best-connected candidate not yet explained by
                                // an earlier hypothesis (walls parallel to the motion make one wrong,
                                // well-connected cluster: the right clique can rank far below it)
  int max_seeds = 1000;         // while no hypothesis reaches seed_overlap after `seeds`, more seeds up to this
                                // many in all: only pairs about to be refused pay for them
  double overlap_distance = 0.3;  // m; a hypothesis is verified by the share of B's key-points that land
                                  // within this of one of A's (all key-points, not only the candidates)
  int max_candidates = 6000;    // the most confident this many at most (n = m = 500 and 3 a side give ~2300;
                                // the graph takes max_candidates^2 / 8 bytes: 4.5 MB)
  double stop_overlap = 0.5;   // the seeds stop once a hypothesis overlays this share: close pairs need no
                               // second look (and RANSAC's pose stands without the consensus from it)
  // A weak pose: below seed_overlap the consensus searches on past `seeds` (up to max_seeds), and
  // RANSAC's pose (ransac_then_consensus) is handed to the consensus, whose along-road ambiguity test it
  // then meets. Poses are kept down to min_overlap.
  double seed_overlap = 0.3;
  double min_overlap = 0.2;  // below it, no pose (status too_little_overlap)
  // Along-road ambiguity (beyond the paper): the pose shifted along A's x by ambiguity_min_shift to
  // ambiguity_reach (steps of ambiguity_step), at a local maximum of the overlap laying at least
  // ambiguity_ratio of the pose's own overlap, makes the pose ambiguous (status ambiguous; 0: no test).
  // On a highway, guard rails with a post every 2 m and a barrier run along the road, and ring points and
  // structure centres on them sit at the same place in the sensor frame scan after scan.
  double ambiguity_ratio = 0.85;
  double ambiguity_min_shift = 1.5;  // m
  double ambiguity_reach = 16.0;     // m, the farthest shift (pairs up to ~16 m apart)
  double ambiguity_step = 0.25;      // m (below the overlap distance)

  template <class V>
  void visit(V& v) {
    v("candidates", candidates, {1, 100});
    v("overlap_distance", overlap_distance, {0.001, 100});
    v("max_candidates", max_candidates, {3, 100000});
    v("stop_overlap", stop_overlap, {0, 1});
    v("seed_overlap", seed_overlap, {0, 1});
    v("min_overlap", min_overlap, {0, 1});
    v("ambiguity_ratio", ambiguity_ratio, {0, 10});
    v("ambiguity_min_shift", ambiguity_min_shift, {0, 1000});
    v("ambiguity_reach", ambiguity_reach, {0, 1000});
    v("ambiguity_step", ambiguity_step, {0.01, 100});
    v("compatibility", compatibility, {0.001, 100});
    v("seeds", seeds, {1, 100000});
    v("max_seeds", max_seeds, {1, 1000000});
  }
};

// Pose: weighted Kabsch inside a robust estimator, then refits on the inliers (beyond the paper).
// The ground step of the pose (matcher/ground.hpp): roll, pitch and z from the two scans' ground heights,
// after the key-point estimator; x, y and yaw stay the key-points'.
struct GroundAlignConfig {
  bool enabled = true;
  double cell = 1.0;               // m, x-y cell of a ground height (the median of its points)
  double max_range = 40.0;         // m; farther ground is sparse (ring spacing > cell)
  double plane_cell = 2.0;         // m, cells whose lowest point samples the scan's plane (surface "plane")
  double plane_inlier = 0.25;      // m, the plane fit's refit band (as keypoints.structure.ground_inlier)
  // "plane": a cell's ground points are those within `band` of the scan's plane; "lowest": those within
  // `band` above the cell's lowest surface (its second-lowest point), whatever the plane (an embankment, a
  // ramp: each scan's plane may be another surface, and their heights then share no cell).
  std::string surface = "lowest";
  double band = 0.2;               // m: ground points (curbs in, car bodies and walls out)
  int min_points = 3;              // a cell's ground points for a height
  double inlier = 0.1;             // m about the residuals' median: cells that are one surface in both scans
  // m, the first round's band; the rounds narrow it geometrically to `inlier` (a key-point pose a few
  // degrees off tilts the residuals by more than `inlier` across the scan). 0: `inlier` in every round.
  double initial_inlier = 1.0;
  int iterations = 4;              // rounds of the 3-parameter fit (it is linearised about the last pose)
  int min_cells = 30;              // overlapped cells needed; fewer: the key-point pose is kept
  // A larger roll / pitch correction is not the same ground: not applied.
  double max_correction_deg = 5.0;
  double max_correction_z = 2.0;   // m, likewise
  // A pose whose ground needs a larger correction, or whose overlapped cells (>= min_cells) do not fit as
  // one surface, is refused (PoseStatus::ground_disagrees) rather than kept.
  bool refuse_disagreement = true;

  template <class V>
  void visit(V& v) {
    v("enabled", enabled);
    v("cell", cell, {0.05, 20});
    v("max_range", max_range, {1, 1000});
    v("plane_cell", plane_cell, {0.1, 50});
    v("plane_inlier", plane_inlier, {0.01, 10});
    v("surface", surface);
    v("band", band, {0.01, 10});
    v("min_points", min_points, {1, 100000});
    v("inlier", inlier, {0.001, 10});
    v("initial_inlier", initial_inlier, {0, 100});
    v("iterations", iterations, {1, 100});
    v("min_cells", min_cells, {3, 1000000});
    v("max_correction_deg", max_correction_deg, {0, 90});
    v("max_correction_z", max_correction_z, {0, 100});
    v("refuse_disagreement", refuse_disagreement);
  }
};

struct PoseConfig {
  // "consensus": a compatibility graph over every key-point's best candidates (ConsensusConfig).
  // "ransac": RANSAC over the mutual matches kept at matching.min_confidence.
  // "ransac_then_consensus": RANSAC, and the consensus only where RANSAC refuses (the cheap path first).
  // The default: along guard-rail posts the consensus' overlap prefers a pose some post periods off, while
  // the network's mutual matches hold the right one. A RANSAC pose overlaying less than
  // consensus.stop_overlap is compared with the consensus' (the one that overlays more is taken).
  std::string estimator = "ransac_then_consensus";
  int ransac_accept_inliers = 8;  // ransac_then_consensus: RANSAC's pose stands only with at least this many
                                  // inliers, the consensus runs otherwise; 8 = min_inliers: any pose RANSAC
                                  // finds, refitted and checked (ransac_polish). sp_odom takes 12
  bool ransac_polish = true;     // ransac_then_consensus: RANSAC's pose refitted on the consensus' candidates
                                 // (matcher/consensus.hpp), as precise as the consensus' own
  int min_matches = 8;           // fewer kept matches: no pose ("too_few_matches")
  int min_inliers = 8;           // fewer inliers: no pose ("too_few_inliers")
  // inliers / kept matches below this: no pose
  double min_inlier_ratio = 0.15;
  double inlier_distance = 0.5;  // m; |a - T b| below this is an inlier (key-points are not the same
                                 // laser returns in both scans, so this is wider than the 0.1 m ground truth)
  int ransac_iterations = 200;
  int refinement_steps = 3;      // weighted refits on the inlier set
  // The consensus' pose (and RANSAC's refitted one): after the refits at inlier_distance, as many on the
  // candidates within this of the pose, while they support min_inliers key-points (0: none): candidates
  // 0.3-0.5 m off are mostly neighbours on one edge or rail, and pull the yaw.
  double final_inlier_distance = 0.3;
  double min_spread = 0.5;       // m; second singular value of the inliers' spread below this: degenerate
  int seed = 1;                  // RANSAC sampling is deterministic
  ConsensusConfig consensus;
  GroundAlignConfig ground;

  template <class V>
  void visit(V& v) {
    v("estimator", estimator);
    v("min_matches", min_matches, {3, 100000});
    v("min_inliers", min_inliers, {3, 100000});
    v("ransac_accept_inliers", ransac_accept_inliers, {0, 100000});
    v("ransac_polish", ransac_polish);
    v("min_inlier_ratio", min_inlier_ratio, {0, 1});
    v("inlier_distance", inlier_distance, {0.001, 100});
    v("ransac_iterations", ransac_iterations, {1, 1000000});
    v("refinement_steps", refinement_steps, {0, 100});
    v("final_inlier_distance", final_inlier_distance, {0, 100});
    v("min_spread", min_spread, {0, 1000});
    v("seed", seed, {0, 1 << 30});
    v.section("consensus", consensus);
    v.section("ground", ground);
  }
};

// The SVG view of sp_match (the paper's Figure 3).
struct SvgConfig {
  double correct_distance = 0.5;  // m; a match is drawn green when |a - T_gt b| is below this
  double view_range = 50.0;       // m; half width of the view
  double pixels_per_metre = 8.0;
  int point_stride = 4;           // every k-th scan point is drawn

  template <class V>
  void visit(V& v) {
    v("correct_distance", correct_distance, {0, 100});
    v("view_range", view_range, {1, 1000});
    v("pixels_per_metre", pixels_per_metre, {0.1, 1000});
    v("point_stride", point_stride, {1, 1000});
  }
};

struct MatcherConfig {
  int threads = 0;  // OpenMP threads; 0: OpenMP's default
  KeypointConfig keypoints;
  PillarConfig pillars;
  SinkhornConfig sinkhorn;
  MatchingConfig matching;
  PoseConfig pose;
  SvgConfig svg;

  template <class V>
  void visit(V& v) {
    v("threads", threads, {0, 1024});
    v.section("keypoints", keypoints);
    v.section("pillars", pillars);
    v.section("sinkhorn", sinkhorn);
    v.section("matching", matching);
    v.section("pose", pose);
    v.section("svg", svg);
  }
};

}  // namespace sp
