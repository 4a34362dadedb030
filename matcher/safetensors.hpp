#pragma once
// safetensors (https://huggingface.co/docs/safetensors): an 8-byte little-endian header length, a JSON
// header {name: {dtype, shape, data_offsets: [begin, end)}, "__metadata__": {string: string}}, then the
// raw little-endian tensor bytes. PyTorch writes it (safetensors.torch.save_file); we read it without a
// deep-learning runtime. Only float32 ("F32") tensors are supported: anything else is an error naming it.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace sp {

struct Tensor {
  std::vector<std::int64_t> shape;
  std::vector<float> data;  // row-major (C order), as PyTorch stores it
  std::int64_t numel() const;
};

struct SafeTensors {
  std::map<std::string, Tensor> tensors;
  std::map<std::string, std::string> metadata;

  // Throws sp::Error naming the tensor when it is missing or its shape differs from `shape`.
  const Tensor& get(const std::string& name, const std::vector<std::int64_t>& shape) const;
  // Throws sp::Error naming the key when it is missing (or, for the numeric forms, not a number).
  const std::string& meta(const std::string& key) const;
  int meta_int(const std::string& key) const;
  double meta_double(const std::string& key) const;
  std::vector<int> meta_ints(const std::string& key) const;  // "32,64,128"
};

// Throws sp::Error naming the file and what is wrong (truncated, bad header, offsets out of range,
// unsupported dtype, shape / byte-size mismatch).
SafeTensors read_safetensors(const std::string& path);
void write_safetensors(const std::string& path, const SafeTensors& st);

std::string shape_string(const std::vector<std::int64_t>& shape);

}  // namespace sp
