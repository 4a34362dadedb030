# Around the matcher, not in it: the ground-truth labels of training and the benchmarks, and the match
# picture of sp_match --svg.
sp_module(sp_matcher_analysis
  SOURCES ground_truth.cpp match_svg.cpp
  DEPS sp_matcher)

