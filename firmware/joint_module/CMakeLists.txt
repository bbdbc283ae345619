# The portable core of the joint_module firmware (core/*.cpp): plain C++, no Arduino, no heap.
# The board layer (board/) is built by PlatformIO only.
file(GLOB core_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
if(core_sources)
  add_library(milabot_joint_module_core STATIC ${core_sources})
  target_include_directories(milabot_joint_module_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/core)
  target_link_libraries(milabot_joint_module_core PUBLIC milabot_protocol)
  target_link_libraries(milabot_joint_module_core PRIVATE milabot_warnings milabot_sanitizers)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/core/extra.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/core/extra.cmake)
  endif()
endif()
