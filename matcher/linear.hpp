#pragma once
// Shared linear layers (SuperGlue's 1x1 convolutions) with BatchNorm folded in at load time.
#include <Eigen/Core>
#include <cstdint>
#include <set>
#include <string>

#include "matcher/safetensors.hpp"

namespace sp {

struct Linear {
  Eigen::MatrixXf W;  // out x in
  Eigen::VectorXf b;  // out
  int out() const { return int(W.rows()); }
  int in() const { return int(W.cols()); }
  // Y = W X + b, one column a node; Y is resized only when its shape changes.
  void apply(const Eigen::MatrixXf& X, Eigen::MatrixXf& Y) const;
};

struct BatchNorm {
  Eigen::VectorXf gamma, beta, mean, var;
};

// Inference BatchNorm after a linear layer is an affine map per channel:
//   s = gamma / sqrt(var + eps);  W' = diag(s) W;  b' = s (b - mean) + beta.
Linear fold_batchnorm(const Linear& layer, const BatchNorm& bn, float eps);

// Reads the tensors of one model, remembering which names were used so that the caller can reject files
// holding tensors no layer asked for (a model of other dimensions, a typo in the exporter).
class WeightReader {
 public:
  explicit WeightReader(const SafeTensors& st) : st_(st) {}
  // PyTorch nn.Linear layout: "<name>.weight" [out, in] row-major, "<name>.bias" [out].
  Linear linear(const std::string& name, int out, int in);
  // nn.BatchNorm1d: "<name>.weight", ".bias", ".running_mean", ".running_var", each [channels].
  BatchNorm batchnorm(const std::string& name, int channels);
  // "<name>.linear" followed by "<name>.bn", folded.
  Linear linear_bn(const std::string& name, int out, int in, float eps);
  const Tensor& tensor(const std::string& name, const std::vector<std::int64_t>& shape);
  // Throws sp::Error listing tensors of the file that were never read.
  void check_all_used() const;

 private:
  Eigen::VectorXf vector(const std::string& name, int size);
  const SafeTensors& st_;
  std::set<std::string> used_;
};

}  // namespace sp
