cmake_minimum_required(VERSION 3.16)
project(grasplab VERSION 0.2.0 DESCRIPTION "Force-compliant grasping lab on Bullet physics" LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(GNUInstallDirs)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
# Installed binaries find the library next to them.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

option(GRASPLAB_BUILD_TESTS "Build the test suite" ON)
option(GRASPLAB_WERROR "Treat compiler warnings as errors" OFF)
option(GRASPLAB_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GRASPLAB_FUZZ "Build the libFuzzer targets (clang; implies nothing else)" OFF)

if(GRASPLAB_SANITIZE)
  # Every GraspLab target (library, program, plugins, tests); Debian's libraries stay as they are.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# --- Dependencies: Debian packages only (scripts/install-deps installs them).
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)   # double precision
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)
pkg_check_modules(ASSIMP REQUIRED IMPORTED_TARGET assimp)
pkg_check_modules(KDL REQUIRED IMPORTED_TARGET orocos-kdl)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(QHULL REQUIRED IMPORTED_TARGET qhull_r)      # reentrant libqhull_r
pkg_check_modules(FCL REQUIRED IMPORTED_TARGET fcl)            # geometric planner baseline
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

set(GRASPLAB_WARNINGS -Wall -Wextra)
if(GRASPLAB_WERROR)
  list(APPEND GRASPLAB_WARNINGS -Werror)
endif()

set(GRASPLAB_INSTALL_ASSETS_DIR "${CMAKE_INSTALL_DATADIR}/grasplab/assets")  # relative to the prefix

add_subdirectory(lib)
add_subdirectory(plugins)
add_subdirectory(experiments)

if(GRASPLAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GRASPLAB_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# --- Install: library, headers, program, plugins, assets and a CMake package.
include(CMakePackageConfigHelpers)
install(DIRECTORY assets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/grasplab/assets)
install(EXPORT grasplabTargets NAMESPACE grasplab:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/grasplab)
configure_package_config_file(cmake/grasplabConfig.cmake.in ${CMAKE_BINARY_DIR}/grasplabConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/grasplab
                              PATH_VARS GRASPLAB_INSTALL_ASSETS_DIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/grasplabConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/grasplabConfig.cmake ${CMAKE_BINARY_DIR}/grasplabConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/grasplab)
