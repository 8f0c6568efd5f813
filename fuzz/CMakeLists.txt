# libFuzzer harnesses of the mesh readers, one program per format: fuzz_<format> writes each
# input to a file named with the format's extension and reads it with readPointCloud (faces
# too), which must return or throw humanfit::Error. Built only with
# -DHUMANFIT_BUILD_FUZZERS=ON and clang; scripts/fuzz.sh TARGET SECONDS builds and runs one.
foreach(_format stl gltf)
  add_executable(fuzz_${_format} fuzz_mesh_reader.cpp)
  target_compile_definitions(fuzz_${_format} PRIVATE HUMANFIT_FUZZ_EXTENSION=".${_format}")
  target_link_libraries(fuzz_${_format} PRIVATE humanfit_core)
  target_link_options(fuzz_${_format} PRIVATE -fsanitize=fuzzer)
endforeach()
