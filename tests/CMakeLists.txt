find_package(GTest REQUIRED)
include(GoogleTest)

# One GoogleTest executable per library folder: tests/<folder>/*.cpp -> humanfit_<folder>_tests.
# Tests find the default model, the assets and the humanfit program through these definitions.
#
# CTest labels: every test has its folder's label and one of
#   unit  quick tests on small, made-up or shipped data: no default model, no MakeHuman
#         assets, no CLI, a few seconds at most (`ctest -L unit` runs them all in seconds);
#   e2e   the rest: end-to-end runs, the default model (tests skip without it,
#         test_support/default_model_test.h), the assets, the CLI, the installed package.
# humanfit_add_test_suite(folder LIBRARIES lib... [E2E pattern...]) labels unit every test
# but those matching an E2E pattern (gtest filter patterns: Suite.* or Suite.Test; "*"
# for all). A unit test that needs the default model fails, naming this list.
function(humanfit_add_test_suite folder)
  cmake_parse_arguments(PARSE_ARGV 1 _suite "" "" "LIBRARIES;E2E")
  file(GLOB _sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp")
  if(NOT _sources)
    return()
  endif()
  set(_target humanfit_${folder}_tests)
  add_executable(${_target} ${_sources})
  target_link_libraries(${_target} PRIVATE ${_suite_LIBRARIES} GTest::gtest GTest::gtest_main GTest::gmock)
  target_include_directories(${_target} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  # The tests' own code is light next to the library it calls (built as configured): -O1
  # builds it in three quarters of -O3's time. GoogleTest, Eigen and the standard headers
  # every test uses are parsed once per program.
  target_compile_options(${_target} PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O1>)
  target_precompile_headers(${_target} PRIVATE <gtest/gtest.h> <gmock/gmock.h> <Eigen/Core> <Eigen/Geometry>
    <algorithm> <cmath> <filesystem> <fstream> <random> <string> <vector>)
  target_compile_definitions(${_target} PRIVATE
    HUMANFIT_TEST_DEFAULT_MODEL="${HUMANFIT_DEFAULT_MODEL}"
    HUMANFIT_TEST_ASSETS="${HUMANFIT_ASSETS}"
    HUMANFIT_TEST_BINARY_DIR="${PROJECT_BINARY_DIR}"
    HUMANFIT_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(TARGET default_model)
    add_dependencies(${_target} default_model)
  endif()
  # HUMANFIT_MODEL would replace the default model the tests expect (body_model.h): unset.
  # A test that hangs (batch_test's waits for two jobs at once, with a serial runner) fails
  # after TIMEOUT seconds; the slowest tests take one to two minutes on two loaded cores.
  # Labels and the environment are set by the script written below: gtest_discover_tests
  # splits list-valued properties apart. COST makes `ctest -j` start the long end-to-end tests
  # (and, above them, the scripts' batch and package tests) before the quick unit tests,
  # which then fill the gaps: a clean build has no timings of its own to schedule by.
  list(JOIN _suite_E2E ":" _e2e_filter)
  set(_unit_filter "")
  if(_e2e_filter)
    set(_unit_filter "-${_e2e_filter}")
  endif()
  set(_labels_script "${CMAKE_CURRENT_BINARY_DIR}/${_target}_labels.cmake")
  set(_environment "HUMANFIT_BINARY_DIR=${PROJECT_BINARY_DIR}")
  file(WRITE "${_labels_script}" "# Written by tests/CMakeLists.txt: labels of ${_target}'s tests.\n")
  if(NOT _e2e_filter STREQUAL "*")
    gtest_discover_tests(${_target} DISCOVERY_TIMEOUT 60 TEST_LIST ${_target}_unit
      TEST_FILTER "${_unit_filter}"
      PROPERTIES ENVIRONMENT_MODIFICATION "HUMANFIT_MODEL=unset:" TIMEOUT 600)
    file(APPEND "${_labels_script}" "if(${_target}_unit)
  set_tests_properties(\${${_target}_unit} PROPERTIES LABELS \"unit;${folder}\"
                       ENVIRONMENT \"${_environment};HUMANFIT_TEST_UNIT=1\")
endif()
")
  endif()
  if(_e2e_filter)
    gtest_discover_tests(${_target} DISCOVERY_TIMEOUT 60 TEST_LIST ${_target}_e2e
      TEST_FILTER "${_e2e_filter}"
      PROPERTIES ENVIRONMENT_MODIFICATION "HUMANFIT_MODEL=unset:" TIMEOUT 600)
    file(APPEND "${_labels_script}" "if(${_target}_e2e)
  set_tests_properties(\${${_target}_e2e} PROPERTIES LABELS \"e2e;${folder}\" ENVIRONMENT \"${_environment}\" COST 10)
endif()
")
  endif()
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${_labels_script}")
endfunction()

humanfit_add_test_suite(core LIBRARIES humanfit_core PkgConfig::LIBZIP)
humanfit_add_test_suite(render LIBRARIES humanfit_render humanfit_bodymodel
  E2E Picture.TheBodysSilhouetteCoversThePixelsWhoseRaysHitIt Picture.RefusesPicturesTooSmallAndPanelsWithoutShapes)
humanfit_add_test_suite(bodymodel LIBRARIES humanfit_bodymodel nlohmann_json::nlohmann_json ZLIB::ZLIB
  E2E DefaultModelForward.* BodyTransformTest.* MakeHumanModelTest.* MakeHumanAssets.* MakeHumanRigModel.*
      PoseIoTest.* PosePriorJson.* DefaultPoseLimits.* RetargetTest.* RetargetSkinned.* BvhRealFiles.*)
humanfit_add_test_suite(fitting LIBRARIES humanfit_fitting
  E2E BodyJacobianTest.* FitterTest.* FitterModesTest.* FitterFingers.* RandomBody.* InitialAlignment.*
      IsolatedPointsTest.* NormalOrientationTest.* PoseCorpusTest.* VirtualScannerTest.*
      NormalOrientationSign.RobustNormalsOfASphereWithNearSurfaceOutliersPointOutward FitOptionsEffect.*)
humanfit_add_test_suite(spectral LIBRARIES humanfit_spectral humanfit_bodymodel
  E2E BodyMatching.* PointCloudMatching.* LaplacianEigenpairs.ThreeHundredPairsInSlicesMatchOneRun)
humanfit_add_test_suite(registration LIBRARIES humanfit_registration
  E2E Extremities.* LoopSubdivision.* NonrigidRefinement.* RegistrationTest.* SymmetryCheckTest.*
      ScanPreprocessing.* ScanPreprocessing/PointCloudNormals.* SelfCheckTest.* SpectralInitialisation.*
      CanonicalPosesTest.* FitScoreTest.* RankStartsTest.* PartialScanTest.* LimbSearchTest.*)
humanfit_add_test_suite(apps LIBRARIES humanfit_cli_config humanfit_bodymodel humanfit_fitting humanfit_spectral humanfit_render nlohmann_json::nlohmann_json
  E2E *)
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
set_tests_properties(smpl_pkl_to_npz_script fetch_assets_script PROPERTIES LABELS "e2e;scripts")

# The umbrella header lists every public header; the README's library program is the example.
add_test(NAME umbrella_header_lists_every_public_header
  COMMAND ${HUMANFIT_PYTHON3} "${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_library_layout.py" umbrella "${PROJECT_SOURCE_DIR}")
add_test(NAME readme_library_program_is_the_example
  COMMAND ${HUMANFIT_PYTHON3} "${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_library_layout.py" readme "${PROJECT_SOURCE_DIR}")
set_tests_properties(umbrella_header_lists_every_public_header readme_library_program_is_the_example
  PROPERTIES LABELS "unit;scripts")

# The installed package: cmake --install into a temporary prefix, examples/standalone built
# against it and run (tests/scripts/test_installed_package.sh; skipped without a default
# model). It compiles four programs, two at a time.
add_test(NAME installed_package
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_installed_package.sh"
          "${PROJECT_BINARY_DIR}" "${PROJECT_SOURCE_DIR}" "${CMAKE_COMMAND}")
set_tests_properties(installed_package PROPERTIES LABELS "e2e;package" SKIP_RETURN_CODE 77 PROCESSORS 2 COST 50
  TIMEOUT 1200 ENVIRONMENT_MODIFICATION "HUMANFIT_MODEL=unset:")

# Batches under faults (tests/scripts/test_batch_*.sh, on small simulated scans with the
# default model; skipped without it): SIGKILL at pseudo-random moments and reruns until
# done (6 kills here; `test_batch_kill.sh HUMANFIT MODEL PYTHON3 24` is the long version),
# a file-size limit and a full tmpfs, bad manifest entries, two processes on one OUTDIR
# (and a single-scan run into a locked folder: test_register_lock.sh), and repeatability for one and two threads per registration and any --jobs.
if(TARGET humanfit)
  set(_batch_faults "${CMAKE_CURRENT_SOURCE_DIR}/scripts")
  set(_batch_args "$<TARGET_FILE:humanfit>" "${HUMANFIT_DEFAULT_MODEL}" "${HUMANFIT_PYTHON3}")
  add_test(NAME batch_kill COMMAND bash "${_batch_faults}/test_batch_kill.sh" ${_batch_args} 6)
  add_test(NAME batch_full_disk COMMAND bash "${_batch_faults}/test_batch_full_disk.sh" ${_batch_args})
  add_test(NAME batch_bad_entries COMMAND bash "${_batch_faults}/test_batch_bad_entries.sh" ${_batch_args})
  add_test(NAME batch_two_processes COMMAND bash "${_batch_faults}/test_batch_two_processes.sh" ${_batch_args})
  add_test(NAME register_lock COMMAND bash "${_batch_faults}/test_register_lock.sh" ${_batch_args})
  add_test(NAME batch_determinism COMMAND bash "${_batch_faults}/test_batch_determinism.sh" ${_batch_args} same-threads)
  add_test(NAME batch_determinism_across_threads
    COMMAND bash "${_batch_faults}/test_batch_determinism.sh" ${_batch_args} across-threads)
  # The default pipeline with one and two threads (docs/registration.md, "Batch runs under
  # faults"): several full registrations, so it runs only when asked for:
  # `ctest -C across -R batch_determinism_full`.
  add_test(NAME batch_determinism_full_across_threads CONFIGURATIONS across
    COMMAND bash "${_batch_faults}/test_batch_determinism.sh" ${_batch_args} across-threads full)
  set_tests_properties(batch_kill batch_full_disk batch_bad_entries batch_two_processes register_lock batch_determinism
    batch_determinism_across_threads batch_determinism_full_across_threads
    PROPERTIES LABELS "e2e;batch;faults" SKIP_RETURN_CODE 77 TIMEOUT 900 ENVIRONMENT_MODIFICATION "HUMANFIT_MODEL=unset:")
  set_tests_properties(batch_kill batch_two_processes PROPERTIES PROCESSORS 2)
  set_tests_properties(batch_kill batch_determinism batch_determinism_across_threads PROPERTIES COST 50)
endif()
