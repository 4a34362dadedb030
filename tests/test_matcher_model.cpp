// The network and its weight file: BatchNorm folding, the interleaved head split against a direct
// reference implementation, permutation equivariance through network + Sinkhorn, and the loader's
// rejections (truncated file, wrong shape, missing tensor) naming what is wrong.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "common/error.hpp"
#include "matcher/kernels.hpp"
#include "matcher/keypoint_selector.hpp"
#include "matcher/model.hpp"
#include "matcher/sinkhorn.hpp"
#include "matcher/stickypillars.hpp"
#include "test_helpers.hpp"

namespace sp {
namespace {

ModelDims small_dims() {
  ModelDims d;
  d.points_per_pillar = 4;
  d.feature_dim = 16;
  d.heads = 4;
  d.positional_widths = {8, 16};
  d.layers = 2;  // one self, one cross layer
  d.position_scale = 10.0;
  return d;
}

Eigen::MatrixXf random_matrix(Eigen::Index r, Eigen::Index c, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g;
  Eigen::MatrixXf m(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) m(i, j) = g(rng);
  return m;
}

// ---- A direct reference: PyTorch layouts, BatchNorm unfolded, heads by explicit interleaved indexing.
struct Reference {
  const SafeTensors& st;
  ModelDims d;
  Eigen::MatrixXf lin(const std::string& name, const Eigen::MatrixXf& x) const {
    const Tensor& w = st.tensors.at(name + ".weight");
    const Eigen::MatrixXf W =
        Eigen::Map<const Eigen::Matrix<float, -1, -1, Eigen::RowMajor>>(w.data.data(), w.shape[0], w.shape[1]);
    const Eigen::VectorXf b = Eigen::Map<const Eigen::VectorXf>(st.tensors.at(name + ".bias").data.data(), w.shape[0]);
    return (W * x).colwise() + b;
  }
  Eigen::MatrixXf bn(const std::string& name, Eigen::MatrixXf x) const {
    auto v = [&](const char* s) { return st.tensors.at(name + s).data; };
    const auto g = v(".weight"), b = v(".bias"), mu = v(".running_mean"), var = v(".running_var");
    for (Eigen::Index c = 0; c < x.rows(); ++c)
      x.row(c) = ((x.row(c).array() - mu[c]) / std::sqrt(var[c] + float(d.bn_eps)) * g[c] + b[c]).matrix();
    return x;
  }
  Eigen::MatrixXf encode(const Eigen::Matrix3Xf& kp, const Eigen::MatrixXf& pillars) const {
    Eigen::MatrixXf f;
    if (d.pointnet_pillars) {  // every point through the layer, ReLU, max over the pillar's non-zero points
      f = Eigen::MatrixXf::Zero(d.feature_dim, pillars.cols());
      for (Eigen::Index i = 0; i < pillars.cols(); ++i)
        for (int k = 0; k < d.points_per_pillar; ++k) {
          const Eigen::MatrixXf p = pillars.block(k * d.point_features, i, d.point_features, 1);
          if (p.cwiseAbs().maxCoeff() == 0.f) continue;
          f.col(i) = f.col(i).cwiseMax(bn("pillar_encoder.bn", lin("pillar_encoder.linear", p)).cwiseMax(0.f));
        }
    } else {
      f = bn("pillar_encoder.bn", lin("pillar_encoder.linear", pillars)).cwiseMax(0.f);
    }
    Eigen::MatrixXf h = kp / float(d.position_scale);
    const std::size_t L = d.positional_widths.size();
    for (std::size_t i = 0; i <= L; ++i) {
      const std::string n = "positional_encoder." + std::to_string(i);
      h = lin(n + ".linear", h);
      if (i < L) h = bn(n + ".bn", h).cwiseMax(0.f);
    }
    return f + h;
  }
  Eigen::MatrixXf attention(int l, const Eigen::MatrixXf& x, const Eigen::MatrixXf& src) const {
    const std::string n = "graph." + std::to_string(l);
    const Eigen::MatrixXf q = lin(n + ".query", x), k = lin(n + ".key", src), v = lin(n + ".value", src);
    const int H = d.heads, hd = d.head_dim();
    Eigen::MatrixXf out = Eigen::MatrixXf::Zero(d.feature_dim, x.cols());
    for (int j = 0; j < H; ++j)  // head j: channels j, j + H, j + 2H, ... (SuperGlue's view(b, d, h, n))
      for (Eigen::Index i = 0; i < x.cols(); ++i) {
        Eigen::VectorXf logit(src.cols());
        for (Eigen::Index s = 0; s < src.cols(); ++s) {
          float dot = 0;
          for (int c = 0; c < hd; ++c) dot += q(c * H + j, i) * k(c * H + j, s);
          logit(s) = dot / std::sqrt(float(hd));
        }
        const Eigen::VectorXf p = (logit.array() - logit.maxCoeff()).exp();
        const Eigen::VectorXf prob = p / p.sum();
        for (int c = 0; c < hd; ++c) out(c * H + j, i) = v.row(c * H + j).dot(prob);
      }
    const Eigen::MatrixXf message = lin(n + ".merge", out);
    if (!d.message_mlp) return message;
    Eigen::MatrixXf cat(2 * d.feature_dim, x.cols());
    cat << x, message;  // SuperGlue's update: MLP([n || message]), BN unfolded here
    return lin(n + ".mlp.1.linear", bn(n + ".mlp.0.bn", lin(n + ".mlp.0.linear", cat)).cwiseMax(0.f));
  }
  Eigen::MatrixXf scores(const Eigen::Matrix3Xf& ka, const Eigen::MatrixXf& pa, const Eigen::Matrix3Xf& kb,
                         const Eigen::MatrixXf& pb) const {
    Eigen::MatrixXf a = encode(ka, pa), b = encode(kb, pb);
    for (int l = 0; l < d.layers; ++l) {
      const bool cross = l % 2 == 1;
      const Eigen::MatrixXf da = attention(l, a, cross ? b : a), db = attention(l, b, cross ? a : b);
      a += da, b += db;
    }
    return lin("final_projection", a).transpose() * lin("final_projection", b) / std::sqrt(float(d.feature_dim));
  }
};

struct Inputs {
  Eigen::Matrix3Xf ka, kb;
  Eigen::MatrixXf pa, pb;
};

Inputs random_inputs(const ModelDims& d, int n, int m) {
  return {random_matrix(3, n, 11) * 10, random_matrix(3, m, 12) * 10, random_matrix(d.input_dim(), n, 13),
          random_matrix(d.input_dim(), m, 14)};
}

TEST(MatcherModel, FoldedBatchNormEqualsUnfolded) {
  Linear l{random_matrix(6, 5, 1), random_matrix(6, 1, 2)};
  BatchNorm bn{random_matrix(6, 1, 3), random_matrix(6, 1, 4), random_matrix(6, 1, 5),
               random_matrix(6, 1, 6).cwiseAbs().array() + 0.1f};
  const float eps = 1e-5f;
  const Linear folded = fold_batchnorm(l, bn, eps);
  const Eigen::MatrixXf x = random_matrix(5, 9, 7);
  Eigen::MatrixXf y, direct;
  folded.apply(x, y);
  l.apply(x, direct);
  for (Eigen::Index c = 0; c < 6; ++c)
    direct.row(c) = ((direct.row(c).array() - bn.mean(c)) / std::sqrt(bn.var(c) + eps) * bn.gamma(c) + bn.beta(c)).matrix();
  EXPECT_LT((y - direct).cwiseAbs().maxCoeff(), 1e-5f);
}

TEST(MatcherModel, HeadsSplitAsSpecified) {
  // Head widths 4 (the fused kernel path), 8 and 2 (the generic paths); then 4 with the message MLP, with
  // the PointNet pillar encoder, and with both.
  struct Variant {
    int heads;
    bool message_mlp, pointnet_pillars;
  };
  for (const Variant v : {Variant{4, false, false}, {2, false, false}, {8, false, false}, {4, true, false},
                          {4, false, true}, {4, true, true}}) {
    ModelDims d = small_dims();
    d.heads = v.heads;
    d.message_mlp = v.message_mlp;
    d.pointnet_pillars = v.pointnet_pillars;
    const SafeTensors st = random_model(d, 5);
    const StickyPillarsNet net(st);
    Inputs in = random_inputs(d, 7, 9);
    in.pa.col(1).tail(2 * d.point_features).setZero();  // zero padding: a pillar of fewer points ...
    in.pb.col(2).setZero();                            // ... and an empty one
    Eigen::MatrixXf s;
    net.scores(in.ka, in.pa, in.kb, in.pb, s);
    const Eigen::MatrixXf ref = Reference{st, d}.scores(in.ka, in.pa, in.kb, in.pb);
    ASSERT_EQ(s.rows(), 7);
    ASSERT_EQ(s.cols(), 9);
    EXPECT_LT((s - ref).cwiseAbs().maxCoeff(), 1e-4f * std::max(1.f, ref.cwiseAbs().maxCoeff())) << v.heads << " heads, message MLP " << v.message_mlp
                                                                         << ", PointNet pillars " << v.pointnet_pillars;
    EXPECT_FLOAT_EQ(net.bin_score(), 1.f);
  }
}

// The fused attention head against softmax in double with the maximum subtracted, for logits within the
// bound that skips the maximum's pass (|q| |k| small) and far beyond it (up to +-2000, where exp without the
// maximum overflows), for the fused width 4 and the generic widths.
TEST(MatcherModel, AttentionHeadIsTheSoftmaxWithAndWithoutTheMaximumPass) {
  std::mt19937 rng(3);
  std::normal_distribution<float> g(0.f, 1.f);
  for (const int d : {4, 8, 3}) {
    for (const float magnitude : {0.5f, 30.f}) {
      const int n = 5, m = 37;
      std::vector<float> q(std::size_t(n * d)), kt(std::size_t(m * d)), vt(std::size_t(m * d));
      for (float& v : q) v = g(rng) * magnitude;
      for (float& v : kt) v = g(rng) * magnitude;
      for (float& v : vt) v = g(rng);
      const float scale = 1.f / std::sqrt(float(d));
      std::vector<float> out(std::size_t(n * d)), scratch(static_cast<std::size_t>(m));
      kernels::attention_head(q.data(), d, kt.data(), vt.data(), d, n, m, scale, out.data(), d, scratch.data());
      double max_logit = 0;
      for (int i = 0; i < n; ++i) {
        std::vector<double> logit(static_cast<std::size_t>(m));
        for (int j = 0; j < m; ++j) {
          double acc = 0;
          for (int c = 0; c < d; ++c) acc += double(q[std::size_t(i * d + c)]) * kt[std::size_t(c * m + j)];
          logit[std::size_t(j)] = acc * scale;
          max_logit = std::max(max_logit, std::abs(acc * scale));
        }
        const double mx = *std::max_element(logit.begin(), logit.end());
        double sum = 0;
        for (double& l : logit) sum += (l = std::exp(l - mx));
        for (int c = 0; c < d; ++c) {
          double ref = 0;
          for (int j = 0; j < m; ++j) ref += logit[std::size_t(j)] / sum * vt[std::size_t(c * m + j)];
          const float got = out[std::size_t(i * d + c)];
          ASSERT_TRUE(std::isfinite(got)) << "d " << d << ", query " << i;
          EXPECT_NEAR(got, ref, 2e-5 * std::max(1.0, std::abs(ref))) << "d " << d << ", magnitude " << magnitude;
        }
      }
      if (magnitude > 1.f) EXPECT_GT(max_logit, 500.0) << "the large case must leave the bound";
      else EXPECT_LT(max_logit, 10.0);
    }
  }
}

TEST(MatcherModel, PermutingOneScanPermutesP) {
  const ModelDims d = small_dims();
  const StickyPillarsNet net(random_model(d, 6));
  const Inputs in = random_inputs(d, 20, 25);
  std::vector<int> perm(25);
  for (int j = 0; j < 25; ++j) perm[std::size_t(j)] = (j * 11 + 4) % 25;
  Inputs p = in;
  for (int j = 0; j < 25; ++j) p.kb.col(j) = in.kb.col(perm[std::size_t(j)]), p.pb.col(j) = in.pb.col(perm[std::size_t(j)]);
  Eigen::MatrixXf s, sp_, log_p, log_pp;
  net.scores(in.ka, in.pa, in.kb, in.pb, s);
  net.scores(p.ka, p.pa, p.kb, p.pb, sp_);
  Sinkhorn sk(SinkhornConfig{});
  sk.solve(s, net.bin_score(), log_p);
  sk.solve(sp_, net.bin_score(), log_pp);
  for (int j = 0; j < 25; ++j)
    EXPECT_LT((log_pp.col(j) - log_p.col(perm[std::size_t(j)])).cwiseAbs().maxCoeff(), 1e-3f) << "column " << j;
}

// ---- the loader

void expect_error_naming(const std::string& path, const std::string& needle) {
  try {
    StickyPillarsNet::from_file(path);
    FAIL() << "loaded a broken file; expected an error naming " << needle;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

// The selector a network was trained on travels in its file: "auto" resolves to it, files without the key
// were trained on the paper's smoothness selector, and an unknown value is an error naming the key.
TEST(MatcherWeights, TheKeypointSelectorTravelsWithTheWeights) {
  const auto dir = test::temp_dir("selector");
  SafeTensors st = random_model(small_dims(), 8);
  const std::string path = (dir / "w.safetensors").string();
  write_safetensors(path, st);
  EXPECT_EQ(StickyPillarsNet::from_file(path).keypoint_selector(), "smoothness");
  EXPECT_EQ(StickyPillarsMatcher(MatcherConfig{}, path).config().keypoints.selector, "smoothness");

  st.metadata["keypoint_selector"] = "structure";
  write_safetensors(path, st);
  EXPECT_EQ(StickyPillarsNet::from_file(path).keypoint_selector(), "structure");
  EXPECT_EQ(StickyPillarsMatcher(MatcherConfig{}, path).config().keypoints.selector, "structure");
  MatcherConfig forced;
  forced.keypoints.selector = "smoothness";  // a forced selector wins (with a warning)
  EXPECT_EQ(StickyPillarsMatcher(forced, path).config().keypoints.selector, "smoothness");

  st.metadata["keypoint_selector"] = "corners";
  write_safetensors(path, st);
  expect_error_naming(path, "keypoint_selector");
  // Without weights "auto" is the paper's selector.
  EXPECT_EQ(effective_selector(KeypointConfig{}), "smoothness");
}

TEST(MatcherWeights, RoundTripAndRejections) {
  const auto dir = test::temp_dir("weights");
  const ModelDims d = small_dims();
  const SafeTensors st = random_model(d, 7);
  const std::string good = (dir / "good.safetensors").string();
  write_safetensors(good, st);
  const SafeTensors back = read_safetensors(good);
  EXPECT_EQ(back.metadata, st.metadata);
  ASSERT_EQ(back.tensors.size(), st.tensors.size());
  for (const auto& [name, t] : st.tensors) {
    EXPECT_EQ(back.tensors.at(name).shape, t.shape) << name;
    EXPECT_EQ(back.tensors.at(name).data, t.data) << name;
  }
  EXPECT_EQ(StickyPillarsNet::from_file(good).dims().feature_dim, 16);
  EXPECT_FALSE(StickyPillarsNet::from_file(good).dims().message_mlp);

  // files written before the message_mlp key load as the paper's update; a bad value is named
  SafeTensors old = st;
  old.metadata.erase("message_mlp");
  const std::string old_path = (dir / "old.safetensors").string();
  write_safetensors(old_path, old);
  EXPECT_FALSE(StickyPillarsNet::from_file(old_path).dims().message_mlp);
  old.metadata["message_mlp"] = "2";
  write_safetensors(old_path, old);
  expect_error_naming(old_path, "message_mlp");
  // the option on, without the MLP's tensors: the missing one is named
  old.metadata["message_mlp"] = "1";
  write_safetensors(old_path, old);
  expect_error_naming(old_path, "missing tensor 'graph.0.mlp.0.");

  // truncated: the last bytes of the data section are missing
  const std::string truncated = (dir / "truncated.safetensors").string();
  std::filesystem::copy_file(good, truncated);
  std::filesystem::resize_file(truncated, std::filesystem::file_size(good) - 10);
  expect_error_naming(truncated, "truncated");

  // wrong shape
  SafeTensors wrong = st;
  wrong.tensors["graph.1.key.weight"] = Tensor{{16, 8}, std::vector<float>(128, 0.f)};
  const std::string wrong_path = (dir / "wrong.safetensors").string();
  write_safetensors(wrong_path, wrong);
  expect_error_naming(wrong_path, "graph.1.key.weight");
  expect_error_naming(wrong_path, "[16, 8]");

  // missing tensor
  SafeTensors missing = st;
  missing.tensors.erase("positional_encoder.1.bn.running_var");
  const std::string missing_path = (dir / "missing.safetensors").string();
  write_safetensors(missing_path, missing);
  expect_error_naming(missing_path, "missing tensor 'positional_encoder.1.bn.running_var'");

  // an unexpected tensor and a wrong dimension in the metadata
  SafeTensors extra = st;
  extra.tensors["graph.2.query.weight"] = Tensor{{16, 16}, std::vector<float>(256, 0.f)};
  write_safetensors(missing_path, extra);
  expect_error_naming(missing_path, "graph.2.query.weight");
  SafeTensors meta = st;
  meta.metadata.erase("heads");
  write_safetensors(missing_path, meta);
  expect_error_naming(missing_path, "heads");
  meta.metadata["heads"] = "1";  // heads of 16 channels load; wider than the kernel's limit are refused
  meta.metadata["feature_dim"] = std::to_string(2 * kernels::kMaxHeadWidth);
  write_safetensors(missing_path, meta);
  expect_error_naming(missing_path, "heads of 128 channels");
  expect_error_naming((dir / "absent.safetensors").string(), "absent.safetensors");

  // a dtype other than F32 (hand-written file: our writer only writes F32)
  const std::string header = R"({"final_projection.bias":{"dtype":"F16","shape":[1],"data_offsets":[0,2]}})";
  const std::uint64_t size = header.size();
  const std::string f16 = (dir / "f16.safetensors").string();
  {
    std::ofstream out(f16, std::ios::binary);
    out.write(reinterpret_cast<const char*>(&size), 8);
    out << header << "ab";
  }
  try {
    read_safetensors(f16);
    FAIL() << "read an F16 tensor";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("final_projection.bias"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("F16"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sp
