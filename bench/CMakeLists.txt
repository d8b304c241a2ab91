# Speed and load figures are printed here, never asserted in tests.
# Google Benchmark programs (bench_*.cpp), when the library is installed:
if(benchmark_FOUND)
  file(GLOB _bench CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
  foreach(_b IN LISTS _bench)
    get_filename_component(_n ${_b} NAME_WE)
    add_executable(${_n} ${_b})
    target_link_libraries(${_n} PRIVATE vrcm_devices vrcm_control benchmark::benchmark vrcm_warnings)
  endforeach()
endif()
# The tracker server's load test on 127.0.0.1 (prints the load held; README, "Measured results").
add_executable(tracker_load tracker_load.cpp)
target_link_libraries(tracker_load PRIVATE vrcm_igtl_server vrcm_devices vrcm_control Threads::Threads vrcm_warnings)
add_dependencies(vrcm_headless tracker_load)
add_test(NAME igtl.tracker_load_correct COMMAND tracker_load --clients 4 --stuck 2 --rate 200 --seconds 3)
set_tests_properties(igtl.tracker_load_correct PROPERTIES TIMEOUT 120)

# E-STOP latency: the planner's window, a modal dialog, its E-STOP pressed during runs in
# process and over the network (vrcm-sim-server). A plain program (needs an X display).
if(TARGET vrcm_app AND TARGET vrcm-sim-server)
  add_executable(estop_latency estop_latency.cpp)
  target_link_libraries(estop_latency PRIVATE vrcm_app vrcm_devices Qt5::Test ${VTK_LIBRARIES} vrcm_warnings)
  target_compile_definitions(estop_latency PRIVATE VRCM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  vtk_module_autoinit(TARGETS estop_latency MODULES ${VTK_LIBRARIES})
  add_dependencies(estop_latency vrcm-sim-server)
endif()
