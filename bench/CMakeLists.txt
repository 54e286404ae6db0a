# Google Benchmark programs; results are recorded in bench/RESULTS.md.
add_executable(bench_pb bench_pb.cpp)
# The library's own CVODE, plus ARKODE for the integrator comparison (bench only).
target_link_libraries(bench_pb PRIVATE claydem_pb benchmark::benchmark SUNDIALS::cvode_shared
                                       SUNDIALS::nvecserial_shared SUNDIALS::arkode_shared)
set_target_properties(bench_pb PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
