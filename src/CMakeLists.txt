# src/core: what every module shares: the error types (bad input: exit 2; a solver failure:
# exit 3).
add_library(claydem_core INTERFACE)
target_include_directories(claydem_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

# src/pb: the Poisson-Boltzmann module. It knows nothing of the DEM.
add_library(claydem_pb
  pb/electrolyte.cpp
  pb/surface.cpp
  pb/van_der_waals.cpp
  pb/cvode_integrator.cpp
  pb/plate_pair.cpp
  pb/zz_exact.cpp
  pb/semi_empirical.cpp
  pb/pressure_law.cpp
  pb/fit_check.cpp
  pb/delaunay.cpp
  pb/finite_pair.cpp
)
target_include_directories(claydem_pb PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(claydem_pb
  PUBLIC claydem_core fmt::fmt OpenMP::OpenMP_CXX
  PRIVATE Eigen3::Eigen SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunnonlinsolfixedpoint_shared GSL::gsl PkgConfig::MUPARSER)

# src/io: CSV reading and atomic result files.
add_library(claydem_io io/csv.cpp io/atomic_file.cpp io/hdf5.cpp io/python.cpp)
target_include_directories(claydem_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(claydem_io PUBLIC claydem_core fmt::fmt PRIVATE PkgConfig::HDF5)

# src/dem: the discrete-element model. It sees the double layer only through pair laws.
add_library(claydem_dem
  dem/geometry.cpp
  dem/platelets.cpp
  dem/contact.cpp
  dem/cell.cpp
  dem/neighbor.cpp
  dem/world.cpp
  dem/generation.cpp
  dem/scenes.cpp
  dem/output.cpp
  dem/oedometer.cpp
  dem/double_layer.cpp
  dem/double_layer_field.cpp
  dem/double_layer_pair.cpp
  dem/pair_kernel.cpp
  dem/double_layer_kernel.cpp
)
target_include_directories(claydem_dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(claydem_dem PUBLIC Eigen3::Eigen fmt::fmt OpenMP::OpenMP_CXX claydem_io claydem_pb
  PRIVATE PkgConfig::HDF5)

# src/case: case folders (case.toml), the theory of a case, and the run with its results.
add_library(claydem_case case/reader.cpp case/model.cpp case/result_folder.cpp
  case/progress.cpp case/results.cpp case/report.cpp case/variant.cpp case/ranks.cpp
  case/ensemble.cpp
  case/runner.cpp)
target_include_directories(claydem_case PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(claydem_case PUBLIC claydem_dem claydem_pb claydem_io fmt::fmt
  PRIVATE PkgConfig::TOMLPP)
if(CLAYDEM_HAVE_MPI)
  target_link_libraries(claydem_case PRIVATE MPI::MPI_CXX)
  set_source_files_properties(case/ranks.cpp PROPERTIES COMPILE_DEFINITIONS CLAYDEM_HAVE_MPI
                                                           SKIP_UNITY_BUILD_INCLUSION ON)
endif()
# The plotting script travels inside the binary: nothing to find at run time.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/case/plot_case.py CLAYDEM_PLOT_CASE_PY)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/case/plot_case_py.hpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/generated/case/plot_case_py.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS case/plot_case.py)
target_include_directories(claydem_case PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

# src/app: the command line, thin.
add_executable(claydem app/main.cpp app/cmd_pb.cpp app/cmd_bench.cpp app/cmd_case.cpp)
target_link_libraries(claydem PRIVATE claydem_pb claydem_io claydem_dem claydem_case CLI11::CLI11 fmt::fmt)
set_target_properties(claydem PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
