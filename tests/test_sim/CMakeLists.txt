file(GLOB sim_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
milabot_add_gtest(test_sim
  SOURCES ${sim_test_sources}
  LIBS milabot_sim)
