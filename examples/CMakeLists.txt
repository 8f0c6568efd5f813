# Small demos of the library API, each runnable with the default model.
add_executable(pose_body pose_body.cpp)
target_link_libraries(pose_body PRIVATE humanfit_bodymodel)
