#pragma once
// Key-points that repeat across metres: x-y centres of vertical structures.
//
// 1. Ground: a plane z = a x + b y + c fitted to the lowest point of coarse x-y cells, refitted without the
//    cells far from it (cars and walls have no ground under them).
// 2. Columns: fine x-y cells whose off-ground points (above the plane + clearance), with their 3 x 3
//    neighbours, span more than min_height_span in z: poles, trunks, walls, corners.
// 3. Mean shift (flat kernel, shift_radius, in x-y) over the column cells' points from every column cell:
//    each converges to its structure's centre of mass, which does not depend on which rings reached the
//    structure (the sampling of a raw ring point does, so Eq. 1's picks do not repeat 10 m further on).
// 4. Modes: at least min_support points; one a structure (suppression in x-y, strongest first); spread
//    over azimuth sectors when there are more than n. Modes on walls are kept (measured: they repeat).
// 5. z = ground + height (the same spot from everywhere; the ground a smooth grid through the plane's
//    cells, ground_grid_spacing, or a quadratic through them, quadratic_ground, or the plane, or the local
//    ground), then the rest of the n from the paper's
//    selector (Eq. 1) when fill_with_smoothness, so that the network still sees n key-points; with
//    fill_off_ground only its picks above the ground (rings on the ground sit still in the sensor frame).
#include "matcher/keypoints.hpp"

namespace sp {

struct StructureCentres {
  Eigen::Matrix3Xf xyz;          // one column a structure centre, strongest first
  std::vector<float> support;    // column points within shift_radius of it
  Eigen::Vector3f ground = Eigen::Vector3f::Zero();  // plane z = g0 x + g1 y + g2
};

// The structure centres of one scan (steps 1-4; at most `count`).
StructureCentres structure_centres(const PointCloud& cloud, const KeypointConfig& cfg);

// Selector "structure": the centres, then (fill_with_smoothness) the paper's picks at least
// structure.suppression away from them in x-y, up to cfg.count. Constructed key-points have index -1,
// smoothness -1 and sharp = true.
Keypoints select_structure_keypoints(const PointCloud& cloud, const KeypointConfig& cfg);
Keypoints select_structure_keypoints(const PointCloud& cloud, const RingSplit& rings, const KeypointConfig& cfg);

}  // namespace sp
