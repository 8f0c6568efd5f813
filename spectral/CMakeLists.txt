humanfit_add_library(spectral)
target_link_libraries(humanfit_spectral PUBLIC humanfit_core Eigen3::Eigen PRIVATE Threads::Threads)
