# milabot-sim: the software robot (docs/sim.md). The real master, joint and gripper cores on the
# hil_mocks models, in a shared lattice world, behind a localhost WebSocket (Boost.Beast).
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Everything but the network: linked by milabot-sim and the C++ end-to-end tests (tests/test_sim).
add_library(milabot_sim STATIC src/world.cpp src/software_robot.cpp src/simulation.cpp)
target_include_directories(milabot_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(milabot_sim PUBLIC milabot_master_wifi_core milabot_joint_module_core
                                         milabot_gripper_core milabot_hil_mocks
                                         nlohmann_json::nlohmann_json)
target_link_libraries(milabot_sim PRIVATE milabot_warnings milabot_sanitizers)

add_executable(milabot-sim src/main.cpp src/ws_server.cpp)
target_link_libraries(milabot-sim PRIVATE milabot_sim Boost::headers Threads::Threads
                                          milabot_warnings milabot_sanitizers)
# Boost.Asio/Beast headers are not -Wshadow/-Wconversion clean: treat them as system headers.
target_include_directories(milabot-sim SYSTEM PRIVATE ${Boost_INCLUDE_DIRS})
