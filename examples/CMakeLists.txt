# Small demos of the library API, each runnable with the default model.
add_executable(pose_body pose_body.cpp)
target_link_libraries(pose_body PRIVATE humanfit_bodymodel)
add_executable(fit_scan fit_scan.cpp)
target_link_libraries(fit_scan PRIVATE humanfit_fitting)
add_executable(register_scan register_scan.cpp)
target_link_libraries(register_scan PRIVATE humanfit_registration)
