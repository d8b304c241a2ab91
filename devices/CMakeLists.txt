# vrcm_devices: Tracker and Robot interfaces and their simulated, OpenIGTLink and replay
# implementations, scenario files. Depends on vrcm_control only (plus JSON and OpenIGTLink).
file(GLOB VRCM_DEVICES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vrcm_devices STATIC ${VRCM_DEVICES_SOURCES})
target_include_directories(vrcm_devices PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vrcm_devices
  PUBLIC vrcm_control
  PRIVATE nlohmann_json::nlohmann_json vrcm::OpenIGTLink Threads::Threads vrcm_warnings)
target_compile_definitions(vrcm_devices PRIVATE VRCM_RESOURCE_DIR="${VRCM_RESOURCE_DIR}")
