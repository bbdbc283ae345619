milabot_add_gtest(test_gripper
  SOURCES test_gripper_core.cpp test_gripper_calibration.cpp test_gripper_bus.cpp
  LIBS milabot_gripper_core milabot_hil_mocks)
