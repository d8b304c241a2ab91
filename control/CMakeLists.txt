# vrcm_control: the method (geometry, heuristics, calibrations, strategies, workflows).
# Plain C++17 and Eigen only; the top-level CMakeLists refuses any Qt or VTK link here.
file(GLOB_RECURSE VRCM_CONTROL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vrcm_control STATIC ${VRCM_CONTROL_SOURCES})
target_include_directories(vrcm_control PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vrcm_control PUBLIC Eigen3::Eigen PRIVATE vrcm_warnings)
