# Native test suites. Each tests/test_<area>/ folder is one suite with its own CMakeLists.txt
# (the same folders are PlatformIO's native test suites); test_main.cpp is shared by all.
include(GoogleTest)
find_library(MILABOT_GMOCK_LIB gmock REQUIRED)

# milabot_add_gtest(<name> SOURCES <files...> LIBS <targets...>)
function(milabot_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES} ${PROJECT_SOURCE_DIR}/tests/test_main.cpp)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest ${MILABOT_GMOCK_LIB}
    milabot_warnings milabot_sanitizers)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "MILABOT_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

file(GLOB suite_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/test_*)
foreach(dir ${suite_dirs})
  if(EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
