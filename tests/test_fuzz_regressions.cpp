// Inputs found while fuzzing the parsers of outside data (tests/fuzz/) that once
// caused undefined behaviour or a silently wrong result, kept as regression tests: each must now be a clear
// sp::Error naming what is wrong, or a correct result.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>

#include "common/error.hpp"
#include "matcher/model.hpp"
#include "matcher/safetensors.hpp"
#include "odometry/voxel_filter.hpp"
#include "test_helpers.hpp"

namespace sp {
namespace {

// A safetensors file of just `header` (JSON) and `data_bytes` zero bytes.
std::string write_raw(const std::filesystem::path& dir, const std::string& name, const std::string& header,
                      std::size_t data_bytes = 0) {
  const std::string path = (dir / name).string();
  std::ofstream out(path, std::ios::binary);
  const std::uint64_t n = header.size();
  out.write(reinterpret_cast<const char*>(&n), 8);
  out << header << std::string(data_bytes, '\0');
  return path;
}

std::string error_of(const std::string& path) {
  try {
    StickyPillarsNet net(read_safetensors(path));
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(FuzzRegressions, ShapeWhoseElementCountOverflowsIsRejected) {
  const auto dir = test::temp_dir("w");
  // 2^32 x 2^32 x 4 elements overflowed int64 in Tensor::numel (UBSan: signed integer overflow).
  std::string msg = error_of(write_raw(dir, "a.safetensors",
      R"({"t":{"dtype":"F32","shape":[4294967296,4294967296,4],"data_offsets":[0,0]}})"));
  EXPECT_NE(msg.find("tensor 't'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("larger than the file's data section"), std::string::npos) << msg;
  // 2^62 floats are 2^64 bytes, which wrapped to 0 and matched the offsets [0, 0]: the header was accepted
  // and the loader asked for 2^62 floats.
  msg = error_of(write_raw(dir, "b.safetensors", R"({"t":{"dtype":"F32","shape":[4611686018427387904],"data_offsets":[0,0]}})"));
  EXPECT_NE(msg.find("larger than the file's data section"), std::string::npos) << msg;
  // A shape that fits the data is still read (2 x 3 floats = 24 bytes).
  const SafeTensors ok = read_safetensors(
      write_raw(dir, "c.safetensors", R"({"t":{"dtype":"F32","shape":[2,3],"data_offsets":[0,24]}})", 24));
  EXPECT_EQ(ok.tensors.at("t").numel(), 6);
}

TEST(FuzzRegressions, MalformedHeaderFieldsNameTheTensor) {
  const auto dir = test::temp_dir("h");
  // These were nlohmann type errors ("type must be string, but is number") that named nothing.
  const std::pair<const char*, const char*> cases[] = {
      {R"({"t":{"dtype":7,"shape":[1],"data_offsets":[0,4]}})", "dtype is not a string"},
      {R"({"t":{"dtype":"F32","shape":5,"data_offsets":[0,4]}})", "shape is not a list"},
      {R"({"t":{"dtype":"F32","shape":[1],"data_offsets":[-4,4]}})", "non-negative integers"},
      {R"({"t":{"dtype":"F32","shape":[1],"data_offsets":["0","4"]}})", "non-negative integers"},
  };
  int k = 0;
  for (const auto& [header, expected] : cases) {
    const std::string msg = error_of(write_raw(dir, std::to_string(k++) + ".safetensors", header, 4));
    EXPECT_NE(msg.find("tensor 't'"), std::string::npos) << header << ": " << msg;
    EXPECT_NE(msg.find(expected), std::string::npos) << header << ": " << msg;
  }
  const std::string msg = error_of(write_raw(dir, "m.safetensors", R"({"__metadata__":[1,2]})"));
  EXPECT_NE(msg.find("__metadata__ is not a JSON object"), std::string::npos) << msg;
}

TEST(FuzzRegressions, HugeMetadataDimensionsAreRejectedByName) {
  // points_per_pillar 10^9 overflowed input_dim() = points_per_pillar * 11 (an int).
  for (const char* key : {"points_per_pillar", "feature_dim", "layers", "heads"}) {
    SafeTensors st = random_model(ModelDims{}, 1);
    st.metadata[key] = "1000000000";
    try {
      StickyPillarsNet net(st);
      ADD_FAILURE() << key << " = 10^9 was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
  SafeTensors st = random_model(ModelDims{}, 1);
  st.metadata["positional_widths"] = "32,64,1000000000,256";
  EXPECT_THROW(StickyPillarsNet net(st), Error);
}

TEST(FuzzRegressions, VoxelFilterSaturatesAbsurdCoordinates) {
  // Finite but absurd points (1e30 m, the largest float) overflowed the voxel key's integer conversion
  // (undefined behaviour) and could wrap into the voxel of a real point, averaging 1e30 into it.
  PointCloud cloud = {{1.0f, 2.0f, 0.5f, 0.1f}, {1.05f, 2.05f, 0.55f, 0.3f}};
  const float big = std::numeric_limits<float>::max();
  cloud.push_back({1e30f, 2.0f, 0.5f, 0.f});
  cloud.push_back({-big, -big, big, 0.f});
  const PointCloud out = voxel_downsample(cloud, 0.2);
  ASSERT_EQ(out.size(), 3u);  // the two near points share a voxel; each absurd point keeps its own
  bool found_near = false;
  for (const auto& p : out)
    if (std::abs(p.x - 1.025f) < 1e-5f && std::abs(p.y - 2.025f) < 1e-5f) found_near = true;
  EXPECT_TRUE(found_near) << "the real voxel was mixed with an absurd point";
}

}  // namespace
}  // namespace sp
