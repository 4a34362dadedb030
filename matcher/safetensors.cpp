#include "matcher/safetensors.hpp"

#include <bit>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/error.hpp"

namespace sp {

static_assert(std::endian::native == std::endian::little, "safetensors is little-endian; add byte swapping");

namespace {

constexpr std::uint64_t kMaxHeaderBytes = 100'000'000;  // the format's own limit


}  // namespace

std::int64_t Tensor::numel() const {
  std::int64_t n = 1;
  for (auto d : shape) n *= d;
  return n;
}

std::string shape_string(const std::vector<std::int64_t>& shape) {
  std::string s = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

const Tensor& SafeTensors::get(const std::string& name, const std::vector<std::int64_t>& shape) const {
  auto it = tensors.find(name);
  if (it == tensors.end()) throw Error("weights: missing tensor '" + name + "' (expected shape " + shape_string(shape) + ")");
  if (it->second.shape != shape)
    throw Error("weights: tensor '" + name + "' has shape " + shape_string(it->second.shape) + ", expected " +
                shape_string(shape));
  return it->second;
}

const std::string& SafeTensors::meta(const std::string& key) const {
  auto it = metadata.find(key);
  if (it == metadata.end()) throw Error("weights: missing metadata key '" + key + "'");
  return it->second;
}

int SafeTensors::meta_int(const std::string& key) const {
  const std::string& s = meta(key);
  std::size_t used = 0;
  int v = 0;
  try { v = std::stoi(s, &used); } catch (const std::exception&) { used = 0; }
  if (used != s.size() || s.empty()) throw Error("weights: metadata '" + key + "' = '" + s + "' is not an integer");
  return v;
}

double SafeTensors::meta_double(const std::string& key) const {
  const std::string& s = meta(key);
  std::size_t used = 0;
  double v = 0;
  try { v = std::stod(s, &used); } catch (const std::exception&) { used = 0; }
  if (used != s.size() || s.empty()) throw Error("weights: metadata '" + key + "' = '" + s + "' is not a number");
  return v;
}

std::vector<int> SafeTensors::meta_ints(const std::string& key) const {
  std::vector<int> out;
  std::stringstream ss(meta(key));
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    int v = 0;
    try { v = std::stoi(item, &used); } catch (const std::exception&) { used = 0; }
    if (used != item.size() || item.empty())
      throw Error("weights: metadata '" + key + "' = '" + meta(key) + "' is not a comma-separated integer list");
    out.push_back(v);
  }
  return out;
}

SafeTensors read_safetensors(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw Error("weights: cannot open '" + path + "'");
  const std::uint64_t file_size = std::uint64_t(in.tellg());
  in.seekg(0);
  const std::string where = "weights '" + path + "': ";
  std::uint64_t header_size = 0;
  if (file_size < 8 || !in.read(reinterpret_cast<char*>(&header_size), 8))
    throw Error(where + "truncated file (" + std::to_string(file_size) + " bytes, no header length)");
  if (header_size > kMaxHeaderBytes || 8 + header_size > file_size)
    throw Error(where + "truncated file: header of " + std::to_string(header_size) + " bytes, file has " +
                std::to_string(file_size));
  std::string header(header_size, '\0');
  in.read(header.data(), long(header_size));
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(header);
  } catch (const std::exception& e) {
    throw Error(where + "header is not valid JSON: " + e.what());
  }
  if (!j.is_object()) throw Error(where + "header is not a JSON object");
  const std::uint64_t data_size = file_size - 8 - header_size;
  SafeTensors st;
  for (auto& [name, info] : j.items()) {
    if (name == "__metadata__") {
      if (!info.is_object()) throw Error(where + "__metadata__ is not a JSON object");
      for (auto& [k, v] : info.items()) {
        if (!v.is_string()) throw Error(where + "metadata '" + k + "' is not a string");
        st.metadata[k] = v.get<std::string>();
      }
      continue;
    }
    const std::string tw = where + "tensor '" + name + "': ";
    if (!info.is_object() || !info.contains("dtype") || !info.contains("shape") || !info.contains("data_offsets"))
      throw Error(tw + "needs dtype, shape and data_offsets");
    if (!info["dtype"].is_string()) throw Error(tw + "dtype is not a string");
    const std::string dtype = info["dtype"].get<std::string>();
    if (dtype != "F32") throw Error(tw + "dtype " + dtype + " is not supported (F32 only)");
    Tensor t;
    if (!info["shape"].is_array()) throw Error(tw + "shape is not a list");
    for (auto& d : info["shape"]) {
      if (!d.is_number_integer() || d.get<std::int64_t>() < 0) throw Error(tw + "bad shape");
      t.shape.push_back(d.get<std::int64_t>());
    }
    const auto& off = info["data_offsets"];
    if (!off.is_array() || off.size() != 2 || !off[0].is_number_unsigned() || !off[1].is_number_unsigned())
      throw Error(tw + "data_offsets must be [begin, end], non-negative integers");
    const std::uint64_t begin = off[0].get<std::uint64_t>(), end = off[1].get<std::uint64_t>();
    if (end < begin) throw Error(tw + "data_offsets end before begin");
    if (end > data_size)
      throw Error(tw + "truncated file: data ends at byte " + std::to_string(end) + " of the data section, which has " +
                  std::to_string(data_size));
    // A hostile header can claim a shape whose element count overflows (numel() would be undefined, and a
    // wrapped byte count could match the offsets): no tensor can hold more floats than the data section.
    std::uint64_t elements = 1;
    for (const std::int64_t d : t.shape) {
      if (d != 0 && elements > data_size / sizeof(float) / std::uint64_t(d))
        throw Error(tw + "shape " + shape_string(t.shape) + " is larger than the file's data section (" +
                    std::to_string(data_size) + " bytes)");
      elements *= std::uint64_t(d);
    }
    if (end - begin != std::uint64_t(t.numel()) * sizeof(float))
      throw Error(tw + "shape " + shape_string(t.shape) + " needs " + std::to_string(t.numel() * 4) + " bytes, has " +
                  std::to_string(end - begin));
    t.data.resize(std::size_t(t.numel()));
    in.seekg(long(8 + header_size + begin));
    if (!in.read(reinterpret_cast<char*>(t.data.data()), long(end - begin))) throw Error(tw + "read failed (truncated file)");
    st.tensors.emplace(name, std::move(t));
  }
  return st;
}

void write_safetensors(const std::string& path, const SafeTensors& st) {
  nlohmann::json j = nlohmann::json::object();
  if (!st.metadata.empty()) j["__metadata__"] = st.metadata;
  std::uint64_t offset = 0;
  for (const auto& [name, t] : st.tensors) {
    if (std::int64_t(t.data.size()) != t.numel())
      throw Error("write_safetensors: tensor '" + name + "' has " + std::to_string(t.data.size()) +
                  " values for shape " + shape_string(t.shape));
    const std::uint64_t bytes = t.data.size() * sizeof(float);
    j[name] = {{"dtype", "F32"}, {"shape", t.shape}, {"data_offsets", {offset, offset + bytes}}};
    offset += bytes;
  }
  std::string header = j.dump();
  header.append((8 - header.size() % 8) % 8, ' ');  // the format pads the header to 8 bytes with spaces
  std::ofstream out(path, std::ios::binary);
  if (!out) throw Error("write_safetensors: cannot write '" + path + "'");
  const std::uint64_t header_size = header.size();
  out.write(reinterpret_cast<const char*>(&header_size), 8);
  out.write(header.data(), long(header.size()));
  for (const auto& [name, t] : st.tensors)
    out.write(reinterpret_cast<const char*>(t.data.data()), long(t.data.size() * sizeof(float)));
  if (!out) throw Error("write_safetensors: write failed for '" + path + "'");
}

}  // namespace sp
