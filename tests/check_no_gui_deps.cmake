# Fails when BINARY depends on a Qt or VTK shared library.
execute_process(COMMAND ldd ${BINARY} OUTPUT_VARIABLE deps RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "ldd failed on ${BINARY}")
endif()
if(deps MATCHES "libQt5|libvtk")
  message(FATAL_ERROR "vrcm_control pulled in Qt or VTK:\n${deps}")
endif()
message(STATUS "vrcm_control test binary is free of Qt and VTK")
