humanfit_add_library(render)
target_link_libraries(humanfit_render PUBLIC humanfit_core Eigen3::Eigen PRIVATE PNG::PNG Threads::Threads)
