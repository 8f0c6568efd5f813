humanfit_add_library(core)
target_link_libraries(humanfit_core PUBLIC Eigen3::Eigen PRIVATE PkgConfig::LIBZIP ZLIB::ZLIB Threads::Threads assimp::assimp)
