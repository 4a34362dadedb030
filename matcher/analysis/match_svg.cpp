#include "matcher/analysis/match_svg.hpp"

#include <sstream>

namespace sp {

namespace {

bool is_correct(const MatchResult& r, const Match& m, const Pose& T, double max_distance) {
  const Eigen::Vector3d a = r.keypoints_a.xyz.col(m.a).cast<double>();
  const Eigen::Vector3d b = T * r.keypoints_b.xyz.col(m.b).cast<double>();
  return (a - b).norm() < max_distance;
}

}  // namespace

int correct_matches(const MatchResult& r, const Pose& T_a_b, double max_distance) {
  int n = 0;
  for (const Match& m : r.matches) n += is_correct(r, m, T_a_b, max_distance);
  return n;
}

std::string match_svg(const PointCloud& a, const PointCloud& b, const MatchResult& r,
                      const std::optional<Pose>& T_gt_a_b, const SvgConfig& cfg) {
  const double half = cfg.view_range, s = cfg.pixels_per_metre, size = 2 * half * s;
  // x forward is up in the picture, y left is left.
  auto px = [&](const Eigen::Vector3d& p) { return Eigen::Vector2d((half - p.y()) * s, (half - p.x()) * s); };
  const Pose T_draw = T_gt_a_b ? *T_gt_a_b : r.ok() ? r.T_a_b : Pose::Identity();
  std::ostringstream o;
  o.precision(1);
  o << std::fixed << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << size << "\" height=\"" << size
    << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  auto cloud = [&](const PointCloud& c, const Pose& T, const char* colour) {
    o << "<g fill=\"" << colour << "\">\n";
    for (std::size_t i = 0; i < c.size(); i += std::size_t(cfg.point_stride)) {
      const Eigen::Vector3d p = T * c[i].xyzd();
      if (std::abs(p.x()) > half || std::abs(p.y()) > half) continue;
      const Eigen::Vector2d q = px(p);
      o << "<rect x=\"" << q.x() << "\" y=\"" << q.y() << "\" width=\"1\" height=\"1\"/>\n";
    }
    o << "</g>\n";
  };
  cloud(a, Pose::Identity(), "#888888");
  cloud(b, T_draw, "#8ecae6");
  o << "<g stroke-width=\"1.5\">\n";
  for (const Match& m : r.matches) {
    const Eigen::Vector2d p = px(r.keypoints_a.xyz.col(m.a).cast<double>());
    const Eigen::Vector2d q = px(T_draw * r.keypoints_b.xyz.col(m.b).cast<double>());
    const char* colour = !T_gt_a_b ? "#1f77b4" : is_correct(r, m, *T_gt_a_b, cfg.correct_distance) ? "#2ca02c" : "#d62728";
    o << "<line x1=\"" << p.x() << "\" y1=\"" << p.y() << "\" x2=\"" << q.x() << "\" y2=\"" << q.y()
      << "\" stroke=\"" << colour << "\"/>\n";
  }
  o << "</g>\n</svg>\n";
  return o.str();
}

}  // namespace sp
