#pragma once
// The layout of sp_odom's config file (configs/aloam.yaml, configs/stickypillars.yaml): where the data
// comes from, then the pipeline's keys at the top level. Shared with the test that checks the shipped files
// against the built-in defaults.
#include "pipeline/odometry_pipeline.hpp"
#include "data/dataset_root.hpp"

namespace sp {

struct OdomConfig {
  DatasetSourceConfig dataset;  // where the data comes from (data/dataset_root.hpp)
  PipelineConfig pipeline;

  template <class V>
  void visit(V& v) {
    v.section("dataset", dataset);
    pipeline.visit(v);  // the pipeline's keys at the top level of configs/aloam.yaml
  }
};

}  // namespace sp
