# libFuzzer targets, one per reader. Configure with clang:
#   CXX=clang++ cmake -S . -B build-fuzz -DMESHLOD_BUILD_FUZZERS=ON -DMESHLOD_BUILD_TESTS=OFF -DMESHLOD_BUILD_CLI=OFF
# or simply run tests/fuzz/run_fuzzers.sh.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "MESHLOD_BUILD_FUZZERS needs clang (libFuzzer); configure with CXX=clang++")
endif()

# The library must carry the fuzzer's coverage instrumentation and the sanitizers too, or the fuzzer is blind
# inside the parsers. The meshlod target is created in src/, before this directory, so its flags can be added here
# without touching the top-level or src/ CMakeLists.
set(MESHLOD_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                       -fno-omit-frame-pointer -g)
target_compile_options(meshlod PRIVATE ${MESHLOD_FUZZ_FLAGS})
target_link_options(meshlod INTERFACE -fsanitize=address,undefined)

foreach(format obj ply off stl gltf)
  add_executable(fuzz_${format} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_reader.cpp)
  target_compile_definitions(fuzz_${format} PRIVATE MESHLOD_FUZZ_FORMAT=${format})
  target_compile_options(fuzz_${format} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                                                -fno-omit-frame-pointer -g)
  target_link_options(fuzz_${format} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${format} PRIVATE meshlod::meshlod)
endforeach()
