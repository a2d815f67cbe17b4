# Benchmarks live apart from tests (never timed assertions); see docs/performance.md.
add_executable(dst_benchmarks step_bench.cpp)
target_link_libraries(dst_benchmarks PRIVATE dst_engine benchmark::benchmark)
