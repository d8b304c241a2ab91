# Fuzz targets (issue 11, "Hardened parsers"): fuzz_<name>.cpp, one LLVMFuzzerTestOneInput each,
# for the scenario reader, the calibration and plan files, the OpenIGTLink framing and metadata
# decoder and the robot protocol's text. Each is built here with the project's compiler (gcc
# too, no libFuzzer) as fuzz_replay_<name>, and the CTest test fuzz.replay_<name> runs every
# input of corpus/<name> (the seed corpus) and regressions/<name> (every crashing input fuzzing
# ever found: keep it there, it is replayed for ever after) through it. The same sources link
# against libFuzzer unchanged (clang++ -fsanitize=fuzzer,address,undefined; README, "Fuzzing").
set(VRCM_FUZZ_TARGETS scenario calibration plan igtl_wire robot_protocol)
foreach(_t IN LISTS VRCM_FUZZ_TARGETS)
  set(_libs vrcm_devices vrcm_control nlohmann_json::nlohmann_json vrcm::OpenIGTLink)
  add_executable(fuzz_replay_${_t} fuzz_${_t}.cpp replay_main.cpp)
  target_link_libraries(fuzz_replay_${_t} PRIVATE ${_libs} vrcm_warnings)
  add_test(NAME fuzz.replay_${_t}
    COMMAND fuzz_replay_${_t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${_t} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${_t})
  set_tests_properties(fuzz.replay_${_t} PROPERTIES TIMEOUT 300)
endforeach()
