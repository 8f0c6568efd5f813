humanfit_add_library(spectral)
find_package(spectra CONFIG REQUIRED)
# Spectra is header-only and used in src/ alone: installed users need not have it.
target_link_libraries(humanfit_spectral PUBLIC humanfit_core Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:Spectra::Spectra> Threads::Threads)
