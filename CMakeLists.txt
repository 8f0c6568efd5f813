cmake_minimum_required(VERSION 3.22)
project(humanfit VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HUMANFIT_BUILD_TESTS "Build the GoogleTest suites" ON)
option(HUMANFIT_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(HUMANFIT_BUILD_EXAMPLES "Build the examples" ON)
option(HUMANFIT_BUILD_DEFAULT_MODEL "Build the default body model from the MakeHuman assets" ON)
option(HUMANFIT_BUILD_FUZZERS "Build the libFuzzer harnesses of fuzz/ (clang only; scripts/fuzz.sh)" OFF)

# Where the CC0 MakeHuman assets are read from, in order: the CMake option HUMANFIT_ASSETS;
# the environment variable HUMANFIT_ASSETS; ../shared/assets/makehuman next to the source
# tree; the folder scripts/fetch-assets.sh fetches into by default. The search runs at every
# configure, so assets fetched after a failed configure are found by the next one.
set(HUMANFIT_ASSETS "" CACHE PATH "Folder of the MakeHuman assets (3dobjs/, rigs/, targets/, ...); empty: searched for")
if(DEFINED ENV{XDG_DATA_HOME} AND NOT "$ENV{XDG_DATA_HOME}" STREQUAL "")
  set(_humanfit_fetched_assets "$ENV{XDG_DATA_HOME}/humanfit/makehuman")
else()
  set(_humanfit_fetched_assets "$ENV{HOME}/.local/share/humanfit/makehuman")
endif()
get_filename_component(_humanfit_shared_assets "${PROJECT_SOURCE_DIR}/../shared/assets/makehuman" ABSOLUTE)
if(NOT HUMANFIT_ASSETS STREQUAL "")
  set(_humanfit_assets "${HUMANFIT_ASSETS}")
elseif(DEFINED ENV{HUMANFIT_ASSETS} AND NOT "$ENV{HUMANFIT_ASSETS}" STREQUAL "")
  set(_humanfit_assets "$ENV{HUMANFIT_ASSETS}")
elseif(NOT EXISTS "${_humanfit_shared_assets}/3dobjs/base.obj"
       AND EXISTS "${_humanfit_fetched_assets}/3dobjs/base.obj")
  set(_humanfit_assets "${_humanfit_fetched_assets}")
else()
  set(_humanfit_assets "${_humanfit_shared_assets}")
endif()
# The folder in use, for the rest of the build (a normal variable shadowing the option).
set(HUMANFIT_ASSETS "${_humanfit_assets}")
message(STATUS "MakeHuman assets: ${HUMANFIT_ASSETS}")

if(NOT MSVC)
  add_compile_options(-Wall -Wextra -Wno-unused-parameter)
endif()
if(HUMANFIT_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "HUMANFIT_BUILD_FUZZERS needs clang: configure with -DCMAKE_CXX_COMPILER=clang++-14 "
                        "(Debian: clang-14 libclang-rt-14-dev), or use scripts/fuzz.sh")
  endif()
  # Every target is instrumented for libFuzzer's coverage and checked by the sanitizers; an
  # UBSan report aborts (by default it prints and goes on, and libFuzzer would not see it).
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
# libzip through pkg-config: the CMake config of Debian's libzip-dev needs the zip tools
# (zipcmp, zipmerge, ziptool) installed too.
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
find_package(CLI11 CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_package(assimp REQUIRED)
find_package(PNG REQUIRED)

# Install layout (GNUInstallDirs: bin/, lib/, include/, share/): the default model goes to
# <prefix>/share/humanfit/, the CMake package to <prefix>/lib/cmake/humanfit/.
include(GNUInstallDirs)
set(HUMANFIT_INSTALL_MODEL_DIR "${CMAKE_INSTALL_DATADIR}/humanfit")
set(HUMANFIT_INSTALL_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/humanfit")

# The version, for the CLI's --version and library users (humanfit/version.h), from
# project() above, as is the package's version file.
configure_file(cmake/version.h.in "${PROJECT_BINARY_DIR}/generated/include/humanfit/version.h" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/generated/include/humanfit/version.h"
        DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/humanfit")

# Adds a library target humanfit_<folder> from <folder>/src/*.cpp with public headers
# under <folder>/include/humanfit/<folder>/, exported as humanfit::<folder>, and installs
# both (headers under <prefix>/include/humanfit/<folder>/, internal/ included: the public
# headers include it).
function(humanfit_add_library folder)
  file(GLOB _sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
  add_library(humanfit_${folder} ${_sources})
  add_library(humanfit::${folder} ALIAS humanfit_${folder})
  set_target_properties(humanfit_${folder} PROPERTIES EXPORT_NAME ${folder})
  target_compile_features(humanfit_${folder} PUBLIC cxx_std_17)
  target_include_directories(humanfit_${folder} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  install(TARGETS humanfit_${folder} EXPORT humanfitTargets
          ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}"
          LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}"
          RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
  install(DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/include/" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}"
          FILES_MATCHING PATTERN "*.h")
endfunction()

set(HUMANFIT_DEFAULT_MODEL "${PROJECT_BINARY_DIR}/models/humanfit-default.npz")
add_subdirectory(core)
add_subdirectory(render)
add_subdirectory(bodymodel)
add_subdirectory(fitting)
add_subdirectory(spectral)
add_subdirectory(registration)
add_subdirectory(apps)

# humanfit::humanfit: every library, and the umbrella header humanfit/humanfit.h.
add_library(humanfit_all INTERFACE)
add_library(humanfit::humanfit ALIAS humanfit_all)
set_target_properties(humanfit_all PROPERTIES EXPORT_NAME humanfit)
target_link_libraries(humanfit_all INTERFACE
  humanfit_core humanfit_render humanfit_bodymodel humanfit_spectral humanfit_fitting humanfit_registration)
target_include_directories(humanfit_all INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
install(TARGETS humanfit_all EXPORT humanfitTargets)
install(FILES include/humanfit/humanfit.h DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/humanfit")

if(HUMANFIT_BUILD_DEFAULT_MODEL)
  if(NOT EXISTS "${HUMANFIT_ASSETS}/3dobjs/base.obj")
    message(FATAL_ERROR
      "MakeHuman assets not found at '${HUMANFIT_ASSETS}' (no 3dobjs/base.obj there).\n"
      "Looked, in order, at -DHUMANFIT_ASSETS / the environment variable HUMANFIT_ASSETS, "
      "'${_humanfit_shared_assets}' and '${_humanfit_fetched_assets}'.\n"
      "Fetch these CC0 assets (needs git and internet) with\n"
      "    bash scripts/fetch-assets.sh\n"
      "then configure again; or point the build at a copy with -DHUMANFIT_ASSETS=/path/to/makehuman "
      "or the environment variable HUMANFIT_ASSETS; or configure with "
      "-DHUMANFIT_BUILD_DEFAULT_MODEL=OFF. README.md says where the assets come from.")
  endif()
  add_custom_command(
    OUTPUT "${HUMANFIT_DEFAULT_MODEL}"
    COMMAND humanfit-build-default-model "${HUMANFIT_ASSETS}" "${HUMANFIT_DEFAULT_MODEL}"
            "${PROJECT_BINARY_DIR}/models/humanfit-default.report.json"
    DEPENDS humanfit-build-default-model
    COMMENT "Building the default body model from ${HUMANFIT_ASSETS}"
    VERBATIM)
  file(MAKE_DIRECTORY "${PROJECT_BINARY_DIR}/models")
  add_custom_target(default_model ALL DEPENDS "${HUMANFIT_DEFAULT_MODEL}")
endif()

# The default model and its build report go to <prefix>/share/humanfit/, where the installed
# CLI finds the model (defaultModelLocations in bodymodel/body_model.h). Without
# HUMANFIT_BUILD_DEFAULT_MODEL, a model placed in the build tree is installed if present.
if(HUMANFIT_BUILD_DEFAULT_MODEL)
  set(_humanfit_model_optional "")
else()
  set(_humanfit_model_optional OPTIONAL)
endif()
install(FILES "${HUMANFIT_DEFAULT_MODEL}" "${PROJECT_BINARY_DIR}/models/humanfit-default.report.json"
        DESTINATION "${HUMANFIT_INSTALL_MODEL_DIR}" ${_humanfit_model_optional})

# The CMake package: find_package(humanfit) gives the exported targets humanfit::core,
# ::render, ::bodymodel, ::spectral, ::fitting, ::registration and ::humanfit (cmake/humanfitConfig.cmake.in).
include(CMakePackageConfigHelpers)
set(HUMANFIT_INSTALL_MODEL "${HUMANFIT_INSTALL_MODEL_DIR}/humanfit-default.npz")
configure_package_config_file(cmake/humanfitConfig.cmake.in "${PROJECT_BINARY_DIR}/humanfitConfig.cmake"
  INSTALL_DESTINATION "${HUMANFIT_INSTALL_CMAKE_DIR}"
  PATH_VARS HUMANFIT_INSTALL_MODEL)
# 0.x: a new minor version may change the API.
write_basic_package_version_file("${PROJECT_BINARY_DIR}/humanfitConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(EXPORT humanfitTargets NAMESPACE humanfit:: DESTINATION "${HUMANFIT_INSTALL_CMAKE_DIR}")
install(FILES "${PROJECT_BINARY_DIR}/humanfitConfig.cmake" "${PROJECT_BINARY_DIR}/humanfitConfigVersion.cmake"
        DESTINATION "${HUMANFIT_INSTALL_CMAKE_DIR}")

if(HUMANFIT_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(HUMANFIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HUMANFIT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(HUMANFIT_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
