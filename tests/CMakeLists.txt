include(GoogleTest)
set(VRCM_XVFB bash ${CMAKE_CURRENT_SOURCE_DIR}/with-xvfb.sh)

# vrcm_headless: every program the headless tests run (all but the *.gui tests, which carry the
# label "gui"). scripts/dev.sh sanitize builds only this target and runs `ctest -LE gui`.
add_custom_target(vrcm_headless)

# One executable per layer, mirroring the source tree. Headless layers list their tests
# individually in CTest; GUI layers run as one CTest entry each under Xvfb (Qt's xcb
# platform is the only one that renders VTK here).
# name: the executable is test_NAME and its tests are NAME.*; dir: the folder whose sources
# (recursively, without the folders listed in VRCM_TEST_EXCLUDE) it compiles.
function(vrcm_headless_tests name dir)
  file(GLOB_RECURSE _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  foreach(_x IN LISTS VRCM_TEST_EXCLUDE)
    list(FILTER _src EXCLUDE REGEX "/${_x}/")
  endforeach()
  if(NOT _src)
    return()
  endif()
  add_executable(test_${name} ${_src})
  target_link_libraries(test_${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main vrcm_warnings)
  target_compile_definitions(test_${name} PRIVATE
    VRCM_RESOURCE_DIR="${VRCM_RESOURCE_DIR}" VRCM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(test_${name} TEST_PREFIX "${name}." DISCOVERY_MODE PRE_TEST
    PROPERTIES TIMEOUT 600)
  add_dependencies(vrcm_headless test_${name})
endfunction()

function(vrcm_gui_tests name)
  file(GLOB_RECURSE _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  foreach(_x IN LISTS VRCM_TEST_EXCLUDE)
    list(FILTER _src EXCLUDE REGEX "/${_x}/")
  endforeach()
  if(NOT _src)
    return()
  endif()
  add_executable(test_${name} ${_src})
  set_target_properties(test_${name} PROPERTIES AUTOMOC ON)
  target_link_libraries(test_${name} PRIVATE ${ARGN} GTest::gtest Qt5::Test vrcm_warnings)
  target_compile_definitions(test_${name} PRIVATE
    VRCM_RESOURCE_DIR="${VRCM_RESOURCE_DIR}" VRCM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  vtk_module_autoinit(TARGETS test_${name} MODULES ${VTK_LIBRARIES})
  add_test(NAME ${name}.gui COMMAND ${VRCM_XVFB} $<TARGET_FILE:test_${name}>)
  set_tests_properties(${name}.gui PROPERTIES TIMEOUT 900 ENVIRONMENT "QT_QPA_PLATFORM=xcb" LABELS gui)
endfunction()

vrcm_headless_tests(control control vrcm_control)
set(VRCM_TEST_EXCLUDE devices/igtl devices/images devices/brp)
vrcm_headless_tests(devices devices vrcm_devices nlohmann_json::nlohmann_json vrcm::OpenIGTLink Threads::Threads)
unset(VRCM_TEST_EXCLUDE)
if(TARGET test_devices)
  # Hand-made files in Slicer's form (tests/devices/files/data).
  target_compile_definitions(test_devices PRIVATE VRCM_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endif()
# Volume files (vrcm_images). The tests also use ITK and GDCM directly, as an independent
# check of what the files hold (DICOM tags, ITK's own transform reader).
vrcm_headless_tests(images devices/images vrcm_images vrcm_devices ${ITK_LIBRARIES}
  nlohmann_json::nlohmann_json)
if(TARGET test_images)
  target_include_directories(test_images SYSTEM PRIVATE ${VRCM_ITK_INCLUDE_DIRS})
  target_link_libraries(test_images PRIVATE ITKIOTransformInsightLegacy ITKIOTransformBase ITKTransform)
endif()
vrcm_gui_tests(render vrcm_render vrcm_devices ${VTK_LIBRARIES} Qt5::Gui)
vrcm_gui_tests(widgets vrcm_widgets vrcm_devices ${VTK_LIBRARIES})
set(VRCM_TEST_EXCLUDE logic)
vrcm_gui_tests(app vrcm_app ${VTK_LIBRARIES})
unset(VRCM_TEST_EXCLUDE)
# The planner's logic without a display (tests/app/planner/logic): QtCore's event loop only,
# no Xvfb; its own main() makes the QCoreApplication.
file(GLOB_RECURSE _logic_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/planner/logic/*.cpp)
if(_logic_src)
  add_executable(test_planner_logic ${_logic_src})
  target_link_libraries(test_planner_logic PRIVATE vrcm_planner_logic Qt5::Test GTest::gtest
    nlohmann_json::nlohmann_json vrcm_warnings)
  target_compile_definitions(test_planner_logic PRIVATE
    VRCM_RESOURCE_DIR="${VRCM_RESOURCE_DIR}" VRCM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(test_planner_logic TEST_PREFIX "planner_logic." DISCOVERY_MODE PRE_TEST
    PROPERTIES TIMEOUT 600 ENVIRONMENT "DISPLAY=;QT_QPA_PLATFORM=")
  add_dependencies(vrcm_headless test_planner_logic)
  add_test(NAME planner_logic.links_without_widgets_or_vtk
    COMMAND ${CMAKE_COMMAND} -DBINARY=$<TARGET_FILE:test_planner_logic> -DFORBID=libQt5Gui|libQt5Widgets|libvtk
            -DWHAT=vrcm_planner_logic -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_gui_deps.cmake)
endif()
foreach(_program vrcm vrcm-sim-server)
  if(TARGET ${_program})
    add_dependencies(vrcm_headless ${_program})
  endif()
endforeach()
if(TARGET test_app AND TARGET vrcm-sim-server)
  # The planner's tests run vrcm-planner (scripted mode) and serve devices with vrcm-sim-server.
  add_dependencies(test_app vrcm-sim-server vrcm-planner)
endif()

# control/ links neither Qt nor VTK: check the built test binary's dynamic dependencies.
if(TARGET test_control)
  add_test(NAME control.links_without_qt_or_vtk
    COMMAND ${CMAKE_COMMAND} -DBINARY=$<TARGET_FILE:test_control>
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_gui_deps.cmake)
endif()

# The command line's option table (app/cli/Options.h), headless.
if(TARGET vrcm_cli)
  vrcm_headless_tests(cli cli vrcm_cli nlohmann_json::nlohmann_json)
endif()

# The client programs do not link the OpenIGTLink servers (devices/igtl/server/).
foreach(_client vrcm vrcm-planner)
  if(TARGET ${_client})
    add_test(NAME devices.${_client}_links_no_server_code
      COMMAND ${CMAKE_COMMAND} -DBINARY=$<TARGET_FILE:${_client}>
              -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_server_code.cmake)
  endif()
endforeach()
if(TARGET vrcm-planner)
  set_tests_properties(devices.vrcm-planner_links_no_server_code PROPERTIES LABELS gui)  # the planner is the GUI
endif()

# The command line's behaviour as a user sees it (exit codes, JSON, errors).
file(GLOB _cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(_t IN LISTS _cli_tests)
  get_filename_component(_n ${_t} NAME_WE)
  add_test(NAME cli.${_n} COMMAND bash ${_t} $<TARGET_FILE:vrcm> ${VRCM_RESOURCE_DIR})
  set_tests_properties(cli.${_n} PROPERTIES TIMEOUT 600 ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
endforeach()

# ---- OpenIGTLink devices, Slicer link, network simulator (issue 6) ------------------------
# tests/devices/igtl/*.cpp: unit tests, every socket on 127.0.0.1 (port 0: no fixed port needed).
# tests/devices/igtl/peers/: against the upstream example programs, built from Debian's
# openigtlink-examples into the build tree by a fixture; that executable moves itself into a
# private network namespace with only loopback before it starts any example (their servers
# listen on every address).
set(VRCM_TEST_EXCLUDE peers)
vrcm_headless_tests(igtl devices/igtl vrcm_igtl_server vrcm_devices vrcm::OpenIGTLink Threads::Threads)
unset(VRCM_TEST_EXCLUDE)
if(TARGET test_igtl)
  set(VRCM_IGTL_EXAMPLES_DIR ${PROJECT_BINARY_DIR}/igtl-examples)
  add_test(NAME igtl.build_examples
    COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/build-igtl-examples.sh ${VRCM_IGTL_EXAMPLES_DIR})
  set_tests_properties(igtl.build_examples PROPERTIES FIXTURES_SETUP igtl_examples TIMEOUT 300)
  file(GLOB _peer_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/devices/igtl/peers/*.cpp)
  add_executable(test_igtl_peers ${_peer_src})
  target_link_libraries(test_igtl_peers PRIVATE vrcm_devices vrcm::OpenIGTLink Threads::Threads
    GTest::gtest vrcm_warnings)
  target_compile_definitions(test_igtl_peers PRIVATE VRCM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_dependencies(vrcm_headless test_igtl_peers)
  foreach(_peer TrackerServerStream TrackingDataServerStream ReceiveClientReadsSlicerLink)
    add_test(NAME igtl.peers.${_peer}
      COMMAND $<TARGET_FILE:test_igtl_peers> --gtest_filter=*.${_peer})
    set_tests_properties(igtl.peers.${_peer} PROPERTIES FIXTURES_REQUIRED igtl_examples
      TIMEOUT 60 ENVIRONMENT "VRCM_IGTL_EXAMPLES=${VRCM_IGTL_EXAMPLES_DIR}"
      SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
  endforeach()
endif()
# The ProstateBRP robot endpoint (devices/brp, docs/brp.md): the protocol's state machine, and a
# navigation peer written from the protocol page running the published QA sequence over a socket
# against a simulated station. Target reach comes from PlanGeometry (vrcm_plan_geometry).
if(TARGET vrcm_plan_geometry)
  vrcm_headless_tests(brp devices/brp vrcm_plan_geometry vrcm_devices vrcm::OpenIGTLink Threads::Threads)
endif()

# A full run through vrcm-sim-server equals the in-process run (same scenario and seed).
if(TARGET vrcm AND TARGET vrcm-sim-server)
  add_test(NAME igtl.sim_server_e2e
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/devices/igtl/sim_server_e2e.sh
            $<TARGET_FILE:vrcm> $<TARGET_FILE:vrcm-sim-server>)
  set_tests_properties(igtl.sim_server_e2e PROPERTIES TIMEOUT 300
    ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
endif()

# The refactoring guard (tests/golden/golden.py): run, calibrate, table1, montecarlo and
# landscape outputs on the built-in scenarios and random robots stay bit-identical to the
# recorded ones. A change that means to alter behaviour re-records them and says why.
# About 85 s in the plain build. Under the sanitizers all of it took 880-900 s of the CI's
# 90 minutes (b80f9b9, 67c51a1), so there it checks three of the eight scenarios (the article's
# default, the skewed stage and a random robot: every command and code path, on a third of the
# inputs); the plain suite checks all of them for identity. The limit is about twice the time.
if(TARGET vrcm)
  if(VRCM_SANITIZE)
    set(VRCM_GOLDEN_ARGS --scenarios default,skewed,random-1)
    set(VRCM_GOLDEN_TIMEOUT 900)
  else()
    set(VRCM_GOLDEN_ARGS)
    set(VRCM_GOLDEN_TIMEOUT 600)
  endif()
  add_test(NAME golden.outputs_unchanged
    COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/golden/golden.py check $<TARGET_FILE:vrcm> ${VRCM_RESOURCE_DIR}
            ${VRCM_GOLDEN_ARGS})
  set_tests_properties(golden.outputs_unchanged PROPERTIES TIMEOUT ${VRCM_GOLDEN_TIMEOUT})
endif()

# Fuzz targets (issue 11): each is replayed over its seed corpus and every kept crashing input
# in this suite (fuzz.replay_*).
add_subdirectory(fuzz)
