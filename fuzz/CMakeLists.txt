# libFuzzer harnesses of every reader of outside input, one program per reader (fuzz_<name>);
# each must return or throw humanfit::Error on any input. Built only with
# -DHUMANFIT_BUILD_FUZZERS=ON and clang; scripts/fuzz.sh TARGET SECONDS builds and runs one,
# its seed corpus in fuzz/seeds/<name>/.

# Mesh readers: fuzz_mesh_reader.cpp with the format's extension.
foreach(_format stl gltf ply obj off xyz)
  add_executable(fuzz_${_format} fuzz_mesh_reader.cpp)
  target_compile_definitions(fuzz_${_format} PRIVATE HUMANFIT_FUZZ_EXTENSION=".${_format}")
  target_link_libraries(fuzz_${_format} PRIVATE humanfit_core)
endforeach()

# The CLI's JSON readers (--config of fit and register, --landmarks, params.json) are the
# library humanfit_cli_config of apps/.

add_executable(fuzz_npy fuzz_npy.cpp)
add_executable(fuzz_npz fuzz_npz.cpp)
target_link_libraries(fuzz_npy PRIVATE humanfit_core)
target_link_libraries(fuzz_npz PRIVATE humanfit_core)
add_executable(fuzz_model fuzz_model.cpp)
add_executable(fuzz_bvh fuzz_bvh.cpp)
add_executable(fuzz_pose fuzz_pose.cpp)
target_link_libraries(fuzz_model PRIVATE humanfit_bodymodel)
target_link_libraries(fuzz_bvh PRIVATE humanfit_bodymodel)
target_link_libraries(fuzz_pose PRIVATE humanfit_bodymodel)
foreach(_reader params landmarks fit_config register_config)
  add_executable(fuzz_${_reader} fuzz_${_reader}.cpp)
  target_link_libraries(fuzz_${_reader} PRIVATE humanfit_cli_config)
endforeach()
add_executable(fuzz_manifest fuzz_manifest.cpp)
target_link_libraries(fuzz_manifest PRIVATE humanfit_registration)

set(HUMANFIT_FUZZ_TARGETS stl gltf ply obj off xyz npy npz model bvh pose params landmarks fit_config
                          register_config manifest)
foreach(_name ${HUMANFIT_FUZZ_TARGETS})
  target_include_directories(fuzz_${_name} PRIVATE "${PROJECT_SOURCE_DIR}/tests" "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_options(fuzz_${_name} PRIVATE -fsanitize=fuzzer)
endforeach()
