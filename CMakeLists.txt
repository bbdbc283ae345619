# MILAbot native build: every firmware core, hil_mocks/ and the native tests, offline.
# The same sources build for the real CPUs through PlatformIO (platformio.ini) and through the
# embedded compile check (tools/embedded_check.py).
cmake_minimum_required(VERSION 3.22)
project(milabot LANGUAGES C CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MILABOT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" ON)
option(MILABOT_TESTS "Build the native GoogleTest suites" ON)

include(cmake/warnings.cmake)
include(cmake/sanitizers.cmake)
include(cmake/nanopb.cmake)

# The shared bus protocol and host schema (protocol/), then simulated hardware, then each core.
add_subdirectory(protocol)
add_subdirectory(hil_mocks)
foreach(module joint_module gripper master_wifi)
  add_subdirectory(firmware/${module})
endforeach()

if(MILABOT_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

# Tools built on the cores (the software robot, milabot-sim) live beside hil_mocks.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim/CMakeLists.txt)
  add_subdirectory(sim)
endif()
