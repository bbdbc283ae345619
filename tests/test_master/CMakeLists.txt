file(GLOB master_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
milabot_add_gtest(test_master
  SOURCES ${master_test_sources}
  LIBS milabot_master_wifi_core milabot_hil_mocks milabot_protocol)
