# Primitive plugins: one folder per plugin, each a shared library (MODULE) loaded by name at run
# time. Plugins use only the header-only C++ layer (grasplab/primitive.hpp) and Eigen: they never
# link the simulation.
function(grasplab_add_plugin name)
  add_library(${name} MODULE ${ARGN})
  set_target_properties(${name} PROPERTIES
    PREFIX ""
    OUTPUT_NAME "grasplab_${name}"
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/plugins
    CXX_VISIBILITY_PRESET hidden)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/lib/include)
  target_link_libraries(${name} PRIVATE Eigen3::Eigen)
  target_compile_features(${name} PRIVATE cxx_std_17)
  target_compile_options(${name} PRIVATE ${GRASPLAB_WARNINGS})
  install(TARGETS ${name} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/grasplab/plugins)
endfunction()

add_subdirectory(compliant_landing)
add_subdirectory(compliant_grasp)
add_subdirectory(lift_transport)
add_subdirectory(compliant_release)
add_subdirectory(geometric_grasp)
add_subdirectory(position_release)
