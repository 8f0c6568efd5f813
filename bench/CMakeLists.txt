find_package(benchmark REQUIRED)
# Each bench/*.cpp is one Google Benchmark program; run them by hand (never in tests).
file(GLOB _bench_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(_source ${_bench_sources})
  get_filename_component(_name ${_source} NAME_WE)
  add_executable(${_name} ${_source})
  target_link_libraries(${_name} PRIVATE humanfit_bodymodel humanfit_fitting humanfit_spectral humanfit_registration humanfit_render benchmark::benchmark)
  target_compile_definitions(${_name} PRIVATE HUMANFIT_BENCH_DEFAULT_MODEL="${HUMANFIT_DEFAULT_MODEL}"
                                                     HUMANFIT_BENCH_ASSETS="${HUMANFIT_ASSETS}")
endforeach()
# Writes its GLB, FBX and STL files with Assimp's exporters.
target_link_libraries(bench_mesh_formats PRIVATE assimp::assimp)
