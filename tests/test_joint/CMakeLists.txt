milabot_add_gtest(test_joint
  SOURCES test_profile.cpp test_control.cpp test_protection.cpp test_calibration.cpp test_models.cpp test_bus.cpp
  LIBS milabot_joint_module_core milabot_hil_mocks)
