#pragma once
// Every number of the StickyPillars pipeline (configs/matcher.yaml lists them with their defaults).
// The network's own dimensions are NOT here: they live in the weight file's metadata (matcher/model.hpp),
// so larger and smaller models load without code or config changes.
#include "common/config.hpp"

namespace sp {

// Key-point selection by the smoothness term c (paper Eq. 1) on each point's ring neighbourhood.
struct KeypointConfig {
  int count = 500;               // n = m = 500 key-points a scan (paper, model configuration)
  int half_window = 5;           // |S| = 2 * half_window ring neighbours around each point
  double min_range = 3.0;        // m; closer points are the car or noise
  double max_range = 40.0;       // m; beyond, rings are too sparse for a key-point to be found again within
                                 // 0.1 m (measured: repeatability drops)
  double max_neighbour_gap = 0.5;  // relative range jump between ring neighbours that marks an occlusion
                                   // border: c there measures the gap, not the surface, so it is unusable
  double sharp_fraction = 0.9;   // share of the n key-points taken from the sharp end (c > c_max); sharp
                                 // points repeat about twice as often as planar ones (measured)
  double suppression_radius = 0.1;  // m; non-maximum suppression against exact duplicates along one edge.
                                    // Measured with the training ground truth (mutual NN < 0.1 m, 28-pair
                                    // means, simulated 00-06, delta 1 / 5 / 10): 0.3 m gives 56 / 33 / 24
                                    // matchable key-points a pair, 0.1 m 99 / 60 / 39; 0.05 m no more.
  double radius_shrink = 0.5;    // when too few survive suppression, the radius shrinks by this factor
  int shrink_steps = 3;          // ... at most this often, then the rest is filled without suppression
  double candidate_factor = 6;   // candidates kept a side before sorting: candidate_factor * n (measured:
                                 // repeatability is unchanged from 4 up, drops at 2)

  template <class V>
  void visit(V& v) {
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
  int iterations = 100;           // T = 100 (paper)
  double max_scaling_range = 80;  // max Z - min Z above which exp(Z - max) underflows float: log domain
  bool force_log_domain = false;  // for comparisons and tests

  template <class V>
  void visit(V& v) {
    v("iterations", iterations, {1, 100000});
    v("max_scaling_range", max_scaling_range, {1, 85});
    v("force_log_domain", force_log_domain);
  }
};

// Matches: mutual argmax over the inner block of P, kept at P >= min_confidence.
struct MatchingConfig {
  // The paper keeps P >= 0.6. The shipped weights (CPU-trained, models/README.md) spread their probability
  // wider: at 0.6 they keep ~1 match a pair; 0.1 gave the best registration success on the validation pairs
  // (0.05 / 0.1 / 0.2: 59 / 66 / 47 % over delta 1-10), RANSAC removing the wrong ones.
  double min_confidence = 0.1;

  template <class V>
  void visit(V& v) { v("min_confidence", min_confidence, {0, 1}); }
};

// Pose: weighted Kabsch on the kept matches inside RANSAC, then refits on the inliers (beyond the paper).
struct PoseConfig {
  int min_matches = 8;           // fewer kept matches: no pose ("too_few_matches")
  int min_inliers = 8;           // fewer inliers: no pose ("too_few_inliers")
  double min_inlier_ratio = 0.3;  // inliers / kept matches below this: no pose
  double inlier_distance = 0.5;  // m; |a - T b| below this is an inlier (key-points are not the same
                                 // laser returns in both scans, so this is wider than the 0.1 m ground truth)
  int ransac_iterations = 200;
  int refinement_steps = 3;      // weighted refits on the inlier set
  double min_spread = 0.5;       // m; second singular value of the inliers' spread below this: degenerate
  int seed = 1;                  // RANSAC sampling is deterministic

  template <class V>
  void visit(V& v) {
    v("min_matches", min_matches, {3, 100000});
    v("min_inliers", min_inliers, {3, 100000});
    v("min_inlier_ratio", min_inlier_ratio, {0, 1});
    v("inlier_distance", inlier_distance, {0.001, 100});
    v("ransac_iterations", ransac_iterations, {1, 1000000});
    v("refinement_steps", refinement_steps, {0, 100});
    v("min_spread", min_spread, {0, 1000});
    v("seed", seed, {0, 1 << 30});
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
