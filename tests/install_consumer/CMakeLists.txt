# An outside project built against an installed GraspLab.
cmake_minimum_required(VERSION 3.16)
project(grasplab_consumer LANGUAGES CXX)
find_package(grasplab REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE grasplab::grasplab)
