find_package(GTest REQUIRED)
include(GoogleTest)

# One GoogleTest executable per library folder: tests/<folder>/*.cpp -> humanfit_<folder>_tests.
# Tests find the default model, the assets and the humanfit program through these definitions.
function(humanfit_add_test_suite folder)
  file(GLOB _sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp")
  if(NOT _sources)
    return()
  endif()
  add_executable(humanfit_${folder}_tests ${_sources})
  target_link_libraries(humanfit_${folder}_tests PRIVATE ${ARGN} GTest::gtest GTest::gtest_main GTest::gmock)
  target_include_directories(humanfit_${folder}_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_definitions(humanfit_${folder}_tests PRIVATE
    HUMANFIT_TEST_DEFAULT_MODEL="${HUMANFIT_DEFAULT_MODEL}"
    HUMANFIT_TEST_ASSETS="${HUMANFIT_ASSETS}"
    HUMANFIT_TEST_BINARY_DIR="${PROJECT_BINARY_DIR}"
    HUMANFIT_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(TARGET default_model)
    add_dependencies(humanfit_${folder}_tests default_model)
  endif()
  # HUMANFIT_MODEL would replace the default model the tests expect (body_model.h): unset.
  # A test that hangs (batch_test's waits for two jobs at once, with a serial runner) fails
  # after TIMEOUT seconds; the slowest tests take one to two minutes on two loaded cores.
  gtest_discover_tests(humanfit_${folder}_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "HUMANFIT_BINARY_DIR=${PROJECT_BINARY_DIR}"
               ENVIRONMENT_MODIFICATION "HUMANFIT_MODEL=unset:"
               TIMEOUT 600)
endfunction()

humanfit_add_test_suite(core humanfit_core PkgConfig::LIBZIP)
humanfit_add_test_suite(render humanfit_render humanfit_bodymodel)
humanfit_add_test_suite(bodymodel humanfit_bodymodel nlohmann_json::nlohmann_json ZLIB::ZLIB)
humanfit_add_test_suite(fitting humanfit_fitting)
humanfit_add_test_suite(spectral humanfit_spectral humanfit_bodymodel)
humanfit_add_test_suite(registration humanfit_registration)
humanfit_add_test_suite(apps humanfit_bodymodel humanfit_fitting humanfit_spectral humanfit_render nlohmann_json::nlohmann_json)
if(TARGET humanfit_apps_tests)
  if(NOT TARGET pose_body)
    message(FATAL_ERROR "the CLI tests run the examples: configure with HUMANFIT_BUILD_EXAMPLES=ON or HUMANFIT_BUILD_TESTS=OFF")
  endif()
  add_dependencies(humanfit_apps_tests humanfit pose_body fit_scan register_scan)
  target_compile_definitions(humanfit_apps_tests PRIVATE
    HUMANFIT_TEST_CLI="$<TARGET_FILE:humanfit>"
    HUMANFIT_TEST_POSE_BODY="$<TARGET_FILE:pose_body>"
    HUMANFIT_TEST_FIT_SCAN="$<TARGET_FILE:fit_scan>"
    HUMANFIT_TEST_REGISTER_SCAN="$<TARGET_FILE:register_scan>")
endif()

# The pkl-to-npz converter script, tested with plain numpy and a stand-in for chumpy
# objects. Debian's python3 (with python3-numpy from install-deps.sh) is preferred over
# another python3 earlier on PATH that may lack numpy.
find_program(HUMANFIT_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT HUMANFIT_PYTHON3)
  find_program(HUMANFIT_PYTHON3 NAMES python3 REQUIRED)
endif()
add_test(NAME smpl_pkl_to_npz_script
  COMMAND ${HUMANFIT_PYTHON3} "${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_smpl_pkl_to_npz.py"
          "${PROJECT_SOURCE_DIR}/scripts/smpl_pkl_to_npz.py")

# The asset fetch script, against a git repository made by the test (no network needed).
add_test(NAME fetch_assets_script
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_fetch_assets.sh" "${PROJECT_SOURCE_DIR}")
