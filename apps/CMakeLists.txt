# The --config, --landmarks and params.json readers, in a library of their own so that
# tests/apps can check every key and fuzz/ can fuzz them.
set(_config_sources cli/fit_config.cpp cli/register_config.cpp)
add_library(humanfit_cli_config STATIC ${_config_sources})
target_link_libraries(humanfit_cli_config PUBLIC humanfit_fitting humanfit_registration nlohmann_json::nlohmann_json)
target_include_directories(humanfit_cli_config PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/cli")

file(GLOB _cli_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp")
list(REMOVE_ITEM _cli_sources ${CMAKE_CURRENT_SOURCE_DIR}/cli/fit_config.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cli/register_config.cpp)
add_executable(humanfit ${_cli_sources})
target_link_libraries(humanfit PRIVATE humanfit_cli_config humanfit_bodymodel humanfit_fitting CLI11::CLI11
                                       nlohmann_json::nlohmann_json)
target_link_libraries(humanfit PRIVATE humanfit_spectral humanfit_registration humanfit_render)

# Build-time tool that writes the default model; kept apart from the CLI so that editing
# the CLI does not rebuild the model.
add_executable(humanfit-build-default-model build_default_model.cpp)
target_link_libraries(humanfit-build-default-model PRIVATE humanfit_bodymodel nlohmann_json::nlohmann_json)

install(TARGETS humanfit RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
