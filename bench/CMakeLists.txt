# Google Benchmark programs: speed figures are printed here, never asserted in tests.
file(GLOB _bench CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(_b IN LISTS _bench)
  get_filename_component(_n ${_b} NAME_WE)
  add_executable(${_n} ${_b})
  target_link_libraries(${_n} PRIVATE vrcm_devices vrcm_control benchmark::benchmark vrcm_warnings)
endforeach()
