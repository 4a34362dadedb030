sp_module(sp_matcher
  SOURCES keypoints.cpp keypoint_selector.cpp ground.cpp structure_keypoints.cpp pillars.cpp safetensors.cpp kernels.cpp linear.cpp model.cpp sinkhorn.cpp matches.cpp
          rigid_fit.cpp consensus.cpp stickypillars.cpp
  DEPS sp_data Eigen3::Eigen)
target_link_libraries(sp_matcher PRIVATE nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
# The shipped weights: used without flags when the file exists.
target_compile_definitions(sp_matcher PRIVATE SP_DEFAULT_WEIGHTS="${PROJECT_SOURCE_DIR}/models/stickypillars.safetensors")
# Where cmake --install puts them (the top-level install rules), tried after the source tree's file.
target_compile_definitions(sp_matcher PRIVATE
                           SP_INSTALLED_WEIGHTS="${CMAKE_INSTALL_FULL_DATADIR}/stickypillars/stickypillars.safetensors")
# The matcher's parallelism is explicit (the two scans, the two graphs: MatcherConfig::threads); Eigen's own
# OpenMP GEMM threading would ignore that setting.
target_compile_definitions(sp_matcher PRIVATE EIGEN_DONT_PARALLELIZE)
# The kernels' branch-free exp needs if-converted clamps to vectorise; we never inspect FP exception flags.
set_source_files_properties(kernels.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
# The compatibility graph's distance loop vectorises only when sqrt need not set errno (its operands are
# sums of squares); the nearest-key-point min reduction only without trapping math.
set_source_files_properties(consensus.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
add_subdirectory(analysis)
