humanfit_add_library(spectral)
find_package(spectra CONFIG REQUIRED)
target_link_libraries(humanfit_spectral PUBLIC humanfit_core Eigen3::Eigen PRIVATE Spectra::Spectra Threads::Threads)
