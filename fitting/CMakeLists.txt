humanfit_add_library(fitting)
target_link_libraries(humanfit_fitting PUBLIC humanfit_core humanfit_bodymodel Ceres::ceres PRIVATE Threads::Threads)
