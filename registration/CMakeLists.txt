humanfit_add_library(registration)
find_package(OpenMesh REQUIRED)
target_link_libraries(humanfit_registration
  PUBLIC humanfit_core humanfit_render humanfit_bodymodel humanfit_fitting humanfit_spectral
  PRIVATE OpenMeshCore OpenMeshTools Threads::Threads nlohmann_json::nlohmann_json)
