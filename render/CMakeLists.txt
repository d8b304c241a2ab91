# vrcm_render: the VTK scene. Knows VTK and the data it draws; nothing of Qt widgets or devices.
file(GLOB_RECURSE VRCM_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vrcm_render STATIC ${VRCM_RENDER_SOURCES})
target_include_directories(vrcm_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vrcm_render PUBLIC vrcm_control PRIVATE ${VTK_LIBRARIES} vrcm_warnings)
vtk_module_autoinit(TARGETS vrcm_render MODULES ${VTK_LIBRARIES})
