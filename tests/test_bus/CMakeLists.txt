milabot_add_gtest(test_bus
  SOURCES test_vectors.cpp test_register_file.cpp test_master.cpp test_fuzz.cpp
  LIBS milabot_protocol)

# libFuzzer target for the frame decoders and the slave engine (clang only; not run by ctest).
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(fuzz_bus fuzz_bus.cpp ${PROJECT_SOURCE_DIR}/protocol/src/milabot/bus/crc16.cpp
    ${PROJECT_SOURCE_DIR}/protocol/src/milabot/bus/frame.cpp
    ${PROJECT_SOURCE_DIR}/protocol/src/milabot/bus/registers.cpp
    ${PROJECT_SOURCE_DIR}/protocol/src/milabot/bus/register_file.cpp)
  target_include_directories(fuzz_bus PRIVATE ${PROJECT_SOURCE_DIR}/protocol/src)
  target_compile_options(fuzz_bus PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_bus PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
