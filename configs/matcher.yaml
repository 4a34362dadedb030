# StickyPillars matcher (matcher/, sp_match): every parameter with its default. Use: sp_match A.bin B.bin --config configs/matcher.yaml
# Unknown keys and out-of-range values are errors. The network's dimensions (z, D', widths, layers, heads)
# are not here: they are stored in the weight file's metadata (matcher/model.hpp).

threads: 0                   # OpenMP threads (0: OpenMP's default); the two scans / two graphs run in parallel

keypoints:                   # selection by the smoothness term c (paper Eq. 1) or of structure centres
  selector: auto             # auto: the weights' own (metadata keypoint_selector; smoothness when absent),
                             # smoothness (paper Eq. 1) or structure (x-y centres of vertical structures:
                             # repeat 10-15 m apart, docs/generalization.md)
  count: 500                 # n = m = 500 key-points a scan
  half_window: 5             # ring neighbours on each side (|S| = 10)
  min_range: 3.0             # m
  max_range: 40.0            # m (farther rings are too sparse to find a key-point again within 0.1 m)
  max_neighbour_gap: 0.5     # relative range jump to a ring neighbour that marks an occlusion border (unusable)
  sharp_fraction: 0.9        # share taken from the sharp end (c > c_max), the rest from the planar end (c < c_min)
  suppression_radius: 0.1    # m, non-maximum suppression (0.3 spreads more but halves the matchable key-points)
  radius_shrink: 0.5         # factor applied to the radius when too few picks survive it
  shrink_steps: 3            # shrinks before the rest is filled without suppression (count stays exact)
  candidate_factor: 6        # candidates kept a side before sorting: candidate_factor * count
  structure:                 # selector structure only (matcher/structure_keypoints.hpp)
    cell: 0.2                # m, x-y grid cell of the column statistics
    ground_cell: 2.0         # m, cells whose lowest point samples the ground plane
    ground_clearance: 0.3    # m above the ground plane: lower points are ground
    ground_inlier: 0.25      # m; ground cells farther from the plane are dropped between fits
    min_height_span: 0.6     # m of z spanned around a cell (3 x 3 cells): a vertical structure
    shift_radius: 0.4        # m, x-y mean-shift window (a trunk or pole fits in it)
    shift_steps: 5           # mean-shift iterations
    min_support: 8           # column points within shift_radius of a mode; fewer: noise
    suppression: 0.25        # m, x-y; modes closer than this are one structure
    height: 1.0              # m above the ground plane: the key-point's z
    quadratic_ground: true   # z above a quadratic through the plane's cells (crest, sag, cross slope); false: the plane
    ground_grid_spacing: 12.0  # m; > 0: z above a smooth grid through those cells, started from that surface
                               # (rolling country); 0: the quadratic (or the plane) itself
    ground_grid_smoothing: 3.0 # weight of the grid's second differences against one cell's height
    local_ground: false      # true: above the local ground (1 m ground heights' median offset from the plane)
    local_ground_reach: 3    # cells a side of that median (7 x 7 m)
    local_ground_cell: 1.0   # m
    local_ground_band: 0.2   # m about the plane: ground points
    local_ground_min_points: 3  # a cell's ground points for a height
    azimuth_sectors: 16      # more modes than count: a quota of count / sectors from each sector first
    fill_with_smoothness: true  # the rest of count from the paper's selector, away from the structures
    fill_off_ground: true    # that fill only above plane + ground_clearance (ground rings sit still in the sensor frame)

pillars:                     # paper Eq. 2-3
  radius: 0.5                # d, m, in the x-y plane (up to z nearest points; z comes from the weights)

sinkhorn:                    # optimal transport (paper Sec. 3.3)
  iterations: 100            # T (the most)
  tolerance: 1.0e-4          # beyond the paper: stop once P's rows meet their marginals this closely (0: always T)
  max_scaling_range: 80      # score range beyond which the scaling domain would underflow float: log domain
  force_log_domain: false

matching:
  min_confidence: 0.1        # mutual argmax matches kept at P >= this (paper: 0.6; 0.1 suits the shipped weights)

pose:                        # weighted Kabsch inside a robust estimator (beyond the paper)
  estimator: ransac_then_consensus  # RANSAC over the mutual matches, refitted on the candidates; the consensus
                             # (compatibility graph over each key-point's best candidates, matcher/consensus.hpp)
                             # where RANSAC refuses or has too few inliers. Also: consensus, ransac
  ransac_accept_inliers: 8   # ransac_then_consensus: RANSAC's pose stands only with at least this many inliers
  ransac_polish: true        # ransac_then_consensus: RANSAC's pose refitted on the consensus' candidates
  min_matches: 8             # fewer kept matches (ransac) or candidates (consensus): status too_few_matches
  min_inliers: 8             # fewer inliers (consensus: supporting key-points of A): status too_few_inliers
  min_inlier_ratio: 0.15     # ransac: inliers / kept matches below this: too_few_inliers
  inlier_distance: 0.5       # m
  ransac_iterations: 200
  refinement_steps: 3        # weighted refits on the inliers
  final_inlier_distance: 0.3 # m; then as many refits on the candidates this close to the pose (0: none)
  min_spread: 0.5            # m; inliers (nearly) on a line: status degenerate
  seed: 1
  consensus:
    candidates: 3            # best partners a key-point in log P, from each side
    compatibility: 0.3       # m; two candidates agree when their distances in A and B differ by less
    seeds: 80                # cliques grown, from the best-connected candidates (second order) not yet explained
    overlap_distance: 0.3    # m; a hypothesis is verified by the share of B's key-points within this of A's
    max_candidates: 6000     # the most confident this many at most (the graph takes max_candidates^2 / 8 bytes)
    stop_overlap: 0.5        # no more seeds once a hypothesis overlays this share (1: always all seeds); RANSAC's
                             # pose from this share stands alone, below it is compared with the consensus'
    seed_overlap: 0.3        # a weaker pose: more seeds past `seeds` (up to max_seeds), and RANSAC's pose goes
                             # to the consensus and its ambiguity test
    min_overlap: 0.2         # below: status too_little_overlap
    ambiguity_ratio: 0.85    # the pose shifted along A's x (the road) by 1.5-16 m, at a local maximum of the
                             # overlap, lays this share of the pose's own overlap: status ambiguous (0: no test)
    ambiguity_min_shift: 1.5 # m
    ambiguity_reach: 16.0    # m
    ambiguity_step: 0.25     # m
  ground:                    # after the estimator: roll, pitch and z from the two scans' ground (matcher/ground.hpp)
    enabled: true
    cell: 1.0                # m; a ground height is the median z of a cell's ground points
    max_range: 40.0          # m
    surface: lowest          # a cell's ground points: within band above its lowest surface (lowest), or of the scan's plane (plane)
    plane_cell: 2.0          # m; surface plane: the scan's plane through the lowest point of cells this size
    plane_inlier: 0.25       # m; its refit band
    band: 0.2                # m: ground points
    min_points: 3            # a cell's, for a height
    inlier: 0.1              # m about the residuals' median in the last round: cells that are one surface in both scans
    initial_inlier: 1.0      # m, the first round's band, narrowing to inlier (a pose a few degrees off)
    iterations: 4
    min_cells: 30            # fewer overlapped cells: the key-point pose is kept
    max_correction_deg: 5.0  # larger roll / pitch corrections are refused (not the same ground)
    max_correction_z: 2.0    # m
    refuse_disagreement: true  # a pose whose ground disagrees (beyond the bounds, or not one surface) is refused

svg:                         # sp_match --svg
  correct_distance: 0.5      # m; green (correct) / red (wrong) under --gt-pose
  view_range: 50.0           # m, half width of the view
  pixels_per_metre: 8.0
  point_stride: 4            # every k-th point drawn
