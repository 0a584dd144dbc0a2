shadelab_add_gtest(test_bench test_statistics.cpp test_report.cpp test_bench_run.cpp schema_check.cpp)
target_link_libraries(test_bench PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(test_bench PRIVATE SHADELAB_BENCH_SCHEMA="${PROJECT_SOURCE_DIR}/docs/bench.schema.json")
