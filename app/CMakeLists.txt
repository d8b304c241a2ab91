# app/: the only layer that knows all the others.
#   vrcm_planner_logic  the planner's logic (planner/logic, plus PlanGeometry): QtCore at most,
#                       no widgets, no VTK; tests/app/planner/logic drive it without a display
#   vrcm_app            the main window and one controller per panel (planner/controllers)
#   vrcm-planner        the GUI; vrcm the headless command line; vrcm-sim-server
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/Version.h.in ${CMAKE_CURRENT_BINARY_DIR}/app/Version.h)

# vrcm_plan_geometry: PlanGeometry (reach, alignment, heat map) without Qt, for the planner's
# logic, the command line (`vrcm serve-brp` checks targets with it) and the tests.
add_library(vrcm_plan_geometry STATIC ${CMAKE_CURRENT_SOURCE_DIR}/planner/PlanGeometry.cpp)
target_include_directories(vrcm_plan_geometry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vrcm_plan_geometry PUBLIC vrcm_devices vrcm_control PRIVATE vrcm_warnings)

file(GLOB VRCM_PLANNER_LOGIC_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/planner/logic/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/planner/logic/*.h)
add_library(vrcm_planner_logic STATIC ${VRCM_PLANNER_LOGIC_SOURCES})
set_target_properties(vrcm_planner_logic PROPERTIES AUTOMOC ON)
target_include_directories(vrcm_planner_logic PUBLIC ${PROJECT_SOURCE_DIR}
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR})  # app/Version.h (the session log names the version)
target_link_libraries(vrcm_planner_logic
  PUBLIC vrcm_plan_geometry vrcm_devices vrcm_control Qt5::Core
  PRIVATE vrcm_images nlohmann_json::nlohmann_json vrcm_warnings)

file(GLOB VRCM_APP_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/planner/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/planner/*.h
  ${CMAKE_CURRENT_SOURCE_DIR}/planner/controllers/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/planner/controllers/*.h)
list(FILTER VRCM_APP_SOURCES EXCLUDE REGEX "(planner_main\\.cpp|PlanGeometry[^/]*)$")
# manual.qrc: Help > User manual (docs/gui.md and its screenshots) built into the binary.
add_library(vrcm_app STATIC ${VRCM_APP_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/planner/manual.qrc)
set_target_properties(vrcm_app PROPERTIES AUTOMOC ON AUTORCC ON)
target_include_directories(vrcm_app PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(vrcm_app
  PUBLIC vrcm_planner_logic vrcm_widgets vrcm_devices vrcm_control Qt5::Widgets Qt5::Charts
  PRIVATE ${VTK_LIBRARIES} vrcm_warnings)
vtk_module_autoinit(TARGETS vrcm_app MODULES ${VTK_LIBRARIES})

add_executable(vrcm-planner planner/planner_main.cpp)
target_link_libraries(vrcm-planner PRIVATE vrcm_app ${VTK_LIBRARIES} vrcm_warnings)
vtk_module_autoinit(TARGETS vrcm-planner MODULES ${VTK_LIBRARIES})

# The headless command line: control + devices, plus QtGui/Charts only to write PNG plots
# on Qt's offscreen platform (no X display needed).
file(GLOB VRCM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
list(FILTER VRCM_CLI_SOURCES EXCLUDE REGEX "/cli/main\\.cpp$")
add_library(vrcm_cli STATIC ${VRCM_CLI_SOURCES})
target_include_directories(vrcm_cli PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(vrcm_cli PUBLIC vrcm_plan_geometry vrcm_devices vrcm_images vrcm_control
  PRIVATE Qt5::Gui Qt5::Charts Qt5::Widgets nlohmann_json::nlohmann_json Threads::Threads vrcm_warnings)
add_executable(vrcm cli/main.cpp)
target_link_libraries(vrcm PRIVATE vrcm_cli vrcm_warnings)

# vrcm-sim-server: a scenario's simulated world served over OpenIGTLink (tracker stream and
# robot protocol), so the planner and `vrcm run` can drive it across processes.
file(GLOB VRCM_SIM_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim_server/*.cpp)
add_executable(vrcm-sim-server ${VRCM_SIM_SERVER_SOURCES})
target_include_directories(vrcm-sim-server PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(vrcm-sim-server PRIVATE vrcm_igtl_server vrcm_devices vrcm_control Threads::Threads
  vrcm_warnings)
