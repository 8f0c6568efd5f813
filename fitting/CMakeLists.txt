humanfit_add_library(fitting)
target_link_libraries(humanfit_fitting PUBLIC humanfit_core humanfit_bodymodel Ceres::ceres PRIVATE Threads::Threads)
# The virtual scanner's remesher decimates with OpenMesh.
find_package(OpenMesh REQUIRED)
target_link_libraries(humanfit_fitting PRIVATE OpenMeshCore OpenMeshTools)
