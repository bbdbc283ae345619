milabot_add_gtest(test_joint
  SOURCES test_profile.cpp test_control.cpp
  LIBS milabot_joint_module_core milabot_hil_mocks)
