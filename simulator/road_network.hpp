#pragma once
// The road network of a procedural world, on which the world builder (simulator/world_builder.hpp) builds
// the rest: each road's lateral layout, its samples, and a 2-D index over every road sample. Internal to
// the simulator.
#include <nanoflann.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>
#include <vector>

#include "simulator/route.hpp"
#include "simulator/sim_config.hpp"

namespace sp::world_parts {

using Vec3 = Eigen::Vector3d;
using Vec3f = Eigen::Vector3f;

inline Vec3f f3(const Vec3& v) { return v.cast<float>(); }

// Lateral layout of a road relative to its reference line (the ego lane centre for the route).
struct CrossSection {
  double road_lo = 0, road_hi = 0;    // paved surface, including parking lanes and shoulders
  double outer_lo = 0, outer_hi = 0;  // including sidewalks or verges
  bool sidewalk = false;              // raised sidewalk (else a verge slightly below the road)
  double parking_right = 0, parking_left = 0;  // parking lane centres (0: none)
  std::vector<double> dashed, solid;  // lane marking offsets
  double median_lo = 0, median_hi = 0;
  std::vector<double> opposite_lanes, same_lanes;  // lane centres (same excludes the ego lane)
};

// The route's layout from the world config, and a cross street's (simulator/road_network.cpp).
CrossSection route_cross_section(const WorldConfig& w);
CrossSection stub_cross_section(const WorldConfig& w);

// A road piece: its samples and cross-section. The route is segment 0; cross streets follow.
struct Segment {
  std::vector<PathSample> samples;
  CrossSection xs;
};

// Spatial index over all road samples: "is this point on some road (other than the one being built)?"
class RoadIndex {
 public:
  explicit RoadIndex(const std::vector<Segment>& segments) : segments_(segments) {
    for (std::size_t g = 0; g < segments.size(); ++g)
      for (std::size_t i = 0; i < segments[g].samples.size(); ++i) refs_.push_back({int(g), int(i)});
    tree_ = std::make_unique<Tree>(2, *this, nanoflann::KDTreeSingleIndexAdaptorParams(16));
    tree_->buildIndex();
    for (const auto& s : segments) search_radius_ = std::max({search_radius_, -s.xs.outer_lo, s.xs.outer_hi});
    search_radius_ += 3.0;
  }

  // True when q lies within [lo + margin_lo, hi + margin_hi] laterally of a road sample, where the
  // band is the paved road (`outer` false) or road plus sidewalk (`outer` true). Samples of segment
  // `skip_segment` within `skip_s` of `s_self` are ignored (a strip never excludes itself).
  bool on_road(const Vec3& q, bool outer, double margin, int skip_segment = -1, double s_self = 0,
               double skip_s = 0) const {
    const double query[2] = {q.x(), q.y()};
    std::vector<std::pair<std::size_t, double>> hits;
    tree_->radiusSearch(query, search_radius_ * search_radius_, hits, nanoflann::SearchParams());
    for (const auto& h : hits) {
      const Ref& r = refs_[h.first];
      const Segment& seg = segments_[std::size_t(r.segment)];
      const PathSample& p = seg.samples[std::size_t(r.index)];
      if (r.segment == skip_segment && std::abs(p.s - s_self) < skip_s) continue;
      const Vec3 d = q - p.ground;
      const double lat = d.dot(p.left);
      const double lon = d.dot(p.tangent);
      const double lo = (outer ? seg.xs.outer_lo : seg.xs.road_lo) - margin;
      const double hi = (outer ? seg.xs.outer_hi : seg.xs.road_hi) + margin;
      const double half_step = 0.55 * (1.0 + std::abs(lat * p.curvature));
      if (lat >= lo && lat <= hi && std::abs(lon) <= half_step) return true;
    }
    return false;
  }

  // Nearest road sample (2-D) and the lateral / longitudinal offsets of q from it.
  struct Nearest {
    const PathSample* sample;
    const CrossSection* xs;
    double lateral, longitudinal, distance;
  };
  Nearest nearest(const Vec3& q) const {
    const double query[2] = {q.x(), q.y()};
    std::size_t idx = 0;
    double d2 = 0;
    tree_->knnSearch(query, 1, &idx, &d2);
    const Ref& r = refs_[idx];
    const Segment& seg = segments_[std::size_t(r.segment)];
    const PathSample& p = seg.samples[std::size_t(r.index)];
    const Vec3 d = q - p.ground;
    return {&p, &seg.xs, d.dot(p.left), d.dot(p.tangent), std::sqrt(d2)};
  }

  // nanoflann dataset adaptor
  std::size_t kdtree_get_point_count() const { return refs_.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t dim) const {
    const auto& p = segments_[std::size_t(refs_[i].segment)].samples[std::size_t(refs_[i].index)].ground;
    return dim == 0 ? p.x() : p.y();
  }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const { return false; }

 private:
  struct Ref {
    int segment, index;
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, RoadIndex>, RoadIndex, 2, std::size_t>;
  const std::vector<Segment>& segments_;
  std::vector<Ref> refs_;
  std::unique_ptr<Tree> tree_;
  double search_radius_ = 0;
};

}  // namespace sp::world_parts
