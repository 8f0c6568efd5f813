humanfit_add_library(bodymodel)
target_link_libraries(humanfit_bodymodel PUBLIC humanfit_core Ceres::ceres nlohmann_json::nlohmann_json PRIVATE ZLIB::ZLIB Threads::Threads)
target_compile_definitions(humanfit_bodymodel PRIVATE HUMANFIT_DEFAULT_MODEL_PATH="${HUMANFIT_DEFAULT_MODEL}")
