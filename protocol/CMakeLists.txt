# The shared protocol: the I2C bus protocol in C++ (src/milabot/), used by every firmware core,
# and the host <-> master Protocol Buffers schema (proto/milabot.proto) compiled with nanopb.
file(GLOB protocol_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/milabot/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/milabot/*/*.cpp)
if(protocol_sources)
  add_library(milabot_protocol STATIC ${protocol_sources})
  target_include_directories(milabot_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(milabot_protocol PRIVATE milabot_warnings milabot_sanitizers)
else()
  add_library(milabot_protocol INTERFACE)
  target_include_directories(milabot_protocol INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/proto/milabot.proto)
  milabot_nanopb_generate(milabot_proto ${CMAKE_CURRENT_SOURCE_DIR}/proto/milabot.proto
    ${CMAKE_CURRENT_SOURCE_DIR}/proto/milabot.options)
endif()
