humanfit_add_library(bodymodel)
target_link_libraries(humanfit_bodymodel PUBLIC humanfit_core Ceres::ceres nlohmann_json::nlohmann_json PRIVATE ZLIB::ZLIB Threads::Threads)
# The places defaultModelLocations() names (body_model.h): beside an installed program
# (relative to its folder, so that any install prefix works), the build tree's model, and
# the model under the configured prefix.
set(_installed_model "${CMAKE_INSTALL_FULL_DATADIR}/humanfit/humanfit-default.npz")
file(RELATIVE_PATH _model_from_program "${CMAKE_INSTALL_FULL_BINDIR}" "${_installed_model}")
target_compile_definitions(humanfit_bodymodel PRIVATE
  HUMANFIT_MODEL_FROM_PROGRAM="${_model_from_program}"
  HUMANFIT_BUILD_TREE_MODEL="${HUMANFIT_DEFAULT_MODEL}"
  HUMANFIT_INSTALLED_MODEL="${_installed_model}")
