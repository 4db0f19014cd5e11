# libFuzzer targets, one per reader. Configure with clang:
#   CXX=clang++ cmake -S . -B build-fuzz -DMESHLOD_BUILD_FUZZERS=ON -DMESHLOD_BUILD_TESTS=OFF -DMESHLOD_BUILD_CLI=OFF
# or simply run tests/fuzz/run_fuzzers.sh.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "MESHLOD_BUILD_FUZZERS needs clang (libFuzzer); configure with CXX=clang++")
endif()

# The readers must carry the fuzzer's coverage instrumentation and the sanitizers too, or the fuzzer is blind
# inside the parsers. Only what the readers need (core, io, the quantized-mesh decoder) is compiled again with
# those flags, into a library of the fuzzers' own: instrumenting the whole of meshlod would triple the fuzz stage's
# build time in CI.
set(MESHLOD_SOURCES)
foreach(module core io)
  include(${PROJECT_SOURCE_DIR}/src/${module}/sources.cmake)
endforeach()
list(APPEND MESHLOD_SOURCES ${PROJECT_SOURCE_DIR}/src/terrain/quantized_mesh.cpp)
set(MESHLOD_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                       -fno-omit-frame-pointer -g)
add_library(meshlod_fuzz_readers STATIC ${MESHLOD_SOURCES})
target_compile_features(meshlod_fuzz_readers PUBLIC cxx_std_20)
target_include_directories(meshlod_fuzz_readers PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(meshlod_fuzz_readers PUBLIC Eigen3::Eigen fmt::fmt Threads::Threads TBB::tbb
                                           PRIVATE TinyGLTF::TinyGLTF)
target_compile_options(meshlod_fuzz_readers PRIVATE ${MESHLOD_FUZZ_FLAGS})
target_link_options(meshlod_fuzz_readers INTERFACE -fsanitize=address,undefined)

foreach(format obj ply off stl gltf quantized_mesh)
  if(format STREQUAL "quantized_mesh")
    add_executable(fuzz_${format} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_quantized_mesh.cpp)
  else()
    add_executable(fuzz_${format} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_reader.cpp)
    target_compile_definitions(fuzz_${format} PRIVATE MESHLOD_FUZZ_FORMAT=${format})
    target_include_directories(fuzz_${format} PRIVATE ${PROJECT_SOURCE_DIR}/src)  # fuzz_obj reads in pieces
  endif()
  target_compile_options(fuzz_${format} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                                                -fno-omit-frame-pointer -g)
  target_link_options(fuzz_${format} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${format} PRIVATE meshlod_fuzz_readers)
endforeach()
