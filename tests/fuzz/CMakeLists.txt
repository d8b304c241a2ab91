# Fuzz targets (issue 11, "Hardened parsers"): fuzz_<name>.cpp, one LLVMFuzzerTestOneInput each,
# for the scenario reader, the calibration, plan and scene files, the OpenIGTLink framing and metadata
# decoder and the robot protocol's text. Each is built twice:
#   fuzz_replay_<name>  with the project's compiler (gcc too), a CTest test fuzz.replay_<name>
#                       that runs every input of corpus/<name> (the seed corpus) and
#                       regressions/<name> (every crashing input fuzzing ever found) through it;
#   fuzz_<name>         with VRCM_FUZZ=ON (clang), the libFuzzer executable that
#                       scripts/dev.sh fuzz runs for a bounded time (target fuzz_all builds all).
set(VRCM_FUZZ_TARGETS scenario calibration plan scene igtl_wire robot_protocol)
if(VRCM_FUZZ)
  add_custom_target(fuzz_all)
endif()
foreach(_t IN LISTS VRCM_FUZZ_TARGETS)
  set(_libs vrcm_devices vrcm_control nlohmann_json::nlohmann_json vrcm::OpenIGTLink)
  add_executable(fuzz_replay_${_t} fuzz_${_t}.cpp replay_main.cpp)
  target_link_libraries(fuzz_replay_${_t} PRIVATE ${_libs} vrcm_warnings)
  add_test(NAME fuzz.replay_${_t}
    COMMAND fuzz_replay_${_t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${_t} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${_t})
  set_tests_properties(fuzz.replay_${_t} PROPERTIES TIMEOUT 300)
  add_dependencies(vrcm_headless fuzz_replay_${_t})
  if(VRCM_FUZZ)
    add_executable(fuzz_${_t} fuzz_${_t}.cpp)
    target_link_libraries(fuzz_${_t} PRIVATE ${_libs} vrcm_warnings)
    target_link_options(fuzz_${_t} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzz_all fuzz_${_t})
  endif()
endforeach()
