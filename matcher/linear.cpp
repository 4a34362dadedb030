#include "matcher/linear.hpp"

#include "common/error.hpp"
#include "matcher/kernels.hpp"

namespace sp {

void Linear::apply(const Eigen::MatrixXf& X, Eigen::MatrixXf& Y) const {
  if (X.rows() != W.cols()) throw Error("Linear: input has " + std::to_string(X.rows()) + " rows, the layer takes " +
                                        std::to_string(W.cols()));
  Y.resize(W.rows(), X.cols());
  if (W.rows() <= kernels::kLinearMaxRows) {
    kernels::linear(W.data(), int(W.rows()), int(W.cols()), b.data(), X.data(), int(X.cols()), Y.data());
  } else {
    Y.noalias() = W * X;
    Y.colwise() += b;
  }
}

Linear fold_batchnorm(const Linear& layer, const BatchNorm& bn, float eps) {
  const Eigen::VectorXf s = (bn.gamma.array() / (bn.var.array() + eps).sqrt()).matrix();
  Linear out;
  out.W = s.asDiagonal() * layer.W;
  out.b = (s.array() * (layer.b - bn.mean).array() + bn.beta.array()).matrix();
  return out;
}

const Tensor& WeightReader::tensor(const std::string& name, const std::vector<std::int64_t>& shape) {
  const Tensor& t = st_.get(name, shape);
  used_.insert(name);
  return t;
}

Eigen::VectorXf WeightReader::vector(const std::string& name, int size) {
  const Tensor& t = tensor(name, {size});
  return Eigen::Map<const Eigen::VectorXf>(t.data.data(), size);
}

Linear WeightReader::linear(const std::string& name, int out, int in) {
  const Tensor& w = tensor(name + ".weight", {out, in});
  Linear l;
  l.W = Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(w.data.data(), out, in);
  l.b = vector(name + ".bias", out);
  return l;
}

BatchNorm WeightReader::batchnorm(const std::string& name, int channels) {
  BatchNorm bn;
  bn.gamma = vector(name + ".weight", channels);
  bn.beta = vector(name + ".bias", channels);
  bn.mean = vector(name + ".running_mean", channels);
  bn.var = vector(name + ".running_var", channels);
  if ((bn.var.array() < 0).any()) throw Error("weights: tensor '" + name + ".running_var' has negative entries");
  return bn;
}

Linear WeightReader::linear_bn(const std::string& name, int out, int in, float eps) {
  return fold_batchnorm(linear(name + ".linear", out, in), batchnorm(name + ".bn", out), eps);
}

void WeightReader::check_all_used() const {
  std::string unknown;
  for (const auto& [name, t] : st_.tensors)
    if (!used_.count(name)) unknown += (unknown.empty() ? "" : ", ") + name;
  if (!unknown.empty()) throw Error("weights: unexpected tensor(s) for this model's dimensions: " + unknown);
}

}  // namespace sp
