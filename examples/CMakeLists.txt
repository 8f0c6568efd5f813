# Small demos of the library API, each runnable with the default model. standalone/ builds
# the same programs as a project of its own against an installed humanfit.
add_executable(pose_body pose_body.cpp)
target_link_libraries(pose_body PRIVATE humanfit_bodymodel)
add_executable(fit_scan fit_scan.cpp)
target_link_libraries(fit_scan PRIVATE humanfit_fitting)
add_executable(register_scan register_scan.cpp)
target_link_libraries(register_scan PRIVATE humanfit_registration)
add_executable(fit_scan_file fit_scan_file.cpp)
target_link_libraries(fit_scan_file PRIVATE humanfit::humanfit)
