// A-LOAM scan-to-map mapping: convergence from a perturbed start, the odometry-to-map correction, and the
// cube map's shifting and neighbourhood.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "common/error.hpp"
#include "mapping/cube_map.hpp"
#include "mapping/laser_mapping.hpp"
#include "simulator/simulator.hpp"

namespace {

double rotation_deg(const sp::Pose& T) { return sp::rotation_angle(T.rotation()) * 180.0 / M_PI; }

sp::Pose perturbation(double metres, double degrees) {
  sp::Pose D = sp::Pose::Identity();
  D.translation() = Eigen::Vector3d(0.8, -0.5, 0.3).normalized() * metres;
  D.linear() = Eigen::AngleAxisd(degrees * M_PI / 180.0, Eigen::Vector3d(0.2, 0.1, 1).normalized()).toRotationMatrix();
  return D;
}

// Refines `features` from the odometry pose `start` and checks the error against `truth`.
void expect_refined(sp::LaserMapping& mapping, const sp::Features& features, const sp::Pose& start,
                         const sp::Pose& truth, double max_m, double max_deg) {
  const sp::MappingResult r = mapping.process(features, start);
  ASSERT_TRUE(r.matched);
  EXPECT_GT(r.plane_matches, 500);
  EXPECT_GT(r.edge_matches, 50);
  const sp::Pose E = r.T_w_curr.inverse() * truth;
  EXPECT_LT(E.translation().norm(), max_m);
  EXPECT_LT(rotation_deg(E), max_deg);
  // The correction maps the (perturbed) odometry pose onto the refined one.
  EXPECT_LT(((mapping.T_wmap_wodom() * start).translation() - r.T_w_curr.translation()).norm(), 1e-9);
}

// Two simulated urban scans 3.6 m apart (frames 18 and 22) and their true relative pose.
struct StreetPair {
  sp::Features features_a, features_b;
  sp::Pose truth;
};

// The `basic` level: the tests below isolate one effect each (a bias they add, a leaf), which the `kitti`
// level's own edge errors (mixed pixels) would blur.
StreetPair street_pair() {
  sp::SimulatorConfig cfg = sp::load_simulator_config("", "urban", "basic");
  cfg.frames = 24;
  cfg.seed = 5;
  auto sim = sp::ScanSimulator::procedural(cfg);
  const sp::FeatureConfig fc;
  const std::size_t a = 18, b = 22;
  return {sp::extract_features(sim->render(a), fc), sp::extract_features(sim->render(b), fc),
          sim->route().T_w_lidar[a].inverse() * sim->route().T_w_lidar[b]};
}

}  // namespace

TEST(LoamMapping, ConvergesFromAPerturbedStart) {
  const auto [features_a, features_b, truth] = street_pair();
  sp::LaserMapping mapping(sp::MappingConfig{});
  const sp::MappingResult first = mapping.process(features_a, sp::Pose::Identity());
  EXPECT_FALSE(first.matched);  // the map is empty
  EXPECT_GT(mapping.map().plane_points(), 1000u);
  EXPECT_GT(mapping.map().edge_points(), 100u);

  // A-LOAM's 2 rounds x 4 iterations contract a 0.2 m / 1 deg error about fivefold in one frame ...
  const sp::Pose start = truth * perturbation(0.2, 1.0);
  expect_refined(mapping, features_b, start, truth, 0.05, 0.1);
  // ... and with more rounds they converge from 0.4 m / 2 deg.
  sp::MappingConfig more;
  more.rounds = 6;
  sp::LaserMapping converging(more);
  converging.process(features_a, sp::Pose::Identity());
  expect_refined(converging, features_b, truth * perturbation(0.4, 2.0), truth, 0.02, 0.05);
}

namespace {

// Scan B refined from 0.4 m / 2 deg off its true pose against a map of scan A, with `cfg`.
sp::MappingResult refined_from_off(const StreetPair& pair, const sp::MappingConfig& cfg) {
  sp::LaserMapping mapping(cfg);
  mapping.process(pair.features_a, sp::Pose::Identity());
  return mapping.process(pair.features_b, pair.truth * perturbation(0.4, 2.0));
}

// The refinement with the defaults and `rounds`, and the same with `key` set to 0 (the feature off).
std::pair<sp::MappingResult, sp::MappingResult> with_and_without(const StreetPair& pair, int rounds,
                                                                  double sp::MappingConfig::*key) {
  sp::MappingConfig cfg;
  cfg.rounds = rounds;
  const sp::MappingResult on = refined_from_off(pair, cfg);
  cfg.*key = 0;
  return {on, refined_from_off(pair, cfg)};
}

// Two refinements of the same pair end within a millimetre / 0.01 deg of each other and 2 cm of the truth.
void expect_same_pose(const sp::MappingResult& a, const sp::MappingResult& b, const sp::Pose& truth) {
  const sp::PoseGap gap = sp::pose_gap(a.T_w_curr, b.T_w_curr);
  EXPECT_LT(gap.metres, 0.001);
  EXPECT_LT(gap.degrees, 0.01);
  EXPECT_LT(sp::pose_gap(a.T_w_curr, truth).metres, 0.02);
}

}  // namespace

// The rounds end once one moved the pose less than 1 mm and 0.01 deg (MappingConfig::converged_*): from
// 0.4 m / 2 deg off, 20 rounds allowed, the refinement stops early where running all 20 would end within
// a millimetre of it.
TEST(LoamMapping, RoundsStopOnceThePoseStopsMoving) {
  const StreetPair pair = street_pair();
  const auto [stopped, all] = with_and_without(pair, 20, &sp::MappingConfig::converged_translation);
  std::printf("rounds: %d converged, %d without the stop\n", stopped.rounds, all.rounds);
  EXPECT_EQ(all.rounds, 20);
  EXPECT_LT(stopped.rounds, 10);
  expect_same_pose(stopped, all, pair.truth);
}

// A fine round re-associates only the points that moved more than 3 mm since their association
// (MappingConfig::reassociate_distance): the refinement from 0.4 m / 2 deg off ends within a millimetre of
// re-associating every point every round.
TEST(LoamMapping, ReassociatingOnlyTheMovedPointsKeepsThePose) {
  const StreetPair pair = street_pair();
  const auto [reused, every] = with_and_without(pair, 6, &sp::MappingConfig::reassociate_distance);
  expect_same_pose(reused, every, pair.truth);
  EXPECT_NEAR(double(reused.plane_matches), double(every.plane_matches), 0.01 * every.plane_matches);
}

// Coarse to fine (MappingConfig::coarse_to_fine): under a 0.3 m fine leaf, rounds on the 0.8 m points until
// they converge, then the fine rounds, end within a millimetre of the fine rounds alone from 0.4 m / 2 deg
// off, on the fine points; where the fine leaf is the coarse one nothing changes.
TEST(LoamMapping, CoarseToFineEndsWhereTheFineRoundsAlone) {
  const StreetPair pair = street_pair();
  sp::MappingConfig cfg;
  cfg.rounds = 6;
  cfg.plane_leaf = 0.3;
  const sp::MappingResult staged = refined_from_off(pair, cfg);
  cfg.coarse_to_fine = false;
  const sp::MappingResult fine = refined_from_off(pair, cfg);
  expect_same_pose(staged, fine, pair.truth);
  EXPECT_NEAR(double(staged.plane_matches), double(fine.plane_matches), 0.01 * fine.plane_matches);
  EXPECT_GT(staged.plane_matches, 2000) << "the last rounds use the 0.3 m planes";
  EXPECT_GT(staged.rounds, fine.rounds) << "coarse rounds ran first";
  cfg.plane_leaf = cfg.basin_leaf;
  const sp::MappingResult off = refined_from_off(pair, cfg);
  cfg.coarse_to_fine = true;
  const sp::MappingResult on = refined_from_off(pair, cfg);
  EXPECT_EQ(on.rounds, off.rounds);
  EXPECT_TRUE(on.T_w_curr.isApprox(off.T_w_curr, 0.0));
}

// The wider basin's coarse rounds on the points at A-LOAM's 0.8 m plane leaf (MappingConfig::basin_leaf)
// under a 0.3 m fine leaf: the guess 2 m / 8 deg off is recovered as with the fine points throughout, with
// fewer points searched within metres.
TEST(LoamMapping, TheBasinsCoarsePointsRecoverAsTheFineOnes) {
  const auto [features_a, features_b, truth] = street_pair();
  const sp::Pose wrong = truth * perturbation(2.0, 8.0);
  sp::MappingGuesses wide;
  wide.wide = true;
  for (const double basin_leaf : {0.8, 0.0}) {
    sp::MappingConfig cfg;
    cfg.plane_leaf = 0.3;
    cfg.basin_leaf = basin_leaf;
    sp::LaserMapping mapping(cfg);
    mapping.process(features_a, sp::Pose::Identity());
    const sp::MappingResult r = mapping.process(features_b, wrong, wide);
    ASSERT_TRUE(r.widened);
    EXPECT_LT(sp::pose_gap(r.T_w_curr, truth).metres, 0.05) << basin_leaf;
    EXPECT_LT(sp::pose_gap(r.T_w_curr, truth).degrees, 0.1) << basin_leaf;
    EXPECT_GT(r.plane_matches, 2000) << "the fine rounds use the 0.3 m planes";
  }
}

// A finer map leaf (MappingConfig::map_plane_leaf) keeps more of the scan's planar points in the map, as
// dense a map as the finer plane_leaf would make, while the scan's residuals keep plane_leaf.
TEST(LoamMapping, AFinerMapLeafKeepsMoreOfTheScan) {
  const auto [features_a, features_b, truth] = street_pair();
  auto run = [&](double plane_leaf, double map_plane_leaf) {
    sp::MappingConfig cfg;
    cfg.plane_leaf = plane_leaf;
    cfg.map_plane_leaf = map_plane_leaf;
    auto mapping = std::make_unique<sp::LaserMapping>(cfg);
    mapping->process(features_a, sp::Pose::Identity());
    const std::size_t planes = mapping->map().plane_points();
    const sp::MappingResult r = mapping->process(features_b, truth * perturbation(0.1, 0.5));
    EXPECT_TRUE(r.matched);
    const sp::Pose E = r.T_w_curr.inverse() * truth;
    EXPECT_LT(E.translation().norm(), 0.05);
    return std::make_pair(planes, r.plane_matches);
  };
  const auto [coarse_map, coarse_matches] = run(0.8, 0.0);
  const auto [fine_map, fine_matches] = run(0.8, 0.4);
  const auto [fine_both_map, fine_both_matches] = run(0.4, 0.0);
  std::printf("map plane points: 0.8 m %zu, map 0.4 m %zu, both 0.4 m %zu; plane matches %d / %d / %d\n", coarse_map,
              fine_map, fine_both_map, coarse_matches, fine_matches, fine_both_matches);
  EXPECT_GT(fine_map, 2 * coarse_map);
  EXPECT_EQ(fine_map, fine_both_map);  // the map takes the scan at 0.4 m either way
  // More of the scan's 0.8 m points find five map neighbours within 1 m (measured 1183 -> 1904), but the
  // residuals stay the scan's: a third of the 0.4 m scan's (5755).
  EXPECT_GT(fine_matches, coarse_matches);
  EXPECT_LT(2 * fine_matches, fine_both_matches);
}

// The Huber scale: a tenth of the scan's planar points 25 cm off their surface along the driving direction
// (points associated with the wrong surface, planes fitted across an edge) bias the fit forwards. Beyond the
// scale a residual pulls with the scale's weight, so the product's 0.05 m (2.5 x the sensor's noise) lets
// them pull half as hard as A-LOAM's 0.1 m against the residuals of the true surfaces.
TEST(LoamMapping, TheSmallerHuberScaleResistsBiasedResiduals) {
  const auto [features_a, features_b, truth] = street_pair();
  sp::Features biased = features_b;
  std::mt19937 rng(3);
  for (sp::PointXYZI& p : biased.less_flat)
    if (rng() % 10 == 0) p.x += 0.25f;
  auto step = [&](double huber, const sp::Features& scan) {
    sp::MappingConfig cfg;
    cfg.solver.huber_delta = huber;
    cfg.rounds = 4;
    // The scale's effect at the fit's optimum: every round, every point re-associated (the rounds that
    // stop early and the kept associations end within a millimetre or two of it, which would blur the
    // comparison).
    cfg.converged_translation = 0;
    cfg.reassociate_distance = 0;
    sp::LaserMapping mapping(cfg);
    mapping.process(features_a, sp::Pose::Identity());
    const sp::MappingResult r = mapping.process(scan, truth);
    EXPECT_TRUE(r.matched);
    return r.T_w_curr;
  };
  EXPECT_DOUBLE_EQ(sp::MappingConfig{}.solver.huber_delta, 0.05);
  // How far the biased points move the refined pose, with either scale.
  const double aloam = (step(0.1, biased).inverse() * step(0.1, features_b)).translation().norm();
  const double product = (step(0.05, biased).inverse() * step(0.05, features_b)).translation().norm();
  std::printf("pose moved by biased residuals: Huber 0.1 m %.4f m, 0.05 m %.4f m\n", aloam, product);
  EXPECT_GT(aloam, 0.005);
  EXPECT_LT(product, 0.75 * aloam);  // measured 0.0155 against 0.0104 m
}

// The associations of a round are found on two threads and added in the points' order: the same pose, to
// the last bit, as on one thread, for one guess and for two refined side by side.
TEST(LoamMapping, ThreadsDoNotChangeTheResult) {
  const auto [features_a, features_b, truth] = street_pair();
  sp::Pose T[2][2];
  for (int threads : {1, 2}) {
    sp::MappingConfig cfg;
    cfg.threads = threads;
    sp::LaserMapping one(cfg), two(cfg);
    one.process(features_a, sp::Pose::Identity());
    two.process(features_a, sp::Pose::Identity());
    const sp::Pose start = truth * perturbation(0.3, 1.5), other = truth * perturbation(0.1, 0.5);
    T[threads - 1][0] = one.process(features_b, start).T_w_curr;
    T[threads - 1][1] = two.process(features_b, start, &other).T_w_curr;
  }
  for (int k = 0; k < 2; ++k) {
    EXPECT_TRUE(T[0][k].matrix() == T[1][k].matrix()) << "guesses: " << k + 1;
    EXPECT_LT((T[1][k].inverse() * truth).translation().norm(), 0.1);
  }
}

TEST(LoamMapping, TheMapDecidesBetweenTwoGuesses) {
  const auto [features_a, features_b, truth] = street_pair();
  // 2 m / 8 deg off: beyond what two rounds recover (a wrong matcher pose); 0.1 m / 0.5 deg: a good one.
  const sp::Pose wrong = truth * perturbation(2.0, 8.0), good = truth * perturbation(0.1, 0.5);
  for (const bool good_first : {false, true}) {
    sp::LaserMapping mapping(sp::MappingConfig{});
    mapping.process(features_a, sp::Pose::Identity());
    const sp::Pose& primary = good_first ? good : wrong;
    const sp::Pose& second = good_first ? wrong : good;
    const sp::MappingResult r = mapping.process(features_b, primary, &second);
    ASSERT_TRUE(r.matched);
    EXPECT_EQ(r.second_guess_kept, !good_first);
    const sp::Pose E = r.T_w_curr.inverse() * truth;
    EXPECT_LT(E.translation().norm(), 0.05);
    EXPECT_LT(rotation_deg(E), 0.1);
    EXPECT_FALSE(r.poor_fit);
    EXPECT_EQ(r.degenerate_directions, 0);
    EXPECT_GT(r.observability, 0.02);  // a street: every direction observed
  }
  // Alone, the wrong guess is not recovered, and its final cost is the higher one.
  sp::LaserMapping alone(sp::MappingConfig{});
  alone.process(features_a, sp::Pose::Identity());
  const sp::MappingResult w = alone.process(features_b, wrong);
  EXPECT_GT((w.T_w_curr.inverse() * truth).translation().norm(), 0.2);
}

// Ranked on the points both guesses match (MappingGuesses::on_common_points, the first motion): the good
// guess of two is kept whichever comes first, widened or not, and the wrong one alone is not recovered.
TEST(LoamMapping, GuessesRankedOnTheirCommonPointsKeepTheGoodOne) {
  const auto [features_a, features_b, truth] = street_pair();
  const sp::Pose wrong = truth * perturbation(2.0, 15.0), good = truth * perturbation(0.1, 0.5);
  for (const bool wide : {false, true})
    for (const bool good_first : {false, true}) {
      sp::LaserMapping mapping(sp::MappingConfig{});
      mapping.process(features_a, sp::Pose::Identity());
      sp::MappingGuesses g;
      g.others.push_back(good_first ? wrong : good);
      g.wide = wide;
      g.on_common_points = true;
      const sp::MappingResult r = mapping.process(features_b, good_first ? good : wrong, g);
      ASSERT_TRUE(r.matched);
      EXPECT_EQ(r.hypothesis, good_first ? 0 : 1) << wide;
      const sp::Pose E = r.T_w_curr.inverse() * truth;
      EXPECT_LT(E.translation().norm(), 0.05) << wide << good_first;
      EXPECT_LT(rotation_deg(E), 0.1) << wide << good_first;
    }
  // The premise: widened, the wrong guess alone ends wrong (2 m / 8 deg the wider basin recovers).
  sp::LaserMapping alone(sp::MappingConfig{});
  alone.process(features_a, sp::Pose::Identity());
  sp::MappingGuesses widened;
  widened.wide = true;
  const sp::MappingResult w = alone.process(features_b, wrong, widened);
  EXPECT_GT((w.T_w_curr.inverse() * truth).translation().norm(), 0.5);
}

namespace {

// A highway as the map sees it (ground and two barriers along x, guard-rail posts every 4 m, none of which
// fixes x) with three low mounds of the verge (0.5 m, 6 m long) that do, each scan reaching 30 m either side
// of its sensor. Features of the scan taken at x = `sensor_x`.
sp::Features highway_scan(double sensor_x) {
  sp::Features f;
  const auto add = [&](sp::PointCloud& cloud, double x, double y, double z) {
    cloud.push_back({float(x - sensor_x), float(y), float(z), 0.f});
  };
  const auto ground = [](double x, double y) {
    double z = -1.73;
    if (y > 4)
      for (const double mound : {-14.0, 5.0, 23.0}) z += 0.5 * std::exp(-(x - mound) * (x - mound) / 9.0);
    return z;
  };
  const double first = std::ceil((sensor_x - 30) / 0.5) * 0.5;
  for (double x = first; x <= sensor_x + 30; x += 0.5)
    for (double y = -10; y <= 10; y += 0.5) {
      add(f.less_flat, x, y, ground(x, y));
      if (y >= -1.7 && y <= 1) add(f.less_flat, x, 10, y), add(f.less_flat, x, -10, y);  // the barriers
    }
  for (double x = std::ceil((sensor_x - 30) / 4) * 4; x <= sensor_x + 30; x += 4)
    for (double z = -1.7; z <= -0.9; z += 0.1) add(f.less_sharp, x, 9, z), add(f.less_sharp, x, -9, z);
  return f;
}

}  // namespace

// MappingGuesses::on_common_points (the gate's widened frames): the scan 12 m ahead of the map's, guessed at
// its true pose and at no motion. At the truth its last 12 m lie beyond what the map saw, unmatched; at no
// motion all of it lies on the map, and only the mounds are off. The truncated cost over all points counts
// those 12 m against the truth and keeps no motion; ranked on the points both match, the mounds decide,
// whichever guess comes first.
TEST(LoamMapping, WhatLiesAheadOfTheMapDoesNotCountAgainstAGuess) {
  sp::Pose truth = sp::Pose::Identity();
  truth.translation().x() = 12.0;
  const sp::Pose zero = sp::Pose::Identity();
  for (const bool common : {false, true})
    for (const bool truth_first : {false, true}) {
      sp::LaserMapping mapping(sp::MappingConfig{});
      mapping.process(highway_scan(0.0), sp::Pose::Identity());
      sp::MappingGuesses g;
      g.others.push_back(truth_first ? zero : truth);
      g.wide = true;
      g.on_common_points = common;
      const sp::MappingResult r = mapping.process(highway_scan(12.0), truth_first ? truth : zero, g);
      ASSERT_TRUE(r.matched);
      const double x = r.T_w_curr.translation().x();
      if (common) {
        EXPECT_EQ(r.hypothesis, truth_first ? 0 : 1) << truth_first;
        EXPECT_NEAR(x, 12.0, 0.02) << truth_first;
      } else {
        EXPECT_EQ(r.hypothesis, truth_first ? 1 : 0) << truth_first;  // the premise: no motion kept
        EXPECT_LT(x, 1.0) << truth_first;
      }
    }
}

// Two guesses without the wider basin (StickyPillars' second guess): each is scored at its start and the
// better alone refined, its first association reused: the same pose, to the last bit, as refining it alone,
// whichever order the guesses come in. Without preselection both are refined and the better kept.
TEST(LoamMapping, ThePreselectedGuessIsRefinedAlone) {
  const auto [features_a, features_b, truth] = street_pair();
  const sp::Pose better = truth * perturbation(0.05, 0.2), worse = truth * perturbation(0.4, 1.5);
  auto mapped = [&](const sp::MappingConfig& cfg) {
    auto m = std::make_unique<sp::LaserMapping>(cfg);
    m->process(features_a, sp::Pose::Identity());
    return m;
  };
  const sp::MappingConfig cfg;
  ASSERT_TRUE(cfg.preselect_guesses);
  const sp::MappingResult alone = mapped(cfg)->process(features_b, better);
  for (const bool better_first : {true, false}) {
    const sp::Pose& primary = better_first ? better : worse;
    const sp::Pose& second = better_first ? worse : better;
    const sp::MappingResult r = mapped(cfg)->process(features_b, primary, &second);
    EXPECT_EQ(r.hypothesis, better_first ? 0 : 1);
    EXPECT_EQ(r.second_guess_kept, !better_first);
    EXPECT_TRUE(r.T_w_curr.matrix() == alone.T_w_curr.matrix());
    EXPECT_DOUBLE_EQ(r.score, alone.score);
  }
  EXPECT_LT((alone.T_w_curr.inverse() * truth).translation().norm(), 0.05);
  sp::MappingConfig both = cfg;
  both.preselect_guesses = false;
  const sp::MappingResult r = mapped(both)->process(features_b, worse, &better);
  EXPECT_LT((r.T_w_curr.inverse() * truth).translation().norm(), 0.05);
}

// The basin's coarse rounds keep A-LOAM's Huber scale (basin_huber_delta 0.1 m): from a guess standing
// still while the car moved 3.6 m (a first step from rest at a large delta), most residuals are large and
// at the fine rounds' 0.05 m they pull with half the weight.
TEST(LoamMapping, TheBasinKeepsTheCoarseHuberScale) {
  const auto [features_a, features_b, truth] = street_pair();
  EXPECT_DOUBLE_EQ(sp::MappingConfig{}.basin_huber_delta, 0.1);
  sp::MappingGuesses wide;
  wide.wide = true;
  auto error_m = [&](double basin_huber) {
    sp::MappingConfig cfg;
    cfg.basin_huber_delta = basin_huber;
    sp::LaserMapping mapping(cfg);
    mapping.process(features_a, sp::Pose::Identity());
    const sp::MappingResult r = mapping.process(features_b, sp::Pose::Identity(), wide);
    EXPECT_TRUE(r.widened);
    return (r.T_w_curr.inverse() * truth).translation().norm();
  };
  const double coarse = error_m(0.1), fine = error_m(0.05);
  std::printf("from rest, 3.6 m: basin Huber 0.1 m %.4f m, 0.05 m %.4f m\n", coarse, fine);
  EXPECT_LT(coarse, 0.05);
  // With the fine rounds after a converged coarse round both end on the same pose to the millimetre here;
  // the coarse scale must not be the worse one.
  EXPECT_LE(coarse, fine + 0.001);
}

// Widened guesses that the basin's coarse rounds bring within the merge gap of an earlier one are dropped
// there (MappingGuesses::merge_gap_*): two guesses 0.8 m / 3 deg and 0.5 m / 2 deg off end as one, on the pose
// that refining both reaches.
TEST(LoamMapping, GuessesTheBasinBringsTogetherAreMerged) {
  const auto [features_a, features_b, truth] = street_pair();
  const sp::Pose first = truth * perturbation(0.8, 3.0), second = truth * perturbation(0.5, 2.0);
  auto run = [&](double gap_m, double gap_deg) {
    sp::MappingGuesses g;
    g.wide = true;
    g.others = {second};
    g.merge_gap_m = gap_m, g.merge_gap_deg = gap_deg;
    sp::LaserMapping mapping(sp::MappingConfig{});
    mapping.process(features_a, sp::Pose::Identity());
    return mapping.process(features_b, first, g);
  };
  const sp::MappingResult merged = run(0.02, 0.1), both = run(0, 0);
  ASSERT_TRUE(merged.widened && both.widened);
  EXPECT_EQ(merged.merged_guesses, 1);
  EXPECT_EQ(both.merged_guesses, 0);
  EXPECT_EQ(merged.hypothesis, 0) << "the later guess was dropped";
  EXPECT_LT(sp::pose_gap(merged.T_w_curr, both.T_w_curr).metres, 0.001);
  EXPECT_LT(sp::pose_gap(merged.T_w_curr, both.T_w_curr).degrees, 0.01);
  EXPECT_LT(sp::pose_gap(merged.T_w_curr, truth).metres, 0.02);
}

// The wider basin (MappingConfig::basin_rounds): the guess 2 m / 8 deg off that A-LOAM's two
// rounds do not recover (above) converges when its first six rounds search from 5 m down to 1.3 m; among
// guesses (a wrong one first, as a refused matcher's constant-velocity fallback at a turn) the map keeps
// the right one.
TEST(LoamMapping, TheWiderBasinRecoversAGuessFarOff) {
  const auto [features_a, features_b, truth] = street_pair();
  const sp::Pose wrong = truth * perturbation(2.0, 8.0);
  sp::MappingGuesses wide;
  wide.wide = true;
  sp::LaserMapping mapping(sp::MappingConfig{});
  mapping.process(features_a, sp::Pose::Identity());
  const sp::MappingResult r = mapping.process(features_b, wrong, wide);
  ASSERT_TRUE(r.matched);
  EXPECT_TRUE(r.widened);
  const sp::Pose E = r.T_w_curr.inverse() * truth;
  EXPECT_LT(E.translation().norm(), 0.05);
  EXPECT_LT(rotation_deg(E), 0.1);
  EXPECT_FALSE(r.poor_fit);

  // Three guesses, the first and second far off (3 m / 12 deg: beyond even the wide basin): the map decides.
  const sp::Pose farther = truth * perturbation(3.0, 12.0) , close = truth * perturbation(0.6, 3.0);
  sp::MappingGuesses three;
  three.wide = true;
  three.others = {farther, close};
  sp::LaserMapping deciding(sp::MappingConfig{});
  deciding.process(features_a, sp::Pose::Identity());
  const sp::MappingResult d = deciding.process(features_b, farther, three);
  EXPECT_EQ(d.hypothesis, 2);
  const sp::Pose Ed = d.T_w_curr.inverse() * truth;
  EXPECT_LT(Ed.translation().norm(), 0.05);
  EXPECT_LT(rotation_deg(Ed), 0.1);

  // Without widening, a poor fit of the only guess (relative to the recent fit: scan A matched at its own
  // pose) is rescued: it and the rescue guesses are refined again, widened.
  sp::MappingGuesses rescue;
  rescue.rescue = {close};
  sp::LaserMapping rescuing(sp::MappingConfig{});
  rescuing.process(features_a, sp::Pose::Identity());
  rescuing.process(features_a, sp::Pose::Identity());
  const sp::MappingResult s = rescuing.process(features_b, farther, rescue);
  EXPECT_TRUE(s.rescued);
  const sp::Pose Es = s.T_w_curr.inverse() * truth;
  EXPECT_LT(Es.translation().norm(), 0.05);
  EXPECT_LT(rotation_deg(Es), 0.1);
}

namespace {

// A corridor (ground and two walls along x, which leave x unobserved), vertical poles every 8 m on both
// sides (edges that fix x), and a ring's trace: edge points on a circle of 8 m about the sensor on the
// ground, which move with it (the same in every scan). Features of the scan taken at x = `sensor_x`.
sp::Features corridor_scan(double sensor_x) {
  sp::Features f;
  const auto add = [&](sp::PointCloud& cloud, double x, double y, double z) {
    cloud.push_back({float(x - sensor_x), float(y), float(z), 0.f});
  };
  for (double x = -30; x <= 30; x += 0.5)
    for (double w = -10; w <= 10; w += 0.5) {
      add(f.less_flat, x, w, -1.73);                          // the ground
      if (w >= -1.7 && w <= 3) add(f.less_flat, x, 10, w), add(f.less_flat, x, -10, w);  // the walls
    }
  for (double x = -20; x <= 20; x += 8)
    for (double z = -1.7; z <= 1.5; z += 0.1) add(f.less_sharp, x, 6, z), add(f.less_sharp, x, -6, z);
  for (double a = 0; a < 360; a += 0.2) {
    const double r = a * M_PI / 180.0;
    f.less_sharp.push_back({float(8 * std::cos(r)), float(8 * std::sin(r)), -1.73f, 0.f});
  }
  return f;
}

}  // namespace

// A ring's trace rises at most as steeply as its laser's elevation (MappingConfig::edge_min_slope_deg): its
// points, which move with the sensor, pull a scan 0.5 m on towards the last one as lines; with the flat
// lines left out the poles alone place it.
TEST(LoamMapping, ARingsTraceIsNoEdge) {
  const sp::Features a = corridor_scan(0.0), b = corridor_scan(0.5);
  sp::Pose truth = sp::Pose::Identity();
  truth.translation().x() = 0.5;
  const auto refined_x = [&](double min_slope_deg) {
    sp::MappingConfig cfg;
    cfg.edge_min_slope_deg = min_slope_deg;
    sp::LaserMapping mapping(cfg);
    mapping.process(a, sp::Pose::Identity());
    const sp::MappingResult r = mapping.process(b, truth);
    EXPECT_TRUE(r.matched);
    EXPECT_GT(r.edge_matches, 10);  // the poles
    return r.T_w_curr.translation().x();
  };
  EXPECT_DOUBLE_EQ(sp::MappingConfig{}.edge_min_slope_deg, 30.0);
  const double every_line = refined_x(0.0), steep_lines = refined_x(30.0);
  std::printf("refined x (truth 0.5 m): every line %.4f m, lines steeper than 30 deg %.4f m\n", every_line,
              steep_lines);
  EXPECT_LT(every_line, 0.45);                   // pulled back by the trace
  EXPECT_NEAR(steep_lines, 0.5, 0.005);
}

namespace {

// 30 steps of 10 frames on an exact (`clean`) residential street, each refined from the exact
// frame-to-frame motion, the mapping at its 10-frame settings (for_step): how far up the last pose ends, and
// how far it is pitched (about the sensor's y), in the last scan's frame.
struct EndError {
  double height_m, pitch_deg;
};
struct TenFrameSteps {
  std::unique_ptr<sp::ScanSimulator> sim;
  std::vector<sp::Features> scans;
};
// The street with its profile's parked cars, or with this many a 100 m of parking lane.
const TenFrameSteps& ten_frame_steps(double parked_cars_per_100m) {
  static std::map<double, TenFrameSteps> streets;
  auto it = streets.find(parked_cars_per_100m);
  if (it != streets.end()) return it->second;
  sp::SimulatorConfig sim_cfg = sp::load_simulator_config("", "residential", "clean");
  sim_cfg.frames = 301;
  sim_cfg.seed = 5;
  if (parked_cars_per_100m >= 0) sim_cfg.world.parked_cars_per_100m = parked_cars_per_100m;
  TenFrameSteps street{sp::ScanSimulator::procedural(sim_cfg), {}};
  for (int k = 0; k <= 300; k += 10)
    street.scans.push_back(sp::extract_features(street.sim->render(k), sp::FeatureConfig{}));
  return streets.emplace(parked_cars_per_100m, std::move(street)).first->second;
}
EndError end_error_over_ten_frame_steps(const sp::MappingConfig& cfg, double parked_cars_per_100m = -1) {
  const TenFrameSteps& street = ten_frame_steps(parked_cars_per_100m);
  const auto& sim = street.sim;
  const auto& scans = street.scans;
  const auto& T_w_lidar = sim->route().T_w_lidar;
  sp::LaserMapping mapping(sp::for_step(cfg, 10));
  sp::Pose T_w_curr = sp::Pose::Identity();
  mapping.process(scans[0], T_w_curr);
  for (std::size_t k = 1; k < scans.size(); ++k) {
    const sp::Pose T_last_curr = T_w_lidar[10 * k - 10].inverse() * T_w_lidar[10 * k];
    T_w_curr = mapping.process(scans[k], T_w_curr * T_last_curr).T_w_curr;
  }
  const sp::Pose E = (T_w_lidar[0].inverse() * T_w_lidar[300]).inverse() * T_w_curr;
  const Eigen::AngleAxisd r(E.linear());
  return EndError{E.translation().z(), r.angle() * r.axis().y() * 180.0 / M_PI};
}

}  // namespace

// A neighbourhood across a step (a kerb, the foot of a wall or of a car) fits a plane tilted towards the
// step; A-LOAM's 0.2 m test keeps it (MappingConfig::plane_max_deviation). Over a map of few scans such
// planes pitch the car up.
TEST(LoamMapping, ANeighbourhoodAcrossAStepIsNoPlane) {
  sp::MappingConfig cfg;
  cfg.plane_max_normal_angle_deg = 0;  // the deviation test alone
  cfg.two_step_ground_deg = 0;
  EXPECT_DOUBLE_EQ(cfg.plane_max_deviation, 0.05);
  const EndError product = end_error_over_ten_frame_steps(cfg);
  cfg.plane_max_deviation = 0.2;
  const EndError aloam = end_error_over_ten_frame_steps(cfg);
  std::printf("247 m at 10-frame steps, up / pitch: A-LOAM's 0.2 m %+.3f m / %+.3f deg, 0.05 m %+.3f m / %+.3f deg\n",
              aloam.height_m, aloam.pitch_deg, product.height_m, product.pitch_deg);
  EXPECT_GT(aloam.height_m, 0.2);  // measured 0.26 m, 0.11 deg against 0.10 m, 0.04 deg
  EXPECT_LT(std::abs(product.height_m), 0.5 * aloam.height_m);
  EXPECT_LT(std::abs(product.pitch_deg), 0.5 * std::abs(aloam.pitch_deg));
}

// The faces of parked cars (boxes) seen from far behind and from near: the map's neighbourhoods across a
// box's edge pass the deviation test as a plane tilted between the faces, which the scan's own points there
// do not make (MappingConfig::plane_max_normal_angle_deg). The street of the test above with 15 parked
// cars a 100 m of parking lane, and with none.
TEST(LoamMapping, APlaneTheScanDoesNotSeeThereIsNotMatched) {
  sp::MappingConfig cfg;
  cfg.two_step_ground_deg = 0;  // the normal test alone
  EXPECT_DOUBLE_EQ(cfg.plane_max_normal_angle_deg, 20.0);
  const EndError product = end_error_over_ten_frame_steps(cfg, 15);
  cfg.plane_max_normal_angle_deg = 0;
  const EndError without = end_error_over_ten_frame_steps(cfg, 15);
  const EndError no_cars = end_error_over_ten_frame_steps(cfg, 0);
  std::printf("247 m at 10-frame steps, up / pitch: without the normal test %+.3f m / %+.3f deg (no parked cars %+.3f m / "
              "%+.3f deg), with it %+.3f m / %+.3f deg\n",
              without.height_m, without.pitch_deg, no_cars.height_m, no_cars.pitch_deg, product.height_m,
              product.pitch_deg);
  // Measured: 0.24 m / 0.11 deg without the test (0.04 m / 0.02 deg without the cars), 0.15 m / 0.07 deg with it.
  EXPECT_GT(without.height_m, 2 * std::abs(no_cars.height_m));  // the cars' faces are what tilts the fit
  EXPECT_LT(std::abs(product.height_m), 0.7 * without.height_m);
  EXPECT_LT(std::abs(product.pitch_deg), 0.7 * std::abs(without.pitch_deg));
}

// The same street and cars (MappingConfig::two_step_ground_deg): with the tilt and height taken from the
// ground alone, the faces that lean (a car's bonnet and glass, its curved body, seen from far behind) no
// longer tilt the fit; the heading and position still use them.
TEST(LoamMapping, TheGroundAloneTiltsThePose) {
  sp::MappingConfig cfg;
  EXPECT_DOUBLE_EQ(cfg.two_step_ground_deg, 10.0);
  const EndError product = end_error_over_ten_frame_steps(cfg, 15);
  cfg.two_step_ground_deg = 0;
  const EndError one_solve = end_error_over_ten_frame_steps(cfg, 15);
  std::printf("247 m at 10-frame steps with parked cars, up / pitch: one 6-DoF solve %+.3f m / %+.3f deg, "
              "two steps %+.3f m / %+.3f deg\n",
              one_solve.height_m, one_solve.pitch_deg, product.height_m, product.pitch_deg);
  // Measured: 0.145 m / 0.066 deg in one solve (the normal test on in both), 0.007 m / 0.008 deg in two steps.
  EXPECT_LT(std::abs(product.height_m), 0.3 * std::abs(one_solve.height_m));
  EXPECT_LT(std::abs(product.pitch_deg), 0.3 * std::abs(one_solve.pitch_deg));
}

namespace {

// A corridor (ground and walls along x, as corridor_scan) with plates 0.3 m thick across x (signs) and
// square posts 0.3 m wide beside the inner ones, each scan seeing the faces that look towards it. The scan at x = 1
// has passed those at x = -3 by 4 m: it sees their faces at -2.85, which the map saw only from the scan
// at x = -20, at -3.15. Both scans see the same faces of those at x = -25 and x = 15.
sp::Features objects_passed_scan(double sensor_x, const std::vector<double>& objects = {-25.0, -3.0, 15.0},
                                 bool ground = true) {
  sp::Features f;
  const auto add = [&](sp::PointCloud& cloud, double x, double y, double z) {
    cloud.push_back({float(x - sensor_x), float(y), float(z), 0.f});
  };
  for (double x = -30; x <= 30; x += 0.5)
    for (double w = -10; w <= 10; w += 0.5) {
      if (ground) add(f.less_flat, x, w, -1.73);
      if (w >= -1.7 && w <= 3) add(f.less_flat, x, 10, w), add(f.less_flat, x, -10, w);
    }
  const double half = 0.15;
  for (const double x0 : objects) {
    const double face = x0 + (sensor_x < x0 ? -half : half);  // the face towards the sensor
    for (const double y0 : {-7.0, -4.0, 4.0, 7.0}) {
      for (double y = y0 - 1; y <= y0 + 1; y += 0.1)  // a plate 2 m wide
        for (double z = -1.2; z <= 0.8; z += 0.1) add(f.less_flat, face, y, z);
      if (std::abs(y0) < 5)  // a post beside the inner plates, 5.5 m from the path
        for (double z = -1.7; z <= 1.5; z += 0.1) add(f.less_sharp, face, y0 + (y0 > 0 ? 1.5 : -1.5), z);
    }
  }
  return f;
}

// The scan at x = 1 refined against the map of the scan at x = -20, each guessed at its true pose.
sp::MappingResult refined_after_passing(bool same_side, const std::vector<double>& objects = {-25.0, -3.0, 15.0}) {
  sp::Pose T_w_a = sp::Pose::Identity(), T_w_b = sp::Pose::Identity();
  T_w_a.translation().x() = -20.0;
  T_w_b.translation().x() = 1.0;
  sp::MappingConfig cfg;
  cfg.same_side = same_side;
  cfg.plane_max_normal_angle_deg = 0;  // the side test alone
  sp::LaserMapping mapping(cfg);
  mapping.process(objects_passed_scan(-20.0, objects), T_w_a);
  return mapping.process(objects_passed_scan(1.0, objects), T_w_b);
}

}  // namespace

// MappingConfig::same_side: the scan at x = 1 sees the far faces of the plates and posts it has passed;
// matched to their near faces, which the map saw from x = -20, they pull it back towards the last scan.
// Matched only where the map saw them from the same side, the other plates and posts place it.
TEST(LoamMapping, AFaceSeenFromTheOtherSideIsNotMatched) {
  EXPECT_TRUE(sp::MappingConfig{}.same_side);
  const sp::MappingResult any = refined_after_passing(false), same = refined_after_passing(true);
  ASSERT_TRUE(any.matched && same.matched);
  EXPECT_FALSE(same.any_side);  // the corridor's other plates and posts observe x
  std::printf("refined x (truth 1 m): any side %.4f m (%d planes, %d edges), same side %.4f m (%d planes, %d edges)\n",
              any.T_w_curr.translation().x(), any.plane_matches, any.edge_matches, same.T_w_curr.translation().x(),
              same.plane_matches, same.edge_matches);
  EXPECT_LT(any.T_w_curr.translation().x(), 0.98);  // pulled back by the far faces
  EXPECT_NEAR(same.T_w_curr.translation().x(), 1.0, 0.002);
  EXPECT_LT(same.plane_matches, any.plane_matches);  // the far faces of the plates passed: unmatched
  EXPECT_LT(same.edge_matches, any.edge_matches);    // ... and of the posts
  EXPECT_GT(same.edge_matches, 10);                  // the posts at -25 and 15 m
}

// Where the same-side planes leave a direction unobserved every match counts: with the plates and posts
// passed alone across the corridor, nothing else measures x, and their far faces (biased by their
// thickness) are better than no measurement.
TEST(LoamMapping, EveryMatchCountsWhereTheSameSideOnesLeaveADirectionUnobserved) {
  const sp::MappingResult any = refined_after_passing(false, {-3.0}), same = refined_after_passing(true, {-3.0});
  ASSERT_TRUE(same.matched);
  EXPECT_TRUE(same.any_side);
  EXPECT_FALSE(any.any_side);  // same_side off: never
  EXPECT_EQ(same.degenerate_directions, 0);
  EXPECT_EQ(same.plane_matches, any.plane_matches);
  EXPECT_DOUBLE_EQ(same.T_w_curr.translation().x(), any.T_w_curr.translation().x());
  EXPECT_LT(same.T_w_curr.translation().x(), 0.98);  // the far faces' bias, as with same_side off
}

// The two steps need ground: where the planes about the sensor's up axis do not observe the tilt and the
// height (the corridor above without its ground: walls and plates, all upright), a round solves all six
// at once (MappingConfig::two_step_ground_deg).
namespace {

sp::MappingResult refined_in_corridor(bool ground) {
  const std::vector<double> objects = {-25.0, -3.0, 15.0};
  sp::Pose T_w_a = sp::Pose::Identity(), T_w_b = sp::Pose::Identity();
  T_w_a.translation().x() = -20.0;
  T_w_b.translation().x() = 1.0;
  sp::LaserMapping mapping(sp::MappingConfig{});
  mapping.process(objects_passed_scan(-20.0, objects, ground), T_w_a);
  return mapping.process(objects_passed_scan(1.0, objects, ground), T_w_b);
}

}  // namespace

TEST(LoamMapping, WithoutGroundARoundSolvesAllSixAtOnce) {
  const sp::MappingResult with_ground = refined_in_corridor(true), without = refined_in_corridor(false);
  ASSERT_TRUE(with_ground.matched && without.matched);
  EXPECT_TRUE(with_ground.two_step);
  EXPECT_FALSE(without.two_step);
  EXPECT_GT(without.degenerate_directions, 0);  // upright planes alone leave the height unobserved
  EXPECT_NEAR(with_ground.T_w_curr.translation().x(), 1.0, 0.002);
  EXPECT_NEAR(with_ground.T_w_curr.translation().z(), 0.0, 0.002);
}

// Nor where the round's planes together leave a direction unobserved (the corridor of ARingsTraceIsNoEdge:
// ground and walls along x, poles the only hold on x), as along a bare highway: there the ground's slight
// hold on that direction is much of what the map has, and a tilt step taken first would spend it on the tilt.
TEST(LoamMapping, AlongAnUnobservedDirectionARoundSolvesAllSixAtOnce) {
  sp::Pose truth = sp::Pose::Identity();
  truth.translation().x() = 0.5;
  sp::LaserMapping mapping(sp::MappingConfig{});
  mapping.process(corridor_scan(0.0), sp::Pose::Identity());
  const sp::MappingResult r = mapping.process(corridor_scan(0.5), truth);
  ASSERT_TRUE(r.matched);
  EXPECT_GT(r.degenerate_directions, 0);  // the planes leave x unobserved
  EXPECT_FALSE(r.two_step);
  EXPECT_NEAR(r.T_w_curr.translation().x(), 0.5, 0.005);  // the poles place it
}

// A map point keeps the sensor position of its insert ("first"); the "centroid" map's voxels mix scans and
// know none.
TEST(LoamCubeMap, PointsKeepTheirViewpoint) {
  for (const std::string update : {"first", "centroid"}) {
    sp::CubeGridConfig cfg;
    cfg.voxel_update = update;
    sp::CubeMap map(cfg);
    map.insert({}, {{1.f, 0.f, 0.f, 0.f}}, 0.4, 0.8, Eigen::Vector3d(-5, 0, 0));
    map.insert({}, {{1.f, 3.f, 0.f, 0.f}}, 0.4, 0.8, Eigen::Vector3d(7, 2, 1));
    map.select(Eigen::Vector3d::Zero());
    Eigen::Vector3f pts[2];
    float d2[2];
    std::uint32_t views[2];
    ASSERT_EQ(map.knn_within(sp::CubeMap::Layer::planes, Eigen::Vector3f(1.f, 2.5f, 0.f), 2, 25.0, pts, d2, views), 2u);
    Eigen::Vector3d o;
    if (update == "first") {
      ASSERT_TRUE(map.viewpoint(views[0], o));  // the nearer point, (1, 3, 0): the second insert
      EXPECT_EQ(o, Eigen::Vector3d(7, 2, 1));
      ASSERT_TRUE(map.viewpoint(views[1], o));
      EXPECT_EQ(o, Eigen::Vector3d(-5, 0, 0));
    } else {
      EXPECT_FALSE(map.viewpoint(views[0], o)) << update;
      EXPECT_FALSE(map.viewpoint(views[1], o)) << update;
    }
  }
}

TEST(LoamCubeMap, ShiftsAndClearsTheFarSlice) {
  sp::CubeGridConfig cfg;  // 21 x 21 x 11 cubes of 50 m, origin in cube (10, 10, 5)
  sp::CubeMap map(cfg);
  // One point in grid column 0 (world x in [-525, -475)), one at the origin.
  map.insert({{-500, 0, 0, 0}, {0, 0, 0, 0}}, {}, 0.4, 0.8, Eigen::Vector3d::Zero());
  EXPECT_EQ(map.edge_points(), 2u);
  map.recentre(Eigen::Vector3d(300, 0, 0));  // grid column 16: inside the margin, no shift
  EXPECT_EQ(map.shifts(), 0u);
  map.recentre(Eigen::Vector3d(400, 0, 0));  // column 18 = 21 - 3: shift once, column 0 falls off
  EXPECT_EQ(map.shifts(), 1u);
  EXPECT_EQ(map.edge_points(), 1u);
  EXPECT_EQ(map.points(), 1u);  // the running count follows the shift

  sp::PointCloud edges, planes;
  map.gather(Eigen::Vector3d(400, 0, 0), edges, planes);
  EXPECT_TRUE(edges.empty());  // the origin is 8 cubes away, outside the 5 x 5 x 3 neighbourhood
  map.gather(Eigen::Vector3d(60, 0, 0), edges, planes);
  EXPECT_EQ(edges.size(), 1u);
}

TEST(LoamCubeMap, RefiltersCubesOnInsertion) {
  sp::CubeMap map(sp::CubeGridConfig{});
  sp::PointCloud planes;
  for (int i = 0; i < 100; ++i) planes.push_back({0.01f * float(i % 10), 0.01f * float(i / 10), 0, 0});
  map.insert({}, planes, 0.4, 0.8, Eigen::Vector3d::Zero());
  EXPECT_EQ(map.plane_points(), 1u);  // all in one 0.8 m voxel
  map.insert({}, planes, 0.4, 0.8, Eigen::Vector3d::Zero());
  EXPECT_EQ(map.plane_points(), 1u);  // the map does not grow with repeated points
  EXPECT_EQ(map.points(), 1u);        // ... nor its running count
}

// "first" (the default): a voxel keeps the point that came first, exactly; "centroid" (A-LOAM) moves it to
// the mean of its old point and the new ones.
TEST(LoamCubeMap, VoxelUpdateKeepsTheFirstPointOrTheCentroid) {
  const sp::PointCloud first{{0.1f, 0.1f, 0.1f, 0}}, second{{0.5f, 0.3f, 0.7f, 0}};  // one 0.8 m voxel
  for (const std::string update : {"first", "centroid"}) {
    sp::CubeGridConfig cfg;
    cfg.voxel_update = update;
    sp::CubeMap map(cfg);
    map.insert(first, first, 0.4, 0.8, Eigen::Vector3d::Zero());  // the edge leaf (0.4) splits them
    map.insert(second, second, 0.4, 0.8, Eigen::Vector3d::Zero());
    sp::PointCloud edges, planes;
    map.gather(Eigen::Vector3d::Zero(), edges, planes);
    ASSERT_EQ(planes.size(), 1u) << update;
    EXPECT_EQ(edges.size(), 2u) << update;
    EXPECT_EQ(map.points(), 3u) << update;
    const Eigen::Vector3f expected = update == "first" ? first[0].xyz() : Eigen::Vector3f(0.3f, 0.2f, 0.4f);
    EXPECT_LT((planes[0].xyz() - expected).norm(), 1e-6f) << update;
  }
  sp::CubeGridConfig bad;
  bad.voxel_update = "median";
  try {
    sp::CubeMap map(bad);
    FAIL() << "an unknown voxel_update was accepted";
  } catch (const sp::Error& e) {
    EXPECT_NE(std::string(e.what()).find("median"), std::string::npos) << e.what();
  }
}

// The cells' k-NN search equals a brute-force search over the selected neighbourhood (gather's points):
// queries across cube borders, at the fine radius and the wider basin's, in both voxel_update modes.
TEST(LoamCubeMap, CellSearchEqualsBruteForce) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-30.f, 130.f), h(-3.f, 3.f);
  for (const std::string update : {"first", "centroid"}) {
    sp::CubeGridConfig cfg;
    cfg.voxel_update = update;
    sp::CubeMap map(cfg);
    for (int batch = 0; batch < 3; ++batch) {
      sp::PointCloud planes;
      for (int i = 0; i < 4000; ++i) planes.push_back({u(rng), 0.1f * u(rng), h(rng), 0.f});
      map.insert({}, planes, 0.4, 0.8, Eigen::Vector3d::Zero());
    }
    const Eigen::Vector3d sensor(10, 0, 0);
    const std::array<std::size_t, 2> n = map.select(sensor);
    sp::PointCloud edges, gathered;
    map.gather(sensor, edges, gathered);
    EXPECT_EQ(n[0], 0u);
    ASSERT_EQ(n[1], gathered.size());
    ASSERT_GT(gathered.size(), 1000u);
    for (int t = 0; t < 300; ++t) {
      const Eigen::Vector3f q(u(rng), 0.1f * u(rng), h(rng));
      for (const double r2 : {1.0, 25.0}) {
        std::vector<float> brute;
        for (const auto& p : gathered)
          if ((p.xyz() - q).squaredNorm() < float(r2)) brute.push_back((p.xyz() - q).squaredNorm());
        std::sort(brute.begin(), brute.end());
        Eigen::Vector3f pts[5];
        float d2[5];
        const std::size_t found = map.knn_within(sp::CubeMap::Layer::planes, q, 5, r2, pts, d2);
        ASSERT_EQ(found, std::min<std::size_t>(5, brute.size())) << update << " r2 " << r2;
        for (std::size_t i = 0; i < found; ++i) {
          EXPECT_FLOAT_EQ(d2[i], brute[i]);
          EXPECT_FLOAT_EQ((pts[i] - q).squaredNorm(), d2[i]);
        }
      }
    }
  }
  // Outside the selected neighbourhood nothing is found: the cube at x = 150 m is beyond 5 x 5 x 3 of x = 400.
  sp::CubeMap map(sp::CubeGridConfig{});
  map.insert({}, {{150.f, 0.f, 0.f, 0.f}}, 0.4, 0.8, Eigen::Vector3d::Zero());
  Eigen::Vector3f pts[1];
  float d2[1];
  map.select(Eigen::Vector3d(400, 0, 0));
  EXPECT_EQ(map.knn_within(sp::CubeMap::Layer::planes, Eigen::Vector3f(150.5f, 0, 0), 1, 1.0, pts, d2), 0u);
  map.select(Eigen::Vector3d(200, 0, 0));
  EXPECT_EQ(map.knn_within(sp::CubeMap::Layer::planes, Eigen::Vector3f(150.5f, 0, 0), 1, 1.0, pts, d2), 1u);
}

// Cells far fuller than one block of the distance loop (64 points): a 2 m box of 3000 points.
TEST(LoamCubeMap, CellSearchEqualsBruteForceInFullCells) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(0.1f, 3.9f);
  sp::PointCloud planes;
  for (int i = 0; i < 3000; ++i) planes.push_back({u(rng), u(rng), u(rng) - 2.f, 0.f});
  sp::CubeMap map(sp::CubeGridConfig{});
  map.insert({}, planes, 0.4, 0.0, Eigen::Vector3d::Zero());  // leaf 0: every point kept
  map.select(Eigen::Vector3d::Zero());
  for (int t = 0; t < 200; ++t) {
    const Eigen::Vector3f q(u(rng), u(rng), u(rng) - 2.f);
    std::vector<float> brute;
    for (const auto& p : planes)
      if ((p.xyz() - q).squaredNorm() < 1.f) brute.push_back((p.xyz() - q).squaredNorm());
    std::sort(brute.begin(), brute.end());
    Eigen::Vector3f pts[20];
    float d2[20];
    const std::size_t found = map.knn_within(sp::CubeMap::Layer::planes, q, 20, 1.0, pts, d2);
    ASSERT_EQ(found, std::min<std::size_t>(20, brute.size()));
    for (std::size_t i = 0; i < found; ++i) EXPECT_FLOAT_EQ(d2[i], brute[i]);
  }
}

TEST(LoamCellTable, FindsEveryCellItWasGivenAndNoOther) {
  sp::CellTable table;
  EXPECT_EQ(table.find(7), nullptr);
  // Enough keys to grow the table several times; keys that collide in their low bits.
  for (std::uint64_t k = 0; k < 5000; ++k) table[k << 21].push_back(Eigen::Vector3f(float(k), 0.f, 0.f));
  table[5u << 21].push_back(Eigen::Vector3f(-1.f, 0.f, 0.f));  // an existing cell takes a second point
  EXPECT_EQ(table.size(), 5000u);
  for (std::uint64_t k = 0; k < 5000; ++k) {
    const sp::CellPoints* c = table.find(k << 21);
    ASSERT_NE(c, nullptr) << k;
    ASSERT_EQ(c->size(), k == 5 ? 2u : 1u);
    EXPECT_EQ(c->x[0], float(k));
  }
  EXPECT_EQ(table.find(1), nullptr);
  EXPECT_EQ(table.find(std::uint64_t(5000) << 21), nullptr);
  table.clear();
  EXPECT_EQ(table.size(), 0u);
  EXPECT_EQ(table.find(0), nullptr);
}

TEST(LoamCubeMap, EvictsTheFarthestCubesBeyondThePointBudget) {
  sp::CubeGridConfig cfg;
  cfg.max_points = 350;
  sp::CubeMap map(cfg);
  // 100 plane points (1 m apart, one 0.8 m voxel each) in each of cubes x = 0, 1, 3, 5 (world x 0, 50, 150,
  // 250 m), inserted while the sensor is at the origin: 400 points, 50 over the budget.
  auto block = [](float x0) {
    sp::PointCloud c;
    for (int i = 0; i < 100; ++i) c.push_back({x0 + float(i % 10) - 4.5f, float(i / 10) - 4.5f, 0.f, 0.f});
    return c;
  };
  for (float x : {0.f, 50.f, 150.f}) map.insert({}, block(x), 0.4, 0.8, Eigen::Vector3d::Zero());
  EXPECT_EQ(map.points(), 300u);
  EXPECT_EQ(map.evicted_cubes(), 0u);
  map.insert({}, block(250.f), 0.4, 0.8, Eigen::Vector3d::Zero());
  // Over budget: the farthest cube goes (x = 250 m), just enough to fit.
  EXPECT_EQ(map.evicted_cubes(), 1u);
  EXPECT_EQ(map.points(), 300u);
  EXPECT_EQ(map.plane_points(), 300u);
  sp::PointCloud edges, planes;
  map.gather(Eigen::Vector3d(150, 0, 0), edges, planes);
  EXPECT_EQ(planes.size(), 200u);  // x = 50 and 150 are left of the neighbourhood of x = 150 (50 ... 250 m)
  // A further block near the sensor: the next farthest outside the neighbourhood (x = 150 m) goes.
  map.insert({}, block(-50.f), 0.4, 0.8, Eigen::Vector3d::Zero());
  EXPECT_EQ(map.evicted_cubes(), 2u);
  EXPECT_EQ(map.points(), 300u);
  map.gather(Eigen::Vector3d(150, 0, 0), edges, planes);
  EXPECT_EQ(planes.size(), 100u);

  // The matching neighbourhood is kept even when it alone exceeds the budget.
  cfg.max_points = 50;
  sp::CubeMap small(cfg);
  small.insert({}, block(0.f), 0.4, 0.8, Eigen::Vector3d::Zero());
  small.insert({}, block(50.f), 0.4, 0.8, Eigen::Vector3d::Zero());
  EXPECT_EQ(small.points(), 200u);
  EXPECT_EQ(small.evicted_cubes(), 0u);
}
