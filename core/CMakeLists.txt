humanfit_add_library(core)
target_link_libraries(humanfit_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE PkgConfig::LIBZIP ZLIB::ZLIB Threads::Threads assimp::assimp)
# humanfit/version.h, generated from cmake/version.h.in.
target_include_directories(humanfit_core PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated/include>)
