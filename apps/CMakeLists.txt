file(GLOB _cli_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp")
add_executable(humanfit ${_cli_sources})
target_link_libraries(humanfit PRIVATE humanfit_bodymodel humanfit_fitting CLI11::CLI11 nlohmann_json::nlohmann_json)
target_link_libraries(humanfit PRIVATE humanfit_spectral humanfit_registration humanfit_render)

# Build-time tool that writes the default model; kept apart from the CLI so that editing
# the CLI does not rebuild the model.
add_executable(humanfit-build-default-model build_default_model.cpp)
target_link_libraries(humanfit-build-default-model PRIVATE humanfit_bodymodel nlohmann_json::nlohmann_json)

install(TARGETS humanfit RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
