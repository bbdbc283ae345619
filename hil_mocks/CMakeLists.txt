# Simulated hardware for native tests and the software robot.
file(GLOB mock_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(mock_sources)
  add_library(milabot_hil_mocks STATIC ${mock_sources})
  target_include_directories(milabot_hil_mocks PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(milabot_hil_mocks PUBLIC milabot_protocol)
  target_link_libraries(milabot_hil_mocks PRIVATE milabot_warnings milabot_sanitizers)
endif()
