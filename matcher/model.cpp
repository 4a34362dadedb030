#include "matcher/model.hpp"

#include <cmath>
#include <random>
#include <utility>

#include "common/error.hpp"
#include "matcher/kernels.hpp"

namespace sp {

namespace {

const char* kFormat = "stickypillars";

std::string ints_to_string(const std::vector<int>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + std::to_string(v[i]);
  return s;
}

std::string layer_name(const char* group, std::size_t i) { return std::string(group) + "." + std::to_string(i); }

// Row r of the head-contiguous order holds original channel perm[r] (head j, offset c: channel c * h + j).
std::vector<int> head_permutation(const ModelDims& d) {
  std::vector<int> perm(std::size_t(d.feature_dim));
  for (int j = 0; j < d.heads; ++j)
    for (int c = 0; c < d.head_dim(); ++c) perm[std::size_t(j * d.head_dim() + c)] = c * d.heads + j;
  return perm;
}

Linear permute_rows(const Linear& l, const std::vector<int>& perm) {
  Linear out = l;
  for (std::size_t r = 0; r < perm.size(); ++r) {
    out.W.row(long(r)) = l.W.row(perm[r]);
    out.b(long(r)) = l.b(perm[r]);
  }
  return out;
}

Linear permute_columns(const Linear& l, const std::vector<int>& perm) {
  Linear out = l;
  for (std::size_t c = 0; c < perm.size(); ++c) out.W.col(long(c)) = l.W.col(perm[c]);
  return out;
}

void relu(Eigen::MatrixXf& x) { x = x.cwiseMax(0.f); }

}  // namespace

std::map<std::string, std::string> ModelDims::to_metadata() const {
  return {{"format", kFormat},
          {"points_per_pillar", std::to_string(points_per_pillar)},
          {"point_features", std::to_string(point_features)},
          {"feature_dim", std::to_string(feature_dim)},
          {"positional_widths", ints_to_string(positional_widths)},
          {"layers", std::to_string(layers)},
          {"heads", std::to_string(heads)},
          {"bn_eps", std::to_string(bn_eps)},
          {"position_scale", std::to_string(position_scale)},
          {"message_mlp", message_mlp ? "1" : "0"},
          {"pointnet_pillars", pointnet_pillars ? "1" : "0"}};
}

ModelDims ModelDims::from_metadata(const SafeTensors& st) {
  if (st.meta("format") != kFormat)
    throw Error("weights: metadata 'format' is '" + st.meta("format") + "', expected '" + kFormat + "'");
  ModelDims d;
  d.points_per_pillar = st.meta_int("points_per_pillar");
  d.point_features = st.meta_int("point_features");
  d.feature_dim = st.meta_int("feature_dim");
  d.positional_widths = st.meta_ints("positional_widths");
  d.layers = st.meta_int("layers");
  d.heads = st.meta_int("heads");
  d.bn_eps = st.meta_double("bn_eps");
  d.position_scale = st.meta_double("position_scale");
  // Options added after the first files: absent means the paper's form.
  auto flag = [&](const char* key) {
    if (!st.metadata.count(key)) return false;
    const int v = st.meta_int(key);
    if (v != 0 && v != 1) throw Error(std::string("weights: metadata '") + key + "' must be 0 or 1, not " + std::to_string(v));
    return v == 1;
  };
  d.message_mlp = flag("message_mlp");
  d.pointnet_pillars = flag("pointnet_pillars");
  // Sanity bounds, not tunables: a hostile or corrupt header must not overflow input_dim() (an int) or
  // make the loader size absurd buffers; the paper's model is 128 points, 32 channels, 6 layers.
  constexpr int kMaxDim = 1 << 16;
  for (const auto& [key, value] : {std::pair<const char*, int>{"points_per_pillar", d.points_per_pillar},
                                   {"feature_dim", d.feature_dim}, {"layers", d.layers}, {"heads", d.heads}})
    if (value > kMaxDim) throw Error(std::string("weights: metadata '") + key + "' = " + std::to_string(value) +
                                     " is beyond " + std::to_string(kMaxDim));
  for (int w : d.positional_widths)
    if (w > kMaxDim) throw Error("weights: metadata 'positional_widths' holds " + std::to_string(w) + ", beyond " +
                                 std::to_string(kMaxDim));
  if (d.points_per_pillar < 1 || d.feature_dim < 1 || d.layers < 0 || d.heads < 1 || d.feature_dim % d.heads != 0)
    throw Error("weights: inconsistent dimensions (points_per_pillar >= 1, feature_dim >= 1 divisible by heads)");
  if (d.point_features != 11) throw Error("weights: point_features must be 11 (the paper's pillar features)");
  if (d.pointnet_pillars && d.feature_dim > kernels::kLinearMaxRows)
    throw Error("weights: a PointNet pillar encoder of " + std::to_string(d.feature_dim) + " channels (at most " +
                std::to_string(kernels::kLinearMaxRows) + ")");
  if (d.head_dim() > kernels::kMaxHeadWidth)
    throw Error("weights: heads of " + std::to_string(d.head_dim()) + " channels (feature_dim / heads; at most " +
                std::to_string(kernels::kMaxHeadWidth) + ")");
  if (d.position_scale <= 0 || d.bn_eps < 0) throw Error("weights: position_scale must be > 0 and bn_eps >= 0");
  for (int w : d.positional_widths)
    if (w < 1) throw Error("weights: positional_widths must be positive");
  return d;
}

std::vector<TensorSpec> model_tensor_specs(const ModelDims& d) {
  std::vector<TensorSpec> s;
  const std::int64_t F = d.feature_dim;
  auto linear = [&](const std::string& name, std::int64_t out, std::int64_t in) {
    s.push_back({name + ".weight", {out, in}});
    s.push_back({name + ".bias", {out}});
  };
  auto bn = [&](const std::string& name, std::int64_t ch) {
    for (const char* p : {".weight", ".bias", ".running_mean", ".running_var"}) s.push_back({name + p, {ch}});
  };
  linear("pillar_encoder.linear", F, d.pillar_encoder_inputs());
  bn("pillar_encoder.bn", F);
  std::int64_t in = 3;
  for (std::size_t i = 0; i <= d.positional_widths.size(); ++i) {
    const std::int64_t out = i < d.positional_widths.size() ? d.positional_widths[i] : F;
    linear(layer_name("positional_encoder", i) + ".linear", out, in);
    if (i < d.positional_widths.size()) bn(layer_name("positional_encoder", i) + ".bn", out);
    in = out;
  }
  for (int l = 0; l < d.layers; ++l) {
    const std::string name = layer_name("graph", std::size_t(l));
    for (const char* p : {".query", ".key", ".value", ".merge"}) linear(name + p, F, F);
    if (d.message_mlp) {
      linear(name + ".mlp.0.linear", 2 * F, 2 * F);
      bn(name + ".mlp.0.bn", 2 * F);
      linear(name + ".mlp.1.linear", F, 2 * F);
    }
  }
  linear("final_projection", F, F);
  s.push_back({"bin_score", {}});
  return s;
}

SafeTensors random_model(const ModelDims& dims, unsigned seed) {
  SafeTensors st;
  st.metadata = dims.to_metadata();
  std::mt19937 rng(seed);
  for (const TensorSpec& spec : model_tensor_specs(dims)) {
    Tensor t;
    t.shape = spec.shape;
    t.data.resize(std::size_t(t.numel()));
    const std::string& n = spec.name;
    auto ends = [&](const std::string& suffix) {
      return n.size() >= suffix.size() && n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0;
    };
    // PyTorch-like scales: weights U(-1/sqrt(in), 1/sqrt(in)); BN statistics around their neutral values.
    const bool is_bn = n.find(".bn.") != std::string::npos;
    float lo = -0.1f, hi = 0.1f;
    if (n == "bin_score") lo = hi = 1.f;
    else if (is_bn && ends(".weight")) lo = 0.5f, hi = 1.5f;
    else if (is_bn && ends(".running_var")) lo = 0.5f, hi = 2.f;
    else if (ends(".weight") && spec.shape.size() == 2) hi = 1.f / std::sqrt(float(spec.shape[1])), lo = -hi;
    std::uniform_real_distribution<float> u(lo, hi);
    for (float& v : t.data) v = lo == hi ? lo : u(rng);
    st.tensors.emplace(n, std::move(t));
  }
  return st;
}

StickyPillarsNet::StickyPillarsNet(const SafeTensors& weights) : dims_(ModelDims::from_metadata(weights)) {
  if (weights.metadata.count("keypoint_selector")) {
    keypoint_selector_ = weights.meta("keypoint_selector");
    if (keypoint_selector_ != "smoothness" && keypoint_selector_ != "structure")
      throw Error("weights: metadata 'keypoint_selector' is '" + keypoint_selector_ + "' (expected smoothness or structure)");
  }
  WeightReader r(weights);
  const int F = dims_.feature_dim;
  const float eps = float(dims_.bn_eps);
  pillar_encoder_ = r.linear_bn("pillar_encoder", F, dims_.pillar_encoder_inputs(), eps);
  int in = 3;
  for (std::size_t i = 0; i <= dims_.positional_widths.size(); ++i) {
    const bool last = i == dims_.positional_widths.size();
    const int out = last ? F : dims_.positional_widths[i];
    const std::string name = layer_name("positional_encoder", i);
    positional_.push_back(last ? r.linear(name + ".linear", out, in) : r.linear_bn(name, out, in, eps));
    in = out;
  }
  const std::vector<int> perm = head_permutation(dims_);
  for (int l = 0; l < dims_.layers; ++l) {
    const std::string name = layer_name("graph", std::size_t(l));
    AttentionLayer layer;
    layer.query = permute_rows(r.linear(name + ".query", F, F), perm);
    layer.key = permute_rows(r.linear(name + ".key", F, F), perm);
    layer.value = permute_rows(r.linear(name + ".value", F, F), perm);
    layer.merge = permute_columns(r.linear(name + ".merge", F, F), perm);
    if (dims_.message_mlp) {  // its input is [n || message] in the file's channel order: not permuted
      layer.mlp_hidden = r.linear_bn(name + ".mlp.0", 2 * F, 2 * F, eps);
      layer.mlp_out = r.linear(name + ".mlp.1.linear", F, 2 * F);
    }
    layer.cross = l % 2 == 1;  // Eq. 9: even layers self, odd layers cross
    layers_.push_back(std::move(layer));
  }
  final_ = r.linear("final_projection", F, F);
  const auto it = weights.tensors.find("bin_score");
  const bool one_value = it != weights.tensors.end() && it->second.data.size() == 1 && it->second.shape.size() <= 1;
  bin_score_ = r.tensor("bin_score", one_value ? it->second.shape : std::vector<std::int64_t>{}).data[0];
  r.check_all_used();
}

StickyPillarsNet StickyPillarsNet::from_file(const std::string& path) { return StickyPillarsNet(read_safetensors(path)); }

void StickyPillarsNet::encode(const Eigen::Matrix3Xf& kp, const Eigen::MatrixXf& pillars, Workspace& ws) const {
  if (pillars.rows() != dims_.input_dim() || pillars.cols() != kp.cols())
    throw Error("StickyPillarsNet: pillars are " + std::to_string(pillars.rows()) + " x " + std::to_string(pillars.cols()) +
                ", the model needs " + std::to_string(dims_.input_dim()) + " x " + std::to_string(kp.cols()));
  if (dims_.pointnet_pillars) {
    // Each pillar column holds z points of 11 features, one after the other: as 11 x (z n) one column a point.
    // The linear layer, ReLU and max over the pillar's points in one (the max starts at 0); zero padding is
    // no point and is not encoded. As one 32 x (z n) matrix product it was a tenth of a frame.
    ws.state.resize(dims_.feature_dim, kp.cols());
    kernels::pillar_max(pillar_encoder_.W.data(), int(pillar_encoder_.W.rows()), dims_.point_features,
                        pillar_encoder_.b.data(), pillars.data(), dims_.points_per_pillar, int(kp.cols()),
                        ws.state.data());
  } else {
    pillar_encoder_.apply(pillars, ws.state);  // Eq. 4 (BN folded)
    relu(ws.state);
  }
  ws.hidden_a = kp / float(dims_.position_scale);  // Eq. 5
  for (std::size_t i = 0; i < positional_.size(); ++i) {
    positional_[i].apply(ws.hidden_a, ws.hidden_b);
    if (i + 1 < positional_.size()) relu(ws.hidden_b);
    ws.hidden_a.swap(ws.hidden_b);
  }
  ws.state += ws.hidden_a;  // Eq. 6
}

void StickyPillarsNet::attention_delta(const AttentionLayer& layer, const Eigen::MatrixXf& x,
                                       const Eigen::MatrixXf& source, Workspace& ws) const {
  const int F = dims_.feature_dim, d = dims_.head_dim();
  const int n = int(x.cols()), m = int(source.cols());
  layer.query.apply(x, ws.q);  // F x n: a query's channels contiguous
  // Keys and values transposed (m x F): each channel's m values contiguous for the kernel.
  ws.kt.noalias() = source.transpose() * layer.key.W.transpose();
  ws.kt.rowwise() += layer.key.b.transpose();
  ws.vt.noalias() = source.transpose() * layer.value.W.transpose();
  ws.vt.rowwise() += layer.value.b.transpose();
  ws.heads.resize(F, n);
  ws.scratch.resize(std::size_t(m));
  const float scale = 1.f / std::sqrt(float(d));  // per-head dimension (SuperGlue)
  for (int h = 0; h < dims_.heads; ++h)
    kernels::attention_head(ws.q.data() + h * d, F, ws.kt.data() + std::ptrdiff_t(h) * d * m,
                            ws.vt.data() + std::ptrdiff_t(h) * d * m, d, n, m, scale, ws.heads.data() + h * d, F,
                            ws.scratch.data());
  layer.merge.apply(ws.heads, ws.delta);  // W_0 [head_1 || ... || head_h] (Eq. 10)
  if (!dims_.message_mlp) return;
  ws.update_in.resize(2 * F, n);  // SuperGlue's update: MLP([n || message])
  ws.update_in.topRows(F) = x;
  ws.update_in.bottomRows(F) = ws.delta;
  layer.mlp_hidden.apply(ws.update_in, ws.update_hidden);
  relu(ws.update_hidden);
  layer.mlp_out.apply(ws.update_hidden, ws.delta);
}

void StickyPillarsNet::scores(const Eigen::Matrix3Xf& kp_a, const Eigen::MatrixXf& pillars_a,
                              const Eigen::Matrix3Xf& kp_b, const Eigen::MatrixXf& pillars_b,
                              Eigen::MatrixXf& scores) const {
  const Eigen::Matrix3Xf* kp[2] = {&kp_a, &kp_b};
  const Eigen::MatrixXf* pillars[2] = {&pillars_a, &pillars_b};
  const int threads = graph_threads();
  // The two graphs are independent within a step: one thread each when two are allowed.
#pragma omp parallel for num_threads(threads) schedule(static, 1)
  for (int g = 0; g < 2; ++g) encode(*kp[g], *pillars[g], ws_[g]);
  propagate(scores);
}

void StickyPillarsNet::encode_scan(const Eigen::Matrix3Xf& kp, const Eigen::MatrixXf& pillars,
                                   Eigen::MatrixXf& state) const {
  encode(kp, pillars, ws_[1]);
  state = ws_[1].state;
}

void StickyPillarsNet::scores_from(const Eigen::MatrixXf& state_a, const Eigen::MatrixXf& state_b,
                                   Eigen::MatrixXf& scores) const {
  if (state_a.rows() != dims_.feature_dim || state_b.rows() != dims_.feature_dim)
    throw Error("StickyPillarsNet: encoded states of " + std::to_string(state_a.rows()) + " and " +
                std::to_string(state_b.rows()) + " channels, the model has " + std::to_string(dims_.feature_dim));
  ws_[0].state = state_a;
  ws_[1].state = state_b;
  propagate(scores);
}

void StickyPillarsNet::propagate(Eigen::MatrixXf& scores) const {
  const int threads = graph_threads();
  for (const AttentionLayer& layer : layers_) {
    // Both deltas from the previous states, then both updates (Eq. 8).
#pragma omp parallel for num_threads(threads) schedule(static, 1)
    for (int g = 0; g < 2; ++g) attention_delta(layer, ws_[g].state, ws_[layer.cross ? 1 - g : g].state, ws_[g]);
    for (int g = 0; g < 2; ++g) ws_[g].state += ws_[g].delta;
  }
#pragma omp parallel for num_threads(threads) schedule(static, 1)
  for (int g = 0; g < 2; ++g) final_.apply(ws_[g].state, ws_[g].desc);  // Eq. 12
  scores.noalias() = ws_[0].desc.transpose() * ws_[1].desc;  // Eq. 13
  scores /= std::sqrt(float(dims_.feature_dim));
}

}  // namespace sp
