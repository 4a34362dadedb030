#include "matcher/consensus.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>

#include "common/kdtree.hpp"

// The graph's inner loops dispatch on the CPU (GCC function multi-versioning): hardware popcount for the
// bit rows (the x86-64 baseline has none: libgcc's software popcount took a third of the estimator), AVX2
// for the distance loop.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define SP_POPCNT_CLONES __attribute__((target_clones("popcnt", "default")))
#define SP_AVX2_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define SP_POPCNT_CLONES
#define SP_AVX2_CLONES
#endif

namespace sp {

namespace {

// The k best entries of one row or column of log P (ties by index, so the result is deterministic).
template <class Vec>
void best_of(const Vec& v, int k, std::vector<int>& order) {
  order.resize(std::size_t(v.size()));
  std::iota(order.begin(), order.end(), 0);
  const auto kk = std::min<std::ptrdiff_t>(k, std::ptrdiff_t(order.size()));
  std::partial_sort(order.begin(), order.begin() + kk, order.end(),
                    [&](int x, int y) { return v(x) > v(y) || (v(x) == v(y) && x < y); });
  order.resize(std::size_t(kk));
}

// Symmetric compatibility as bit rows: row i has bit j set when candidates i and j keep their distance
// (within `tolerance`) and share no key-point.
class CompatibilityGraph {
 public:
  CompatibilityGraph(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b, const std::vector<Match>& ids,
                     double tolerance)
      : n_(int(a.cols())), words_((n_ + 63) / 64), bits_(std::size_t(n_) * std::size_t(words_), 0) {
    // Structure of arrays so that the distance loop over j vectorises.
    const std::size_t N = std::size_t(n_);
    std::vector<float> ax(N), ay(N), az(N), bx(N), by(N), bz(N), gap(N);
    for (std::size_t k = 0; k < N; ++k) {
      const long c = long(k);
      ax[k] = float(a(0, c)), ay[k] = float(a(1, c)), az[k] = float(a(2, c));
      bx[k] = float(b(0, c)), by[k] = float(b(1, c)), bz[k] = float(b(2, c));
    }
    std::vector<int> ia(N), ib(N);
    for (std::size_t k = 0; k < N; ++k) ia[k] = ids[k].a, ib[k] = ids[k].b;
    fill(ax, ay, az, bx, by, bz, ia, ib, gap, float(tolerance));
  }

  SP_AVX2_CLONES void fill(const std::vector<float>& ax, const std::vector<float>& ay, const std::vector<float>& az,
                           const std::vector<float>& bx, const std::vector<float>& by, const std::vector<float>& bz,
                           const std::vector<int>& ia, const std::vector<int>& ib, std::vector<float>& gap, float tol) {
    constexpr float kNever = std::numeric_limits<float>::infinity();  // two candidates sharing a key-point
    for (int i = 0; i < n_; ++i) {
      const std::size_t u = std::size_t(i);
      const float xi = ax[u], yi = ay[u], zi = az[u], ui = bx[u], vi = by[u], wi = bz[u];
      const int ai = ia[u], bi = ib[u];
      for (int j = i + 1; j < n_; ++j) {  // vectorised (no branches, no errno)
        const std::size_t v = std::size_t(j);
        const float dx = ax[v] - xi, dy = ay[v] - yi, dz = az[v] - zi;
        const float du = bx[v] - ui, dv = by[v] - vi, dw = bz[v] - wi;
        const float d = std::abs(std::sqrt(dx * dx + dy * dy + dz * dz) - std::sqrt(du * du + dv * dv + dw * dw));
        gap[v] = (ia[v] == ai || ib[v] == bi) ? kNever : d;
      }
      std::uint64_t* row = bits_.data() + u * std::size_t(words_);
      for (int j = i + 1; j < n_; ++j) row[j >> 6] |= std::uint64_t(gap[std::size_t(j)] < tol) << (j & 63);
    }
    // Mirror the upper triangle.
    for (int i = 0; i < n_; ++i) {
      const std::uint64_t* r = row(i);
      for (int w = (i + 1) >> 6; w < words_; ++w)
        for (std::uint64_t b = r[w]; b; b &= b - 1) {
          const int j = w * 64 + std::countr_zero(b);
          if (j > i) set(j, i);
        }
    }
  }

  int size() const { return n_; }
  int words() const { return words_; }
  const std::uint64_t* row(int i) const { return bits_.data() + std::size_t(i) * std::size_t(words_); }
  static bool test(const std::uint64_t* row, int j) { return (row[j >> 6] >> (j & 63)) & 1u; }
  // Common neighbours of two bit rows (inlined into the popcount-dispatched callers).
  int common(const std::uint64_t* x, const std::uint64_t* y) const {
    int c = 0;
    for (int w = 0; w < words_; ++w) c += std::popcount(x[w] & y[w]);
    return c;
  }

 private:
  void set(int i, int j) { bits_[std::size_t(i) * std::size_t(words_) + std::size_t(j >> 6)] |= std::uint64_t(1) << (j & 63); }
  int n_, words_;
  std::vector<std::uint64_t> bits_;
};

// Second-order compatibility (SC^2-PCR) of every candidate: the common neighbours summed over its
// neighbours. A candidate with more than `kSecondOrderSamples` neighbours gets the sum estimated from that
// many of them, evenly spaced (its degree times their mean): the exact sum costs degree x words popcounts
// a candidate, ~50 M on a pair one frame apart whose right candidates form a 600-strong clique.
constexpr int kSecondOrderSamples = 64;

SP_POPCNT_CLONES std::vector<int> second_order(const CompatibilityGraph& g) {
  std::vector<int> out(std::size_t(g.size()), 0);
  std::vector<int> neighbours;
  for (int i = 0; i < g.size(); ++i) {
    const std::uint64_t* r = g.row(i);
    neighbours.clear();
    for (int w = 0; w < g.words(); ++w)
      for (std::uint64_t bits = r[w]; bits; bits &= bits - 1) neighbours.push_back(w * 64 + std::countr_zero(bits));
    const std::size_t d = neighbours.size();
    if (d == 0) continue;
    const std::size_t step = std::max<std::size_t>(1, d / kSecondOrderSamples);
    long long sum = 0, used = 0;
    for (std::size_t k = 0; k < d; k += step, ++used) sum += g.common(r, g.row(neighbours[k]));
    out[std::size_t(i)] = int(sum * (long long)d / used);
  }
  return out;
}

// A greedy clique from `seed`: its neighbours by second-order support (common neighbours with the seed,
// SC^2-PCR's measure: right candidates share many), each taken when compatible with all taken so far.
SP_POPCNT_CLONES std::vector<int> grow_clique(const CompatibilityGraph& g, int seed) {
  const std::uint64_t* s = g.row(seed);
  std::vector<std::pair<int, int>> order;  // (-support, candidate)
  for (int j = 0; j < g.size(); ++j)
    if (CompatibilityGraph::test(s, j)) order.emplace_back(-g.common(s, g.row(j)), j);
  std::sort(order.begin(), order.end());
  std::vector<std::uint64_t> all(s, s + g.words());  // candidates compatible with every member so far
  std::vector<int> clique{seed};
  for (const auto& [support, j] : order) {
    if (!CompatibilityGraph::test(all.data(), j)) continue;
    clique.push_back(j);
    const std::uint64_t* r = g.row(j);
    for (int w = 0; w < g.words(); ++w) all[std::size_t(w)] &= r[w];
  }
  return clique;
}

struct Hypothesis {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  double score = -1;
};

class Scorer {
 public:
  Scorer(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b, const std::vector<Match>& ids, double inlier_distance)
      : a_(a), b_(b), ids_(ids), d2_(inlier_distance * inlier_distance) {
    int n_a = 0;
    for (const Match& m : ids) n_a = std::max(n_a, m.a + 1);
    best_.resize(std::size_t(n_a));
  }

  // Squared residuals |a - T b|^2 of every candidate.
  Eigen::VectorXd residuals(const Eigen::Matrix4d& T) const {
    return (a_ - ((T.topLeftCorner<3, 3>() * b_).colwise() + T.topRightCorner<3, 1>())).colwise().squaredNorm().transpose();
  }
  std::vector<bool> inliers(const Eigen::VectorXd& r2) const {
    std::vector<bool> in(std::size_t(r2.size()));
    for (Eigen::Index k = 0; k < r2.size(); ++k) in[std::size_t(k)] = r2(k) < d2_;
    return in;
  }
  // Truncated quadratic (MSAC), one vote a key-point of A: a key-point whose k candidates all lie on one
  // edge near the truth votes once, not k times.
  double score(const Eigen::VectorXd& r2) {
    std::fill(best_.begin(), best_.end(), 0.0);
    for (Eigen::Index k = 0; k < r2.size(); ++k)
      if (r2(k) < d2_) {
        double& v = best_[std::size_t(ids_[std::size_t(k)].a)];
        v = std::max(v, 1.0 - r2(k) / d2_);
      }
    return std::accumulate(best_.begin(), best_.end(), 0.0);
  }
  int supporting_keypoints(const std::vector<bool>& in) {
    std::fill(best_.begin(), best_.end(), 0.0);
    for (std::size_t k = 0; k < in.size(); ++k)
      if (in[k]) best_[std::size_t(ids_[k].a)] = 1;
    return int(std::accumulate(best_.begin(), best_.end(), 0.0));
  }
  // Weighted Kabsch on the flagged candidates.
  bool fit(const std::vector<bool>& in, const Eigen::VectorXd& w, Eigen::Matrix4d& T) const {
    Eigen::Matrix3Xd sa, sb;
    Eigen::VectorXd sw;
    select_flagged(a_, b_, w, in, sa, sb, sw);
    return weighted_kabsch(sa, sb, sw, T);
  }

 private:
  const Eigen::Matrix3Xd &a_, &b_;
  const std::vector<Match>& ids_;
  double d2_;
  std::vector<double> best_;
};

// Verification against all key-points, not only the candidates: the share of B's key-points with one of
// A's within `distance` under T. The candidates' own score is biased towards what the network found
// similar: on a real drive, walls parallel to the motion put mean-shift modes at the foot of the sensor's
// perpendicular in every scan, dozens of look-alike key-points that all agree with no motion at all (14-16 m
// pairs of kitti_raw 81: 28-36 candidate votes for the identity, 21-25 for the truth). Overlap tells them
// apart (0.15-0.23 for the identity, 0.35-0.38 for the truth).
class Overlap {
 public:
  Overlap(const Eigen::Matrix3Xf& kp_a, const Eigen::Matrix3Xf& kp_b, double distance)
      : b_(kp_b.cast<double>()), d2_(distance * distance) {
    a_.build(kp_a);
  }

  double operator()(const Eigen::Matrix4d& T) const {
    if (a_.size() == 0 || b_.cols() == 0) return 0.0;
    const Eigen::Matrix3Xf bt = ((T.topLeftCorner<3, 3>() * b_).colwise() + T.topRightCorner<3, 1>()).cast<float>();
    int hits = 0;
    std::size_t index;
    float d2;
    for (Eigen::Index j = 0; j < bt.cols(); ++j) hits += a_.knn_within(bt.col(j), 1, d2_, &index, &d2) > 0;
    return double(hits) / double(bt.cols());
  }

 private:
  KdTree a_;  // A's key-points
  Eigen::Matrix3Xd b_;
  double d2_;
};

constexpr int kHypothesisRefits = 2;  // unweighted refits of a clique's fit on its inliers before scoring

// The best overlap of T shifted along A's x (T_s = Translation(s, 0, 0) T) at a local maximum of the
// overlap over the shifts, min_shift <= |s| <= reach: a second place to lay B along the road. at_T is
// T's own overlap.
double shifted_overlap(const Overlap& overlap, const Eigen::Matrix4d& T, double at_T, const ConsensusConfig& c) {
  const int n = int(std::floor(c.ambiguity_reach / c.ambiguity_step));
  std::vector<double> o(std::size_t(2 * n + 1));
  for (int k = -n; k <= n; ++k) {
    Eigen::Matrix4d Ts = T;
    Ts(0, 3) += k * c.ambiguity_step;
    o[std::size_t(k + n)] = k == 0 ? at_T : overlap(Ts);
  }
  double best = 0;
  for (int k = 1; k + 1 < int(o.size()); ++k) {
    const double v = o[std::size_t(k)];
    const bool far = std::abs((k - n) * c.ambiguity_step) >= c.ambiguity_min_shift - 1e-9;
    if (far && v >= o[std::size_t(k - 1)] && v >= o[std::size_t(k + 1)]) best = std::max(best, v);
  }
  return best;
}

// A hypothesis' unweighted refits on its inliers among the candidates, before it is scored; returns the
// residuals under the refitted T.
Eigen::VectorXd refit_unweighted(const Scorer& scorer, Eigen::Matrix4d& T, const Eigen::VectorXd& ones) {
  Eigen::VectorXd r2 = scorer.residuals(T);
  for (int step = 0; step < kHypothesisRefits; ++step) {
    Eigen::Matrix4d refit;
    if (!scorer.fit(scorer.inliers(r2), ones, refit)) break;
    T = refit, r2 = scorer.residuals(T);
  }
  return r2;
}

// Steps 2-4: the compatibility graph, cliques grown from the best seeds, and the hypothesis that overlays
// most (score -1 when none has min_inliers votes).
Hypothesis best_clique(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b, const std::vector<Match>& candidates,
                       const PoseConfig& cfg, Scorer& scorer, const Overlap& overlap) {
  const CompatibilityGraph graph(a, b, candidates, cfg.consensus.compatibility);
  const int K = int(candidates.size());

  // Seeds by second-order compatibility: first-order degree is mostly chance (tolerance 0.3 m among
  // thousands of candidates: ~5 % of all pairs agree at random, more than the right ones), while two right
  // candidates share all the other right ones.
  const std::vector<int> second = second_order(graph);
  std::vector<int> seeds(second.size());
  std::iota(seeds.begin(), seeds.end(), 0);
  std::stable_sort(seeds.begin(), seeds.end(), [&](int x, int y) { return second[std::size_t(x)] > second[std::size_t(y)]; });

  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(K);
  std::vector<bool> explained(std::size_t(K), false);
  Hypothesis best;
  int tried = 0;
  for (int seed : seeds) {
    if (second[std::size_t(seed)] < 2) break;
    // After `seeds`, go on only while no hypothesis is good enough to be returned (a pair about to be refused).
    if (tried >= cfg.consensus.seeds && (best.score >= cfg.consensus.seed_overlap || tried >= cfg.consensus.max_seeds))
      break;
    if (explained[std::size_t(seed)]) continue;  // an earlier hypothesis covers it: grow elsewhere
    ++tried;
    const std::vector<int> clique = grow_clique(graph, seed);
    if (clique.size() < 3) continue;
    std::vector<bool> in(std::size_t(K), false);
    for (int k : clique) in[std::size_t(k)] = true;
    Eigen::Matrix4d T;
    if (!scorer.fit(in, ones, T)) continue;
    const Eigen::VectorXd r2 = refit_unweighted(scorer, T, ones);
    const std::vector<bool> support = scorer.inliers(r2);
    for (int k = 0; k < K; ++k) explained[std::size_t(k)] = explained[std::size_t(k)] || support[std::size_t(k)];
    if (scorer.score(r2) < cfg.min_inliers) continue;  // too little support to be the pose anyway
    const double s = overlap(T);
    if (s > best.score) best.score = s, best.T = T;
    if (best.score >= cfg.consensus.stop_overlap) break;  // no wrong hypothesis measured near it
  }
  return best;
}

}  // namespace

double keypoint_overlap(const Eigen::Matrix3Xf& kp_a, const Eigen::Matrix3Xf& kp_b, const Eigen::Matrix4d& T_a_b,
                        double distance) {
  return Overlap(kp_a, kp_b, distance)(T_a_b);
}

std::vector<Match> candidate_matches(const Eigen::MatrixXf& log_p, int per_keypoint) {
  const Eigen::Index n = log_p.rows() - 1, m = log_p.cols() - 1;
  if (n <= 0 || m <= 0) return {};
  const auto inner = log_p.topLeftCorner(n, m);
  std::vector<std::int64_t> keys;
  std::vector<int> order;
  for (Eigen::Index i = 0; i < n; ++i) {
    best_of(inner.row(i), per_keypoint, order);
    for (int j : order) keys.push_back(std::int64_t(i) * m + j);
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    best_of(inner.col(j), per_keypoint, order);
    for (int i : order) keys.push_back(std::int64_t(i) * m + j);
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  std::vector<Match> out;
  out.reserve(keys.size());
  for (std::int64_t key : keys) {
    const int i = int(key / m), j = int(key % m);
    out.push_back({i, j, std::exp(inner(i, j))});
  }
  return out;
}

RobustPose consensus_pose(const Eigen::Matrix3Xf& kp_a, const Eigen::Matrix3Xf& kp_b,
                          std::vector<Match> candidates, const PoseConfig& cfg,
                          const Eigen::Matrix4d* polish) {
  RobustPose out;
  // The graph takes K^2 / 8 bytes: beyond max_candidates only the most confident are kept (a config with
  // tens of thousands of key-points would otherwise ask for gigabytes).
  if (int(candidates.size()) > cfg.consensus.max_candidates) {
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const Match& x, const Match& y) { return x.confidence > y.confidence; });
    candidates.resize(std::size_t(cfg.consensus.max_candidates));
  }
  const int K = int(candidates.size());
  out.inlier.assign(std::size_t(K), false);
  if (K < cfg.min_matches || K < 3) {
    out.status = PoseStatus::too_few_matches;
    return out;
  }
  Eigen::Matrix3Xd a(3, K), b(3, K);
  Eigen::VectorXd w(K);
  for (int k = 0; k < K; ++k) {
    const Match& m = candidates[std::size_t(k)];
    a.col(k) = kp_a.col(m.a).cast<double>(), b.col(k) = kp_b.col(m.b).cast<double>(), w(k) = m.confidence;
  }
  const Overlap overlap(kp_a, kp_b, cfg.consensus.overlap_distance);
  Scorer scorer(a, b, candidates, cfg.inlier_distance);
  Hypothesis best;
  if (polish) {  // no cliques: the given pose, refitted as a clique's is
    best.T = *polish;
    refit_unweighted(scorer, best.T, Eigen::VectorXd::Ones(K));
    best.score = 0;  // only its sign is read; the overlap is measured once the weighted refits are done
  } else {
    best = best_clique(a, b, candidates, cfg, scorer, overlap);
  }
  if (best.score < 0) {
    out.status = PoseStatus::too_few_inliers;
    return out;
  }
  // Weighted refits (confidences as weights) on the winner's inliers; a refit that loses support is not taken.
  Eigen::Matrix4d T = best.T;
  Eigen::VectorXd r2 = scorer.residuals(T);
  std::vector<bool> in = scorer.inliers(r2);
  int support = scorer.supporting_keypoints(in);
  for (int step = 0; step < cfg.refinement_steps; ++step) {
    Eigen::Matrix4d refit;
    if (!scorer.fit(in, w, refit)) break;
    const Eigen::VectorXd r2_next = scorer.residuals(refit);
    std::vector<bool> in_next = scorer.inliers(r2_next);
    const int support_next = scorer.supporting_keypoints(in_next);
    if (support_next < support) break;
    T = refit, r2 = r2_next, in = std::move(in_next), support = support_next;
  }
  if (cfg.final_inlier_distance > 0 && cfg.final_inlier_distance < cfg.inlier_distance) {
    Scorer tight(a, b, candidates, cfg.final_inlier_distance);
    bool refitted = false;
    for (int step = 0; step < cfg.refinement_steps; ++step) {
      const std::vector<bool> in_tight = tight.inliers(tight.residuals(T));
      Eigen::Matrix4d refit;
      if (tight.supporting_keypoints(in_tight) < cfg.min_inliers || !tight.fit(in_tight, w, refit)) break;
      T = refit, refitted = true;
    }
    // The checks below see the pose's support at inlier_distance, measured again only when T moved.
    if (refitted) r2 = scorer.residuals(T), in = scorer.inliers(r2), support = scorer.supporting_keypoints(in);
  }
  double sq = 0;
  int count = 0;
  for (int k = 0; k < K; ++k)
    if (in[std::size_t(k)]) sq += r2(k), ++count;
  out.inlier = in;
  out.inliers = support;
  out.overlap = overlap(T);
  out.rmse = count > 0 ? std::sqrt(sq / count) : 0.0;
  if (support < cfg.min_inliers) {
    out.status = PoseStatus::too_few_inliers;
    return out;
  }
  if (out.overlap < cfg.consensus.min_overlap) {
    out.status = PoseStatus::too_little_overlap;
    return out;
  }
  if (!polish && cfg.consensus.ambiguity_ratio > 0 &&
      shifted_overlap(overlap, T, out.overlap, cfg.consensus) >= cfg.consensus.ambiguity_ratio * out.overlap) {
    out.status = PoseStatus::ambiguous;
    return out;
  }
  Eigen::Matrix3Xd inlier_points, inlier_b;
  Eigen::VectorXd inlier_w;
  select_flagged(a, b, w, in, inlier_points, inlier_b, inlier_w);
  accept_unless_along_a_line(out, inlier_points, T, cfg.min_spread);
  return out;
}

}  // namespace sp
