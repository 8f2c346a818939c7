configure_file(include/grasplab/version.hpp.in ${CMAKE_BINARY_DIR}/include/grasplab/version.hpp @ONLY)

add_library(grasplab SHARED
  src/assets.cpp
  src/error.cpp
  src/materials.cpp
  src/mesh_loader.cpp
  src/model.cpp
  src/package_resolver.cpp
  src/random.cpp
  src/resting_poses.cpp
  src/surface_points.cpp
  src/mass_properties.cpp
  src/rig.cpp
  src/arm_control.cpp
  src/finger_control.cpp
  src/hand_kinematics.cpp
  src/ground_truth.cpp
  src/plugin_host.cpp
  src/robot_session.cpp
  src/sensors.cpp
  src/scene.cpp
  src/comparison.cpp
  src/experiment_toml.cpp
  src/grasp_planner.cpp
  src/grasp_quality.cpp
  src/launch.cpp
  src/sha256.cpp
  src/study.cpp
  src/trial.cpp
  src/urdf_loader.cpp
  src/world.cpp
)
add_library(grasplab::grasplab ALIAS grasplab)
target_include_directories(grasplab PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(grasplab PUBLIC cxx_std_17)
target_compile_options(grasplab PRIVATE ${GRASPLAB_WARNINGS})
target_compile_definitions(grasplab PRIVATE
  GRASPLAB_SOURCE_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets"
  GRASPLAB_INSTALL_ASSETS_DIR="${CMAKE_INSTALL_PREFIX}/${GRASPLAB_INSTALL_ASSETS_DIR}"
  GRASPLAB_BUILD_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins"
  GRASPLAB_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/grasplab/plugins")
target_link_libraries(grasplab
  PUBLIC PkgConfig::BULLET Eigen3::Eigen ${CMAKE_DL_LIBS}
  PRIVATE PkgConfig::URDFDOM PkgConfig::TINYXML2 PkgConfig::ASSIMP PkgConfig::KDL PkgConfig::SQLITE3 PkgConfig::QHULL PkgConfig::FCL tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json Threads::Threads)
set_target_properties(grasplab PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})

add_executable(grasplab_cli cli/main.cpp cli/inspect.cpp cli/smoke.cpp cli/plugins.cpp cli/study.cpp cli/bench.cpp)
set_target_properties(grasplab_cli PROPERTIES OUTPUT_NAME grasplab)
target_compile_options(grasplab_cli PRIVATE ${GRASPLAB_WARNINGS})
target_link_libraries(grasplab_cli PRIVATE grasplab nlohmann_json::nlohmann_json CLI11::CLI11)

install(TARGETS grasplab EXPORT grasplabTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS grasplab_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/grasplab DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
install(FILES ${CMAKE_BINARY_DIR}/include/grasplab/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/grasplab)
