# vrcm_widgets: Qt widgets (panels, plots, the 3D view container). No science, no device code.
file(GLOB_RECURSE VRCM_WIDGETS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB_RECURSE VRCM_WIDGETS_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
add_library(vrcm_widgets STATIC ${VRCM_WIDGETS_SOURCES} ${VRCM_WIDGETS_HEADERS})
set_target_properties(vrcm_widgets PROPERTIES AUTOMOC ON)
target_include_directories(vrcm_widgets PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vrcm_widgets
  PUBLIC vrcm_render Qt5::Widgets Qt5::Charts
  PRIVATE ${VTK_LIBRARIES} vrcm_warnings)
vtk_module_autoinit(TARGETS vrcm_widgets MODULES ${VTK_LIBRARIES})
