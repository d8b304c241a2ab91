# Fails when BINARY (a client program: vrcm, vrcm-planner) holds code of the OpenIGTLink
# servers (vrcm_igtl_server: IgtlTrackerServer, IgtlRobotServer, ServedSimulation, the pacer),
# which only vrcm-sim-server and the tests are to link.
execute_process(COMMAND nm -C ${BINARY} OUTPUT_VARIABLE syms RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "nm failed on ${BINARY}")
endif()
string(REGEX MATCH "vrcm::(IgtlTrackerServer|IgtlRobotServer|ServedSimulation|DevicePacer)::[A-Za-z_~]+" hit "${syms}")
if(hit)
  message(FATAL_ERROR "${BINARY} links server code (${hit}): only vrcm-sim-server and the tests link vrcm_igtl_server")
endif()
message(STATUS "${BINARY} holds no server code")
