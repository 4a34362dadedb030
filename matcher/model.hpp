#pragma once
// The StickyPillars network (paper Sec. 3.1-3.3), inference only, in one place:
//
//   f'  = ReLU(BN(W_f f))                         pillar encoder, D = z * 11 -> D' (Eq. 4); with metadata
//                                                  pointnet_pillars = 1, PointNet's form instead: W_f (11 -> D')
//                                                  shared over the pillar's points, ReLU, max over its points
//   pi' = MLP_pi(pi / position_scale)              positional encoder 3 -> 32, 64, 128, 256 -> D' (Eq. 5),
//                                                  Linear + BN + ReLU except the last (bare linear)
//   n0  = pi' + f'                                 node state (Eq. 6)
//   for l = 0 .. l_max-1:                          even l: self, odd l: cross attention (Eq. 9)
//     n <- n + W_0 [head_1 || ... || head_h] + b_0 (Eq. 8, 10, 11), both graphs from the previous states
//   m   = W_m n                                    final projection (Eq. 12)
//   S   = m_K^T m_L / sqrt(D')                     scores (Eq. 13, SuperGlue's scaling)
//
// Residual update: by default the paper's direct form n + W_0[heads] (Eq. 8, 10): its layer count
// 1 + 5 + 6 * 4 + 1 = 31 linear layers is closest to the paper's "33". With metadata message_mlp = 1 it is
// SuperGlue's n + MLP([n || W_0[heads]]), 2D' -> 2D' (BN folded, ReLU) -> D' (43 linear layers), which adds
// a non-linearity between the softmaxes. models/README.md compares both options with the paper's forms.
//
// Heads (SuperGlue's split): head width d = D' / h; head j owns the interleaved channels j, j + h, j + 2h...
// of q, k, v and of W_0's input; logits are scaled by 1 / sqrt(d). At load time the rows of W_q, W_k, W_v
// and the columns of W_0 are permuted so that each head's channels are contiguous, which leaves the
// function unchanged and lets the kernel stream them.
//
// Weight file (safetensors, matcher/safetensors.hpp), PyTorch layouts (Linear weight [out, in]):
//   pillar_encoder.linear.{weight,bias}, pillar_encoder.bn.{weight,bias,running_mean,running_var}
//   positional_encoder.<i>.linear.*, positional_encoder.<i>.bn.* (i < last), positional_encoder.<last>.linear.*
//   graph.<l>.{query,key,value,merge}.{weight,bias}
//   graph.<l>.mlp.0.linear.*, graph.<l>.mlp.0.bn.*, graph.<l>.mlp.1.linear.* (only with message_mlp)
//   final_projection.{weight,bias}
//   bin_score (shape [] or [1]; the dustbin scalar, SuperGlue initialises it to 1.0)
// Metadata (strings): see ModelDims::to_metadata.
#include <Eigen/Core>
#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "matcher/linear.hpp"
#include "matcher/safetensors.hpp"

namespace sp {

struct ModelDims {
  int points_per_pillar = 128;  // z
  int point_features = 11;      // features a point (matcher/pillars.hpp)
  int feature_dim = 32;         // D'
  std::vector<int> positional_widths = {32, 64, 128, 256};  // hidden widths; the last layer outputs D'
  int layers = 6;               // l_max
  int heads = 8;                // h
  double bn_eps = 1e-5;         // PyTorch's BatchNorm default
  // Key-point coordinates (m) are divided by this before the positional MLP: 20 m brings a scan's
  // key-points to O(1) inputs. The trainer's default (training/sptrain/model.py; a test checks they agree).
  double position_scale = 20.0;
  bool message_mlp = false;     // SuperGlue's message MLP in each graph layer (absent from older files: 0)
  bool pointnet_pillars = false;  // pillar encoder over each point + max-pool (absent from older files: 0)

  int input_dim() const { return points_per_pillar * point_features; }
  int pillar_encoder_inputs() const { return pointnet_pillars ? point_features : input_dim(); }
  int head_dim() const { return feature_dim / heads; }
  std::map<std::string, std::string> to_metadata() const;
  // Throws sp::Error naming the key when one is missing, malformed or inconsistent.
  static ModelDims from_metadata(const SafeTensors& st);
};

class StickyPillarsNet {
 public:
  // Checks every tensor's name, shape and dtype against the metadata's dimensions (sp::Error on mismatch).
  explicit StickyPillarsNet(const SafeTensors& weights);
  static StickyPillarsNet from_file(const std::string& path);

  const ModelDims& dims() const { return dims_; }
  // The key-point selector the weights were trained on: metadata keypoint_selector, "smoothness" when absent
  // (every file written before the key existed was trained on it).
  const std::string& keypoint_selector() const { return keypoint_selector_; }
  float bin_score() const { return bin_score_; }
  void set_threads(int threads) { threads_ = threads; }

  // Scores S (n x m) for key-points (3 x n, 3 x m) and their pillars (D x n, D x m).
  // Reuses internal buffers: one instance must not run two calls at the same time.
  void scores(const Eigen::Matrix3Xf& kp_a, const Eigen::MatrixXf& pillars_a, const Eigen::Matrix3Xf& kp_b,
              const Eigen::MatrixXf& pillars_b, Eigen::MatrixXf& scores) const;
  // The same in two steps: a scan's initial node states (pillar and positional encoders, Eq. 4-6; D' x n),
  // then the scores from two of them. A scan in odometry is the target of one pair and the source of the
  // next: encoded once, it serves both (the same scores as scores()).
  void encode_scan(const Eigen::Matrix3Xf& kp, const Eigen::MatrixXf& pillars, Eigen::MatrixXf& state) const;
  void scores_from(const Eigen::MatrixXf& state_a, const Eigen::MatrixXf& state_b, Eigen::MatrixXf& scores) const;

 private:
  struct AttentionLayer {
    Linear query, key, value, merge;  // head-contiguous channel order (see above)
    Linear mlp_hidden, mlp_out;       // message MLP (message_mlp only): 2D' -> 2D' (BN folded) -> D'
    bool cross = false;
  };
  struct Workspace {
    Eigen::MatrixXf state, delta, q, kt, vt, heads, hidden_a, hidden_b, desc, update_in, update_hidden;
    std::vector<float> scratch;
  };

  void encode(const Eigen::Matrix3Xf& kp, const Eigen::MatrixXf& pillars, Workspace& ws) const;
  void propagate(Eigen::MatrixXf& scores) const;  // the layers and scores from ws_[0 / 1].state (Eq. 8-13)
  int graph_threads() const { return threads_ > 0 ? std::min(threads_, 2) : 2; }  // one a graph, at most
  void attention_delta(const AttentionLayer& layer, const Eigen::MatrixXf& x, const Eigen::MatrixXf& source,
                       Workspace& ws) const;

  ModelDims dims_;
  std::string keypoint_selector_ = "smoothness";
  Linear pillar_encoder_;
  std::vector<Linear> positional_;
  std::vector<AttentionLayer> layers_;
  Linear final_;
  float bin_score_ = 1.f;
  int threads_ = 0;
  mutable Workspace ws_[2];
};

// Tensor names and shapes of a model (used by the loader's checks and by the random-weight writer).
struct TensorSpec {
  std::string name;
  std::vector<std::int64_t> shape;
};
std::vector<TensorSpec> model_tensor_specs(const ModelDims& dims);

// A model with random weights and BatchNorm statistics: tests and benchmarks that must not depend on
// what the shipped weights learned.
SafeTensors random_model(const ModelDims& dims, unsigned seed);

}  // namespace sp
