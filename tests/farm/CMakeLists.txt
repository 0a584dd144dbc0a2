# farm slurm: the scripts it writes and its usage errors (no Slurm needed), and the real thing on a
# single-node cluster started by slurm_cluster.sh (skipped unless root with slurm-wlm and munge).
shadelab_add_gtest(test_farm LABEL farm test_farm_script.cpp test_farm_slurm.cpp)
target_compile_definitions(test_farm PRIVATE SHADELAB_SLURM_CLUSTER="${CMAKE_CURRENT_SOURCE_DIR}/slurm_cluster.sh"
  SHADELAB_FARM_BUILD_DIR="${CMAKE_CURRENT_BINARY_DIR}")
