#pragma once
// Both scans from above with the match lines (the paper's Figure 3): scan A grey, scan B mapped into A's
// frame in light blue, lines green when correct under the ground truth, red when wrong, blue without one.
#include <Eigen/Core>
#include <optional>
#include <string>

#include "common/point_cloud.hpp"
#include "matcher/matcher_config.hpp"
#include "matcher/stickypillars.hpp"

namespace sp {

// B is drawn through T_gt when given, else through the estimated pose when there is one, else as is.
std::string match_svg(const PointCloud& a, const PointCloud& b, const MatchResult& r,
                      const std::optional<Pose>& T_gt_a_b, const SvgConfig& cfg);

// Counts of matches within cfg.correct_distance under T_a_b.
int correct_matches(const MatchResult& r, const Pose& T_a_b, double max_distance);

}  // namespace sp
