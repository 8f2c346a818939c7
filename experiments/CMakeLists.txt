# A study defined in C++ (the twin of quickstart.toml).
add_executable(grasplab_cpp_quickstart cpp_quickstart.cpp)
target_link_libraries(grasplab_cpp_quickstart PRIVATE grasplab)
target_compile_options(grasplab_cpp_quickstart PRIVATE ${GRASPLAB_WARNINGS})
