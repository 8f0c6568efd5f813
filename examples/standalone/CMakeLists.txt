# The examples of ../ as a project of their own, built against an installed humanfit: what a
# program that uses humanfit as a library needs (tests/scripts/test_installed_package.sh
# builds and runs it).
#
#   cmake --install build --prefix PREFIX
#   cmake -S examples/standalone -B build-examples -DCMAKE_PREFIX_PATH=PREFIX
#   cmake --build build-examples
cmake_minimum_required(VERSION 3.22)
project(humanfit_examples LANGUAGES CXX)

find_package(humanfit REQUIRED)
message(STATUS "humanfit ${humanfit_VERSION}, default model: ${humanfit_DEFAULT_MODEL}")

set(_examples "${CMAKE_CURRENT_SOURCE_DIR}/..")
add_executable(pose_body "${_examples}/pose_body.cpp")
target_link_libraries(pose_body PRIVATE humanfit::bodymodel)
add_executable(fit_scan "${_examples}/fit_scan.cpp")
target_link_libraries(fit_scan PRIVATE humanfit::fitting)
add_executable(register_scan "${_examples}/register_scan.cpp")
target_link_libraries(register_scan PRIVATE humanfit::registration)
add_executable(fit_scan_file "${_examples}/fit_scan_file.cpp")
target_link_libraries(fit_scan_file PRIVATE humanfit::humanfit)
