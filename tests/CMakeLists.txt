find_package(GTest REQUIRED)
include(GoogleTest)

# Tests read the source tree's assets and test data.
set(GRASPLAB_TEST_DEFINES
  GRASPLAB_TEST_ASSETS="${PROJECT_SOURCE_DIR}/assets"
  GRASPLAB_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}")

function(grasplab_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE grasplab GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE ${GRASPLAB_TEST_DEFINES})
  target_compile_options(${name} PRIVATE ${GRASPLAB_WARNINGS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

grasplab_test(test_loader unit test_loader.cpp)
grasplab_test(test_kinematics unit test_kinematics.cpp)
grasplab_test(test_grasp_quality unit test_grasp_quality.cpp)
grasplab_test(test_physics physics test_physics.cpp)
grasplab_test(test_resting_poses physics test_resting_poses.cpp)
grasplab_test(test_mass_properties unit test_mass_properties.cpp)
grasplab_test(test_control physics test_control.cpp)
grasplab_test(test_embedded physics test_embedded.cpp)

# Every malformed file under bad_inputs/ must end the program with exit code 2 and a message
# naming the file and the element.
add_test(NAME cli.bad_inputs COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_bad_inputs.sh $<TARGET_FILE:grasplab_cli>
         ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs)
set_tests_properties(cli.bad_inputs PROPERTIES LABELS unit TIMEOUT 120)

add_test(NAME cli.inspect_and_smoke COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_cli_smoke.sh $<TARGET_FILE:grasplab_cli>
         ${PROJECT_SOURCE_DIR}/assets)
set_tests_properties(cli.inspect_and_smoke PROPERTIES LABELS physics TIMEOUT 300)

# Install the project into a scratch prefix and build an outside project against it.
add_test(NAME install.find_package COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_install_consumer.sh
         ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer ${CMAKE_CURRENT_BINARY_DIR}/install_check)
set_tests_properties(install.find_package PROPERTIES LABELS unit TIMEOUT 600 RUN_SERIAL TRUE)

# Test plugins for the host (not on any default plugin path): deliberately broken ones, and one
# that finishes in its first cycle with a command.
set(GRASPLAB_TEST_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/plugins)
set(broken_kinds wrong_abi wrong_size throws_in_update nan_command never_finishes finishes_at_once refuses_configure)
set(kind_index 1)
foreach(kind ${broken_kinds})
  add_library(broken_${kind} MODULE plugins/broken_plugins.cpp)
  set_target_properties(broken_${kind} PROPERTIES PREFIX "" OUTPUT_NAME "grasplab_broken_${kind}"
                        LIBRARY_OUTPUT_DIRECTORY ${GRASPLAB_TEST_PLUGIN_DIR} CXX_VISIBILITY_PRESET hidden)
  target_include_directories(broken_${kind} PRIVATE ${PROJECT_SOURCE_DIR}/lib/include)
  target_link_libraries(broken_${kind} PRIVATE Eigen3::Eigen)
  target_compile_definitions(broken_${kind} PRIVATE BROKEN_KIND=${kind_index} BROKEN_NAME="broken_${kind}")
  math(EXPR kind_index "${kind_index} + 1")
  list(APPEND broken_targets broken_${kind})
endforeach()

grasplab_test(test_plugins unit test_plugins.cpp)
target_compile_definitions(test_plugins PRIVATE GRASPLAB_TEST_PLUGIN_DIR="${GRASPLAB_TEST_PLUGIN_DIR}"
                           GRASPLAB_BUILT_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins")
add_dependencies(test_plugins ${broken_targets} compliant_landing)

grasplab_test(test_landing physics test_landing.cpp)
target_compile_definitions(test_landing PRIVATE GRASPLAB_BUILT_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins")
add_dependencies(test_landing compliant_landing)

grasplab_test(test_grasp physics test_grasp.cpp)
target_compile_definitions(test_grasp PRIVATE GRASPLAB_BUILT_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins")
add_dependencies(test_grasp compliant_landing compliant_grasp lift_transport compliant_release)

# The geometric planner baseline: planner geometry (no physics) and its execution (physics).
grasplab_test(test_planner physics test_planner.cpp)
target_compile_definitions(test_planner PRIVATE GRASPLAB_BUILT_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins")
add_dependencies(test_planner geometric_grasp lift_transport position_release)

grasplab_test(test_study study test_study.cpp)
target_compile_definitions(test_study PRIVATE GRASPLAB_BUILT_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins"
                           GRASPLAB_TEST_PLUGIN_DIR="${GRASPLAB_TEST_PLUGIN_DIR}")
add_dependencies(test_study compliant_landing compliant_grasp lift_transport compliant_release ${broken_targets})
# To write a results database as an earlier GraspLab did (the column-migration test).
target_link_libraries(test_study PRIVATE PkgConfig::SQLITE3)

# Study runs through the program: kill -9 and --resume, the folder lock; every shipped descriptor.
add_test(NAME study.faults COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_study_faults.sh $<TARGET_FILE:grasplab_cli>
         ${CMAKE_CURRENT_SOURCE_DIR}/data/studies/kill_resume.toml)
set_tests_properties(study.faults PROPERTIES LABELS study TIMEOUT 300 ENVIRONMENT "GRASPLAB_ASSETS=${PROJECT_SOURCE_DIR}/assets")
add_test(NAME study.experiments_smoke COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_experiments_smoke.sh $<TARGET_FILE:grasplab_cli>
         ${PROJECT_SOURCE_DIR}/experiments $<TARGET_FILE:grasplab_cpp_quickstart>)
set_tests_properties(study.experiments_smoke PROPERTIES LABELS study TIMEOUT 1200 ENVIRONMENT "GRASPLAB_ASSETS=${PROJECT_SOURCE_DIR}/assets")

# Physics regression goldens: seeded trials against tests/goldens/expected.json (scripts/update-goldens).
add_test(NAME regression.goldens COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/goldens.py check $<TARGET_FILE:grasplab_cli>)
set_tests_properties(regression.goldens PROPERTIES LABELS regression TIMEOUT 600 ENVIRONMENT "GRASPLAB_ASSETS=${PROJECT_SOURCE_DIR}/assets")
